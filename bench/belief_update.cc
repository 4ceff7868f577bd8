// Belief-update cost per step (the paper's Table I) and the UKF update.
//
//   build/bench/belief_update --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <map>
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>

#include "core/filters/rb_particle_filter.h"
#include "core/filters/sir_particle_filter.h"
#include "core/models/localization/localization_model.h"

namespace rbplan {
namespace {

using Model = LocalizationModel;

struct Recording {
  std::vector<int> actions;
  std::vector<ObservationVector> observations;
};

// A long drive of a scenario: the filters step through it.
Recording RecordDrive(const LocalizationOptions& scenario) {
  auto model = *Model::Create(scenario);
  Rng rng(2024);
  Recording r;
  Model::State state = model.SampleInitialState(rng);
  const int pattern[] = {0, 4, 0, 0, 5, 0, 2, 0, 1, 3, 0, 1};
  for (int k = 0; k < 4096; ++k) {
    const int action = pattern[k % 12];
    state = model.SampleTransition(state, action, rng);
    r.actions.push_back(action);
    r.observations.push_back(model.SampleObservation(state, rng));
  }
  return r;
}

// The canonical scenario with J landmarks (J = 3, 4, 8): the default four,
// without the last one, or with four more around the drive from (−10, −10)
// to the goal.
LocalizationOptions ScenarioWithLandmarks(int landmarks) {
  LocalizationOptions scenario;
  if (landmarks == 3) scenario.landmarks.pop_back();
  if (landmarks == 8) {
    for (const Eigen::Vector2d& extra : {Eigen::Vector2d(5.0, -5.0), Eigen::Vector2d(-15.0, -5.0),
                                         Eigen::Vector2d(-5.0, -15.0), Eigen::Vector2d(0.0, 10.0)}) {
      scenario.landmarks.push_back(extra);
    }
  }
  return scenario;
}

// A long drive of the canonical scenario: the filters step through it.
const Recording& CanonicalRecording() {
  static const Recording* recording = new Recording(RecordDrive(LocalizationOptions()));
  return *recording;
}

const Recording& RecordingWithLandmarks(int landmarks) {
  if (landmarks == 4) return CanonicalRecording();
  static const auto* recordings = new std::map<int, Recording>{
      {3, RecordDrive(ScenarioWithLandmarks(3))}, {8, RecordDrive(ScenarioWithLandmarks(8))}};
  return recordings->at(landmarks);
}

// The particle count is the benchmark's argument `particles_arg`.
template <typename Filter, typename Options>
void RunFilterBenchmark(benchmark::State& state, Options options,
                        const LocalizationOptions& scenario = LocalizationOptions(),
                        const Recording& recording = CanonicalRecording(), int particles_arg = 0) {
  const auto model = std::make_shared<const Model>(*Model::Create(scenario));
  options.num_particles = static_cast<int>(state.range(particles_arg));
  auto filter = *Filter::Create(model, options, 7);
  size_t k = 0;
  int64_t resamples = 0;
  int64_t relinearized = 0;
  for (auto _ : state) {
    if (k == recording.actions.size()) {
      state.PauseTiming();
      filter = *Filter::Create(model, options, 7);
      k = 0;
      state.ResumeTiming();
    }
    auto report = filter.Update(recording.actions[k], recording.observations[k]);
    benchmark::DoNotOptimize(report);
    resamples += report->resampled;
    relinearized += report->relinearized_particles;
    ++k;
  }
  state.counters["particles"] = static_cast<double>(options.num_particles);
  state.counters["resample_rate"] =
      benchmark::Counter(static_cast<double>(resamples) / state.iterations());
  // RBPF: the fraction of particle updates that iterated (UkfOptions).
  state.counters["relinearized"] = benchmark::Counter(
      static_cast<double>(relinearized) / (state.iterations() * options.num_particles));
  state.SetItemsProcessed(state.iterations() * options.num_particles);
}

void BM_RbpfUpdate(benchmark::State& state) {
  RunFilterBenchmark<RbParticleFilter<Model>>(state, RbpfOptions());
}
BENCHMARK(BM_RbpfUpdate)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);

// The RBPF with the iterated measurement update turned off
// (ukf.max_relinearizations = 0): every particle gets the single pass.
void BM_RbpfUpdateSinglePass(benchmark::State& state) {
  RbpfOptions options;
  options.ukf.max_relinearizations = 0;
  RunFilterBenchmark<RbParticleFilter<Model>>(state, options);
}
BENCHMARK(BM_RbpfUpdateSinglePass)->Arg(100)->Unit(benchmark::kMicrosecond);

// The RBPF with J landmarks (observation length 2J; J = 3, 4, 8 have
// fixed-size paths, RbParticleFilter::Update), each on its own recorded
// drive: BM_RbpfUpdateLandmarks/J/particles.
void BM_RbpfUpdateLandmarks(benchmark::State& state) {
  const int landmarks = static_cast<int>(state.range(0));
  RunFilterBenchmark<RbParticleFilter<Model>>(state, RbpfOptions(),
                                              ScenarioWithLandmarks(landmarks),
                                              RecordingWithLandmarks(landmarks), 1);
  state.counters["landmarks"] = landmarks;
}
BENCHMARK(BM_RbpfUpdateLandmarks)
    ->ArgsProduct({{3, 4, 8}, {100, 1000, 10000}})
    ->Unit(benchmark::kMicrosecond);

void BM_SirpfUpdate(benchmark::State& state) {
  RunFilterBenchmark<SirParticleFilter<Model>>(state, SirpfOptions());
}
BENCHMARK(BM_SirpfUpdate)->Arg(100)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);

// The SIRPF with J landmarks on the same drives as BM_RbpfUpdateLandmarks:
// BM_SirpfUpdateLandmarks/J/particles (its likelihood loops over the
// landmarks, vectorized over the particles, at any J).
void BM_SirpfUpdateLandmarks(benchmark::State& state) {
  const int landmarks = static_cast<int>(state.range(0));
  RunFilterBenchmark<SirParticleFilter<Model>>(state, SirpfOptions(),
                                               ScenarioWithLandmarks(landmarks),
                                               RecordingWithLandmarks(landmarks), 1);
  state.counters["landmarks"] = landmarks;
}
BENCHMARK(BM_SirpfUpdateLandmarks)
    ->ArgsProduct({{3, 4, 8}, {100, 1000, 10000}})
    ->Unit(benchmark::kMicrosecond);

// One predict + unscented update of one particle: the RBPF's inner loop (the
// iterated update, which on this canonical particle is the single pass plus
// the trigger test), at the fixed observation length 8 that the RBPF uses for
// J = 4.
void BM_UkfUpdate(benchmark::State& state) {
  const Model model = *Model::Create(LocalizationOptions());
  const UnscentedKalmanFilter<2> ukf;
  const Recording& recording = CanonicalRecording();
  const ObservationVectorOf<8> observation = recording.observations[0];
  const ObservationMatrixOf<8> noise_covariance = model.observation_noise_covariance();
  RbParticle<Model> particle{Model::PiState(0.78), Eigen::Vector2d(-9.0, -9.0),
                             Eigen::Matrix2d::Identity()};
  for (auto _ : state) {
    const auto predicted = PredictRbParticle(model, particle, particle.pi, 0);
    auto result =
        CorrectRbParticleFixedSize<8>(model, ukf, predicted, observation, noise_covariance);
    benchmark::DoNotOptimize(result);
  }
}
BENCHMARK(BM_UkfUpdate)->Unit(benchmark::kNanosecond);

// The same through the run-time-sized path (CorrectRbParticle), which the
// RBPF takes for observation lengths without a fixed-size path and the
// planners use.
void BM_UkfUpdateDynamicSize(benchmark::State& state) {
  const Model model = *Model::Create(LocalizationOptions());
  const UnscentedKalmanFilter<2> ukf;
  const Recording& recording = CanonicalRecording();
  RbParticle<Model> particle{Model::PiState(0.78), Eigen::Vector2d(-9.0, -9.0),
                             Eigen::Matrix2d::Identity()};
  for (auto _ : state) {
    const auto predicted = PredictRbParticle(model, particle, particle.pi, 0);
    auto result = CorrectRbParticle(model, ukf, predicted, recording.observations[0]);
    benchmark::DoNotOptimize(result);
  }
}
BENCHMARK(BM_UkfUpdateDynamicSize)->Unit(benchmark::kNanosecond);

}  // namespace
}  // namespace rbplan

BENCHMARK_MAIN();
