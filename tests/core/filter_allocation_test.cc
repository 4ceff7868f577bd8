// A filter step allocates nothing once the filter is warmed up (issue 16:
// resampling that does not allocate, no heap allocation per particle per
// step). This binary replaces the global operator new with one that counts,
// so that the count is exact rather than inferred from heap statistics.

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>

#include <gtest/gtest.h>

#include "core/filters/sir_particle_filter.h"
#include "core/models/localization/localization_model.h"

namespace {
std::atomic<long> allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* memory = std::malloc(size == 0 ? 1 : size)) return memory;
  throw std::bad_alloc();
}
void operator delete(void* memory) noexcept { std::free(memory); }
void operator delete(void* memory, std::size_t) noexcept { std::free(memory); }

namespace rbplan {
namespace {

template <typename Filter>
long AllocationsOverSteps(Filter& filter, const LocalizationModel& model, int steps, Rng& world,
                          LocalizationModel::State& truth, int64_t* resamples) {
  const long before = allocations.load();
  for (int k = 0; k < steps; ++k) {
    const int action = k % 3 == 0 ? 4 : 0;
    truth = model.SampleTransition(truth, action, world);
    const ObservationVector observation = model.SampleObservation(truth, world);
    // (The world's draws allocate nothing either: an observation vector
    // has fixed-capacity storage.)
    auto report = filter.Update(action, observation);
    EXPECT_TRUE(report.ok());
    *resamples += report->resampled;
  }
  return allocations.load() - before;
}

TEST(FilterAllocationTest, AWarmSirFilterStepAllocatesNothing) {
  const auto model = std::make_shared<const LocalizationModel>(
      *LocalizationModel::Create(LocalizationOptions()));
  for (ResamplingScheme scheme : {ResamplingScheme::kSystematic, ResamplingScheme::kStratified,
                                  ResamplingScheme::kMultinomial, ResamplingScheme::kResidual}) {
    SirpfOptions options;
    options.num_particles = 1000;
    options.resampling = scheme;
    // Resample every step, so that every step takes the resampling path.
    options.resample_threshold = 1.0;
    auto filter = *SirParticleFilter<LocalizationModel>::Create(model, options, 3);
    Rng world(4);
    LocalizationModel::State truth = model->SampleInitialState(world);
    int64_t resamples = 0;
    AllocationsOverSteps(filter, *model, 3, world, truth, &resamples);  // warm up
    resamples = 0;
    const long during = AllocationsOverSteps(filter, *model, 20, world, truth, &resamples);
    EXPECT_EQ(during, 0) << ResamplingSchemeName(scheme);
    EXPECT_EQ(resamples, 20) << ResamplingSchemeName(scheme);
  }
}

}  // namespace
}  // namespace rbplan
