// What a plug-in model costs against the same model compiled in (issue 27,
// item 5): the example light-dark plug-in, loaded from its shared library
// and run through BoundedPluginRbModel, against its compiled-in twin at
// fixed sizes (tests/support/light_dark_model/light_dark_model.h), which
// gives the same numbers (tests/plugins/light_dark_twin_test.cc).
//
//   BM_RbpfStep/<model>/<particles>: one RBPF update (`time/step`), over a
//       recorded 20-step drive replayed from the same initial belief.
//   BM_RbPomcpowIteration/<model>/<leaf>: one RB-POMCPOW tree iteration
//       (`time/iteration`) at the default options, 500 iterations a plan from
//       a 100-particle belief, leaf 0 rollout, 2 heuristic.
//   BM_PomcpowIteration/<model>: the same for POMCPOW from a 1000-particle
//       SIR belief (full states).
// <model>: 0 the twin, LightDarkModel<4> (d = 4: s^π = x₁, s^α 3-dimensional);
// 1 the plug-in at d = 4 (BoundedPluginRbModel<2, 4>, the rung a session
// would choose); 2 the same model compiled in at run-time sizes,
// BoundedLightDarkModel<2, 4> at d = 4
// (tests/support/light_dark_model/dynamic_light_dark_model.h): 1 against 2
// is what the plug-in boundary costs, 2 against 0 what run-time sizes cost. (The plug-in at d = 12, BoundedPluginRbModel<8, 16>, is one
// more instantiation of every filter and planner in this translation unit;
// not measured yet.)

#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <utility>
#include <vector>

#include "core/filters/rb_particle_filter.h"
#include "core/filters/sir_particle_filter.h"
#include "core/models/plugin/plugin_rb_model.h"
#include "core/planners/planner.h"
#include "core/quadrature/rule_cache.h"
#include "core/util/heap_retention.h"
#include "plugins/model_plugin_library.h"
#include "tests/support/plugin_directory.h"
#include "tests/support/light_dark_model/dynamic_light_dark_model.h"
#include "tests/support/light_dark_model/light_dark_model.h"

namespace rbplan {
namespace {

using Twin = testing::LightDarkModel<4>;
using Plugin4 = BoundedPluginRbModel<2, 4>;
using RuntimeTwin4 = testing::BoundedLightDarkModel<2, 4>;

const PluginModelFamily& Family() {
  static const std::shared_ptr<const PluginModelFamily> family = [] {
    static testing::PluginDirectory directory;
    absl::StatusOr<std::shared_ptr<const PluginModelFamily>> loaded =
        plugins::LoadModelPlugin(directory.Add(RBPLAN_LIGHT_DARK_PATH, "liblight_dark.so"));
    if (!loaded.ok()) {
      std::fprintf(stderr, "%s\n", loaded.status().ToString().c_str());
      std::abort();
    }
    return *loaded;
  }();
  return *family;
}

template <typename Model>
std::shared_ptr<const Model> MakePlugin(int dimension) {
  const PluginModelFamily& family = Family();
  absl::StatusOr<std::vector<double>> values = family.ResolveParameters(
      testing::LightDarkOptions().PluginParameters(dimension), "parameters");
  absl::StatusOr<std::shared_ptr<const PluginModel>> model =
      values.ok() ? family.Create(*values, "parameters")
                  : absl::StatusOr<std::shared_ptr<const PluginModel>>(values.status());
  if (!model.ok() || !Model::Fits((*model)->shape())) {
    std::fprintf(stderr, "light-dark d = %d: %s\n", dimension, model.status().ToString().c_str());
    std::abort();
  }
  return std::make_shared<const Model>(*model);
}

std::shared_ptr<const Twin> MakeTwin() {
  return std::make_shared<const Twin>(testing::LightDarkOptions());
}
std::shared_ptr<const RuntimeTwin4> MakeRuntimeTwin() {
  return std::make_shared<const RuntimeTwin4>(testing::LightDarkOptions(), 4);
}

struct Step {
  int action;
  ObservationVector observation;
};

// Towards the light (x₁ = 5 from 2), then home along the other axes and x₁;
// the same 20 actions at every dimension.
constexpr int kDriveActions[] = {1, 1, 1, 4, 4, 6, 6, 8, 8, 2, 2, 2, 2, 2, 1, 2, 3, 4, 5, 6};

// A true trajectory drawn with the model's own full-state views from
// (x₁ ~ prior, the other coordinates at their prior mean): the twin and the
// d = 4 plug-in draw the same one.
template <typename Model>
std::vector<Step> Drive(const Model& model) {
  Rng world(5);
  typename Model::State truth =
      model.Compose(model.SampleInitialPi(world), model.initial_alpha_mean());
  std::vector<Step> drive;
  for (const int action : kDriveActions) {
    truth = model.SampleTransition(truth, action, world);
    drive.push_back({action, model.SampleObservation(truth, world)});
  }
  return drive;
}

template <typename Model>
void RbpfSteps(benchmark::State& state, std::shared_ptr<const Model> model) {
  RbpfOptions options;
  options.num_particles = static_cast<int>(state.range(1));
  const auto initial = *RbParticleFilter<Model>::Create(model, options, 1);
  const std::vector<Step> drive = Drive(*model);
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
      return RbpfSteps(state, MakeTwin());
    case 2:
      return RbpfSteps(state, MakeRuntimeTwin());
    default:
      return RbpfSteps(state, MakePlugin<Plugin4>(4));
  }
}
BENCHMARK(BM_RbpfStep)
    ->ArgNames({"model", "particles"})
    ->ArgsProduct({{0, 1, 2}, {1000}})
    ->Unit(benchmark::kMicrosecond);

template <typename Model>
void RbPomcpowIterations(benchmark::State& state, std::shared_ptr<const Model> model,
                         LeafValueKind leaf) {
  PlannerOptions options;
  options.algorithm = PlannerAlgorithm::kRbPomcpow;
  options.leaf_value = leaf;
  const auto planner =
      *Planner<Model>::Create(model, options, std::make_shared<QuadratureRuleCache>());
  RbpfOptions rb_options;
  rb_options.num_particles = 100;
  const auto rbpf = *RbParticleFilter<Model>::Create(model, rb_options, 1);
  PlannerBudget budget;
  budget.max_iterations = 500;
  uint64_t seed = 0;
  int64_t iterations = 0;
  for (auto _ : state) {
    absl::StatusOr<PlanResult> result = planner.PlanFromRb(
        rbpf.particles(), rbpf.weights(), rb_options.ukf, budget, ++seed, -1);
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
      return RbPomcpowIterations(state, MakeTwin(), leaf);
    case 2:
      return RbPomcpowIterations(state, MakeRuntimeTwin(), leaf);
    default:
      return RbPomcpowIterations(state, MakePlugin<Plugin4>(4), leaf);
  }
}
BENCHMARK(BM_RbPomcpowIteration)
    ->ArgNames({"model", "leaf"})
    ->ArgsProduct({{0, 1, 2}, {0, 2}})
    ->Unit(benchmark::kMillisecond);

// POMCPOW only (no RBPF of the model).
template <typename Model>
void PomcpowIterations(benchmark::State& state, std::shared_ptr<const Model> model) {
  PlannerOptions options;
  options.algorithm = PlannerAlgorithm::kPomcpow;
  options.leaf_value = LeafValueKind::kHeuristic;
  const auto planner =
      *Planner<Model>::Create(model, options, std::make_shared<QuadratureRuleCache>());
  SirpfOptions sir_options;
  sir_options.num_particles = 1000;
  const auto sirpf = *SirParticleFilter<Model>::Create(model, sir_options, 1);
  PlannerBudget budget;
  budget.max_iterations = 500;
  uint64_t seed = 0;
  int64_t iterations = 0;
  for (auto _ : state) {
    absl::StatusOr<PlanResult> result =
        planner.PlanFromStates(sirpf.particles(), sirpf.weights(), budget, ++seed, -1);
    iterations += result->iterations;
    benchmark::DoNotOptimize(result->best_action);
  }
  state.counters["time/iteration"] = benchmark::Counter(
      static_cast<double>(iterations), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_PomcpowIteration(benchmark::State& state) {
  switch (state.range(0)) {
    case 0:
      return PomcpowIterations(state, MakeTwin());
    case 2:
      return PomcpowIterations(state, MakeRuntimeTwin());
    default:
      return PomcpowIterations(state, MakePlugin<Plugin4>(4));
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
