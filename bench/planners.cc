// Planning latency of the tree searches on the canonical scenario
// (docs/ARCHITECTURE.md, Performance targets: RB-POMCPOW, q = 3, 50 iterations,
// one plan ≤ 10 ms on one core).
//
//   BM_RbPomcpowPlan/<q>/<threads>:  RB-POMCPOW, Smolyak level q in Simulate,
//       the mean in Rollout, 50 iterations, from a 100-particle RBPF belief
//       at the canonical start.
//   BM_PomcpowPlan/<iterations>/<threads>: POMCPOW from a 1000-particle
//       SIRPF belief at the canonical start.
//   BM_PomcpowRbSampledPlan/<iterations>/<threads>: POMCPOW fed from the
//       100-particle RBPF (the paper's third arm), for comparison.
//   BM_IterationCost/<algorithm>/<leaf>: the cost of one tree iteration
//       (`time/iteration`) of each planner at its defaults (PlannerOptions())
//       over 500 iterations, with each leaf value (0 rollout, 1 zero,
//       2 heuristic): the target "RB-POMCPOW iteration ≤ 2× a POMCPOW one"
//       (docs/ARCHITECTURE.md, Performance targets).
// Time is wall-clock (UseRealTime), so that two threads show their speed-up;
// `tree_iterations/s` counts tree iterations over all threads and
// `time/iteration` is its inverse. Freed heap
// memory is kept for reuse, as in the programs (core/util/heap_retention.h).

#include <benchmark/benchmark.h>

#include <cstdint>
#include <memory>

#include "core/filters/rb_particle_filter.h"
#include "core/filters/sir_particle_filter.h"
#include "core/models/localization/localization_model.h"
#include "core/planners/planner.h"
#include "core/planners/planner_options.h"
#include "core/quadrature/rule_cache.h"
#include "core/util/heap_retention.h"

namespace rbplan {
namespace {

std::shared_ptr<const LocalizationModel> CanonicalModel() {
  return std::make_shared<const LocalizationModel>(
      *LocalizationModel::Create(LocalizationOptions()));
}

Planner<LocalizationModel> MakePlanner(const std::shared_ptr<const LocalizationModel>& model,
                                       PlannerOptions options) {
  return *Planner<LocalizationModel>::Create(model, options,
                                             std::make_shared<QuadratureRuleCache>());
}

// The timed loop of every benchmark here: `plan(seed)` with a new seed per
// plan (so that no two plans are the same search), and the tree iterations
// counted as a rate.
template <typename PlanWithSeed>
void TimePlans(benchmark::State& state, const PlanWithSeed& plan) {
  uint64_t seed = 0;
  int64_t iterations = 0;
  for (auto _ : state) {
    absl::StatusOr<PlanResult> result = plan(++seed);
    iterations += result->iterations;
    benchmark::DoNotOptimize(result->best_action);
  }
  state.counters["tree_iterations/s"] =
      benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kIsRate);
  state.counters["time/iteration"] = benchmark::Counter(
      static_cast<double>(iterations), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_RbPomcpowPlan(benchmark::State& state) {
  const auto model = CanonicalModel();
  PlannerOptions options;
  options.algorithm = PlannerAlgorithm::kRbPomcpow;
  options.simulate_quadrature = {QuadratureKind::kSmolyak, static_cast<int>(state.range(0))};
  options.rollout_quadrature = {QuadratureKind::kMean, 1};
  options.threads = static_cast<int>(state.range(1));
  const Planner<LocalizationModel> planner = MakePlanner(model, options);
  RbpfOptions filter_options;
  filter_options.num_particles = 100;
  const auto filter = *RbParticleFilter<LocalizationModel>::Create(model, filter_options, 1);
  PlannerBudget budget;
  budget.max_iterations = 50;
  TimePlans(state, [&](uint64_t seed) {
    return planner.PlanFromRb(filter.particles(), filter.weights(), filter_options.ukf, budget,
                              seed, -1);
  });
}
BENCHMARK(BM_RbPomcpowPlan)
    ->ArgNames({"q", "threads"})
    ->ArgsProduct({{1, 2, 3, 4, 5}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_PomcpowPlan(benchmark::State& state) {
  const auto model = CanonicalModel();
  PlannerOptions options;
  options.algorithm = PlannerAlgorithm::kPomcpow;
  options.threads = static_cast<int>(state.range(1));
  const Planner<LocalizationModel> planner = MakePlanner(model, options);
  SirpfOptions filter_options;
  filter_options.num_particles = 1000;
  const auto filter = *SirParticleFilter<LocalizationModel>::Create(model, filter_options, 1);
  PlannerBudget budget;
  budget.max_iterations = state.range(0);
  TimePlans(state, [&](uint64_t seed) {
    return planner.PlanFromStates(filter.particles(), filter.weights(), budget, seed, -1);
  });
}
BENCHMARK(BM_PomcpowPlan)
    ->ArgNames({"iterations", "threads"})
    ->ArgsProduct({{50, 100, 200, 500, 1000}, {1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_PomcpowRbSampledPlan(benchmark::State& state) {
  const auto model = CanonicalModel();
  PlannerOptions options;
  options.algorithm = PlannerAlgorithm::kPomcpowRbSampled;
  options.threads = static_cast<int>(state.range(1));
  const Planner<LocalizationModel> planner = MakePlanner(model, options);
  RbpfOptions filter_options;
  filter_options.num_particles = 100;
  const auto filter = *RbParticleFilter<LocalizationModel>::Create(model, filter_options, 1);
  PlannerBudget budget;
  budget.max_iterations = state.range(0);
  TimePlans(state, [&](uint64_t seed) {
    return planner.PlanFromRb(filter.particles(), filter.weights(), filter_options.ukf, budget,
                              seed, -1);
  });
}
BENCHMARK(BM_PomcpowRbSampledPlan)
    ->ArgNames({"iterations", "threads"})
    ->ArgsProduct({{50, 1000}, {1}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// algorithm: 0 RB-POMCPOW (RBPF-100), 1 POMCPOW (SIRPF-1000); leaf: 0 rollout,
// 1 zero, 2 heuristic. Every other option at its default.
void BM_IterationCost(benchmark::State& state) {
  const auto model = CanonicalModel();
  PlannerOptions options;
  const bool rb = state.range(0) == 0;
  options.algorithm = rb ? PlannerAlgorithm::kRbPomcpow : PlannerAlgorithm::kPomcpow;
  constexpr LeafValueKind kLeaves[] = {LeafValueKind::kRollout, LeafValueKind::kZero,
                                       LeafValueKind::kHeuristic};
  options.leaf_value = kLeaves[state.range(1)];
  const Planner<LocalizationModel> planner = MakePlanner(model, options);
  RbpfOptions rb_options;
  rb_options.num_particles = 100;
  const auto rbpf = *RbParticleFilter<LocalizationModel>::Create(model, rb_options, 1);
  SirpfOptions sir_options;
  sir_options.num_particles = 1000;
  const auto sirpf = *SirParticleFilter<LocalizationModel>::Create(model, sir_options, 1);
  PlannerBudget budget;
  budget.max_iterations = 500;
  TimePlans(state, [&](uint64_t seed) {
    return rb ? planner.PlanFromRb(rbpf.particles(), rbpf.weights(), rb_options.ukf, budget,
                                   seed, -1)
              : planner.PlanFromStates(sirpf.particles(), sirpf.weights(), budget, seed, -1);
  });
}
BENCHMARK(BM_IterationCost)
    ->ArgNames({"rb0_pomcpow1", "leaf"})
    ->ArgsProduct({{0, 1}, {0, 1, 2}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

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
