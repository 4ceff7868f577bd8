// A filter step allocates nothing once the filter is warmed up (issue 16:
// resampling that does not allocate, no heap allocation per particle per
// step). This binary replaces the global operator new with one that counts,
// so that the count is exact rather than inferred from heap statistics.

#include <memory>

#include <gtest/gtest.h>

#include "core/filters/sir_particle_filter.h"
#include "core/models/localization/localization_model.h"
#include "tests/core/counting_operator_new.h"

namespace rbplan {
namespace {

template <typename Filter>
long AllocationsOverSteps(Filter& filter, const LocalizationModel& model, int steps, Rng& world,
                          LocalizationModel::State& truth, int64_t* resamples) {
  const long before = rbplan::testing::Allocations();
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
  return rbplan::testing::Allocations() - before;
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
