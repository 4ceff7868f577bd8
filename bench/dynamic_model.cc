// What run-time sizes cost (core/models/rb_model.h, issue 27): the beacon
// model with compile-time sizes (BeaconModel) against its run-time-sized twin
// (DynamicBeaconModel, bounded-dynamic Eigen types), which computes the same
// numbers (tests/core/dynamic_model_test.cc).
//
//   BM_RbpfStep/<model>/<particles>: one RBPF update (`time/step`), over a
//       recorded 20-step drive replayed from the same initial belief.
//   BM_RbPomcpowIteration/<model>/<leaf>: one RB-POMCPOW tree iteration
//       (`time/iteration`) at the default options, 500 iterations a plan from
//       a 100-particle belief, leaf 0 rollout, 2 heuristic.
//   BM_PomcpowIteration/<model>: the same for POMCPOW from a 1000-particle
//       SIR belief (full states; no Gaussian algebra).
// <model>: 0 BeaconModel, 1 DynamicBeaconModel (k = 1), 2 DynamicBeaconModel
// with k = 4 beacons (what a larger analytic part costs; no fixed twin), both
// at the roomy capacities 4 / 12 (s^π / s^α); 3 and 4 the same twins at the
// tightest capacities of the 2 / 4 / 8 / 16 ladder that fit (2 / 2 for k = 1,
// 2 / 4 for k = 4), as a session would choose them (BoundedBeaconModel).

#include <benchmark/benchmark.h>

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "core/filters/rb_particle_filter.h"
#include "core/filters/sir_particle_filter.h"
#include "core/planners/planner.h"
#include "core/quadrature/rule_cache.h"
#include "core/util/heap_retention.h"
#include "tests/support/beacon_model/beacon_model.h"
#include "tests/support/beacon_model/dynamic_beacon_model.h"

namespace rbplan {
namespace {

using testing::BeaconModel;
using testing::DynamicBeaconModel;
using TightTwin1 = testing::BoundedBeaconModel<2, 2>;  // k = 1
using TightTwin4 = testing::BoundedBeaconModel<2, 4>;  // k = 4

std::shared_ptr<const BeaconModel> Fixed() {
  return std::make_shared<const BeaconModel>(testing::NoisyBeaconOptions());
}
template <typename Model = DynamicBeaconModel>
std::shared_ptr<const Model> Dynamic(int beacons) {
  return std::make_shared<const Model>(
      testing::DynamicBeaconOptionsOf(testing::NoisyBeaconOptions(), beacons));
}

struct Step {
  int action;
  ObservationVector observation;
};

template <typename Model>
std::vector<Step> Drive(const Model& model, int steps) {
  Rng world(5);
  typename Model::State truth = model.SampleInitialState(world);
  std::vector<Step> drive;
  for (int k = 0; k < steps; ++k) {
    truth = model.SampleTransition(truth, 2, world);
    drive.push_back({2, model.SampleObservation(truth, world)});
  }
  return drive;
}

template <typename Model>
void RbpfSteps(benchmark::State& state, std::shared_ptr<const Model> model) {
  RbpfOptions options;
  options.num_particles = static_cast<int>(state.range(1));
  const auto initial = *RbParticleFilter<Model>::Create(model, options, 1);
  const std::vector<Step> drive = Drive(*model, 20);
  int64_t steps = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto filter = initial;
    state.ResumeTiming();
    for (const Step& step : drive) {
      benchmark::DoNotOptimize(filter.Update(step.action, step.observation)->normalized_ess);
    }
    steps += static_cast<int64_t>(drive.size());
  }
  state.counters["time/step"] = benchmark::Counter(
      static_cast<double>(steps), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_RbpfStep(benchmark::State& state) {
  switch (state.range(0)) {
    case 0:
      return RbpfSteps(state, Fixed());
    case 1:
      return RbpfSteps(state, Dynamic(1));
    case 2:
      return RbpfSteps(state, Dynamic(4));
    case 3:
      return RbpfSteps(state, Dynamic<TightTwin1>(1));
    default:
      return RbpfSteps(state, Dynamic<TightTwin4>(4));
  }
}
BENCHMARK(BM_RbpfStep)
    ->ArgNames({"model", "particles"})
    ->ArgsProduct({{0, 1, 2, 3, 4}, {1000}})
    ->Unit(benchmark::kMicrosecond);

template <typename Model>
void Iterations(benchmark::State& state, std::shared_ptr<const Model> model,
                PlannerAlgorithm algorithm, LeafValueKind leaf) {
  PlannerOptions options;
  options.algorithm = algorithm;
  options.leaf_value = leaf;
  const auto planner =
      *Planner<Model>::Create(model, options, std::make_shared<QuadratureRuleCache>());
  RbpfOptions rb_options;
  rb_options.num_particles = 100;
  const auto rbpf = *RbParticleFilter<Model>::Create(model, rb_options, 1);
  SirpfOptions sir_options;
  sir_options.num_particles = 1000;
  const auto sirpf = *SirParticleFilter<Model>::Create(model, sir_options, 1);
  PlannerBudget budget;
  budget.max_iterations = 500;
  uint64_t seed = 0;
  int64_t iterations = 0;
  for (auto _ : state) {
    absl::StatusOr<PlanResult> result =
        algorithm == PlannerAlgorithm::kPomcpow
            ? planner.PlanFromStates(sirpf.particles(), sirpf.weights(), budget, ++seed, -1)
            : planner.PlanFromRb(rbpf.particles(), rbpf.weights(), rb_options.ukf, budget,
                                 ++seed, -1);
    iterations += result->iterations;
    benchmark::DoNotOptimize(result->best_action);
  }
  state.counters["time/iteration"] = benchmark::Counter(
      static_cast<double>(iterations), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_RbPomcpowIteration(benchmark::State& state) {
  const LeafValueKind leaf =
      state.range(1) == 0 ? LeafValueKind::kRollout : LeafValueKind::kHeuristic;
  switch (state.range(0)) {
    case 0:
      return Iterations(state, Fixed(), PlannerAlgorithm::kRbPomcpow, leaf);
    case 1:
      return Iterations(state, Dynamic(1), PlannerAlgorithm::kRbPomcpow, leaf);
    case 2:
      return Iterations(state, Dynamic(4), PlannerAlgorithm::kRbPomcpow, leaf);
    case 3:
      return Iterations(state, Dynamic<TightTwin1>(1), PlannerAlgorithm::kRbPomcpow, leaf);
    default:
      return Iterations(state, Dynamic<TightTwin4>(4), PlannerAlgorithm::kRbPomcpow, leaf);
  }
}
BENCHMARK(BM_RbPomcpowIteration)
    ->ArgNames({"model", "leaf"})
    ->ArgsProduct({{0, 1, 2, 3, 4}, {0, 2}})
    ->Unit(benchmark::kMillisecond);

void BM_PomcpowIteration(benchmark::State& state) {
  switch (state.range(0)) {
    case 0:
      return Iterations(state, Fixed(), PlannerAlgorithm::kPomcpow, LeafValueKind::kHeuristic);
    case 1:
      return Iterations(state, Dynamic(1), PlannerAlgorithm::kPomcpow, LeafValueKind::kHeuristic);
    default:
      return Iterations(state, Dynamic(4), PlannerAlgorithm::kPomcpow, LeafValueKind::kHeuristic);
  }
}
BENCHMARK(BM_PomcpowIteration)->ArgNames({"model"})->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rbplan

int main(int argc, char** argv) {
  rbplan::RetainFreedHeapMemory();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
