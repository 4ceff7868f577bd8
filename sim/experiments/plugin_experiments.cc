#include "sim/experiments/plugin_experiments.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/models/plugin/plugin_scenario.h"
#include "core/quadrature/rule_cache.h"
#include "plugins/model_plugin_library.h"
#include "sim/experiments/closed_loop.h"
#include "world/models/plugin/plugin_world.h"

namespace rbplan::sim::experiments {
namespace {

constexpr char kLightDark[] = "light-dark";

// The arms at one dimension: the paper's method against the full-state
// baseline, each with its filter's default particle count (RBPF 100, SIR
// 1,000: the service's defaults) and the planner's defaults, one budget;
// and the paper's method with the tensor Gauss-Hermite rules that were the
// default before "auto" (simulate_quadrature GH 3, rollout_quadrature GH 2:
// 3^n and 2^n points over an n-dimensional analytic part, where auto takes
// the 2n-point cubature from n = 5 and n = 7; docs/ARCHITECTURE.md,
// Quadrature), so that the change is measured on the same seeds.
std::vector<PlannerPoint> Arms(std::shared_ptr<const Scenario> scenario, int64_t budget_nanos) {
  std::vector<PlannerPoint> arms(3);
  arms[0].label = "rb-pomcpow";
  arms[0].filter_label = "rbpf-100";
  arms[0].agent.filter = FilterKind::kRbpf;
  arms[0].agent.rbpf.num_particles = 100;
  arms[0].agent.planner.algorithm = PlannerAlgorithm::kRbPomcpow;
  arms[1] = arms[0];
  arms[1].label = "rb-pomcpow-tensor";
  arms[1].agent.planner.simulate_quadrature = {QuadratureKind::kGaussHermite, 3};
  arms[1].agent.planner.rollout_quadrature = {QuadratureKind::kGaussHermite, 2};
  arms[2].label = "pomcpow";
  arms[2].filter_label = "sirpf-1000";
  arms[2].agent.filter = FilterKind::kSirpf;
  arms[2].agent.sirpf.num_particles = 1000;
  arms[2].agent.planner.algorithm = PlannerAlgorithm::kPomcpow;
  for (PlannerPoint& arm : arms) {
    arm.agent.scenario = scenario;
    // Time alone ends a plan: equal time, whatever an iteration costs.
    arm.agent.planner.max_iterations = PlannerOptions::kMaxIterations;
    arm.budget.max_iterations = PlannerOptions::kMaxIterations;
    arm.budget.time_budget_nanos = budget_nanos;
  }
  return arms;
}

}  // namespace

absl::Status RunLightDarkSweep(const ExperimentSettings& settings) {
  if (settings.model_plugin_dir.empty()) {
    return absl::InvalidArgumentError(
        "light_dark_sweep: needs --model_plugin_dir, a directory holding the light-dark example "
        "plug-in (examples/light_dark_plugin; built as "
        "build/tests/plugins/librbplan_example_light_dark.so)");
  }
  absl::StatusOr<plugins::ModelPluginSet> loaded = plugins::ModelPluginSet::LoadDirectory(
      settings.model_plugin_dir, {"localization", "search_rescue"});
  if (!loaded.ok()) return loaded.status();
  const std::shared_ptr<const PluginModelFamily> family = loaded->Find(kLightDark);
  if (family == nullptr) {
    return absl::NotFoundError(absl::StrCat("light_dark_sweep: no light-dark plug-in in ",
                                            settings.model_plugin_dir));
  }
  WorldFactories worlds;
  if (absl::Status added = worlds.Add(kLightDark, MakePluginWorld); !added.ok()) {
    return added;
  }

  const std::vector<int> dimensions =
      settings.quick ? std::vector<int>{2, 6} : std::vector<int>{2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  const int64_t budget_nanos = settings.quick ? 10'000'000 : 50'000'000;
  const int episodes = settings.episodes;
  const auto rules = std::make_shared<QuadratureRuleCache>();

  CsvTable table({"d", "planner", "filter", "episodes", "mean_return", "se_return", "goal_rate",
                  "miss_rate", "mean_steps", "mean_plan_ms", "mean_iterations"});
  CsvTable paired({"d", "rb_minus_pomcpow", "se", "tensor_minus_pomcpow", "se_tensor",
                   "rb_minus_tensor", "se_rb_minus_tensor", "episodes"});
  for (const int d : dimensions) {
    // The goal's radius grows as √d: the declare test is on the norm of
    // the error, whose size at a fixed error per axis grows as √d, so a
    // fixed radius would make the goal harder in every dimension for a
    // reason that is not the belief's (at the example's radius 1, neither
    // planner ever declared at d = 6: every episode ran to the step limit).
    absl::StatusOr<std::vector<double>> values = family->ResolveParameters(
        {{"dimension", d}, {"goal_radius", std::sqrt(static_cast<double>(d))}}, "light-dark");
    if (!values.ok()) return values.status();
    absl::StatusOr<std::shared_ptr<const PluginModel>> model =
        family->Create(*values, "light-dark");
    if (!model.ok()) return model.status();
    const std::vector<PlannerPoint> arms =
        Arms(std::make_shared<PluginScenario>(*std::move(model)), budget_nanos);
    // Episode-major, the two arms of an episode next to each other: both
    // see the same machine load.
    std::vector<std::vector<EpisodeRecord>> records(arms.size(),
                                                    std::vector<EpisodeRecord>(episodes));
    const int jobs = episodes * static_cast<int>(arms.size());
    absl::Status played = ParallelFor(jobs, settings.threads, [&](int job) -> absl::Status {
      const int episode = job / static_cast<int>(arms.size());
      const int arm = job % static_cast<int>(arms.size());
      absl::StatusOr<EpisodeRecord> record =
          PlayEpisode(arms[arm], WorldSeed(settings, episode), rules, &worlds);
      if (!record.ok()) {
        return absl::Status(record.status().code(),
                            absl::StrCat("d ", d, ", ", arms[arm].label, ", episode ", episode,
                                         ": ", record.status().message()));
      }
      records[arm][episode] = *std::move(record);
      return absl::OkStatus();
    });
    if (!played.ok()) return played;
    for (size_t arm = 0; arm < arms.size(); ++arm) {
      const PointSummary summary = SummarizeEpisodes(records[arm]);
      double goals = 0, misses = 0;
      for (const EpisodeRecord& r : records[arm]) {
        goals += r.outcome_name == "goal";
        misses += r.outcome_name == "miss";
      }
      table.AddRow({Cell(d), arms[arm].label, arms[arm].filter_label, Cell(summary.episodes),
                    Cell(summary.mean_return), Cell(summary.se_return), Cell(goals / episodes),
                    Cell(misses / episodes), Cell(summary.mean_steps), Cell(summary.mean_plan_ms),
                    Cell(summary.mean_iterations)});
    }
    const auto [difference, se] = PairedReturnDifference(records[0], records[2]);
    const auto [tensor, tensor_se] = PairedReturnDifference(records[1], records[2]);
    const auto [change, change_se] = PairedReturnDifference(records[0], records[1]);
    paired.AddRow({Cell(d), Cell(difference), Cell(se), Cell(tensor), Cell(tensor_se),
                   Cell(change), Cell(change_se), Cell(episodes)});
    std::printf(
        "light_dark_sweep: d=%d minus pomcpow: rb-pomcpow %+.2f +- %.2f, tensor %+.2f +- %.2f; "
        "rb-pomcpow minus tensor %+.2f +- %.2f\n",
        d, difference, se, tensor, tensor_se, change, change_se);
    std::fflush(stdout);
  }
  const std::string path = OutputPath(settings, "light_dark_sweep.csv");
  const std::string paired_path = OutputPath(settings, "light_dark_sweep_paired.csv");
  if (absl::Status s = table.Write(path); !s.ok()) return s;
  if (absl::Status s = paired.Write(paired_path); !s.ok()) return s;
  const int rows = static_cast<int>(dimensions.size());
  if (absl::Status s = CheckCsv(path, 3 * rows,
                                {"mean_return", "se_return", "goal_rate", "mean_iterations"});
      !s.ok()) {
    return s;
  }
  return CheckCsv(paired_path, rows,
                  {"rb_minus_pomcpow", "se", "tensor_minus_pomcpow", "se_tensor",
                   "rb_minus_tensor", "se_rb_minus_tensor"});
}

}  // namespace rbplan::sim::experiments
