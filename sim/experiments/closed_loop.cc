#include "sim/experiments/closed_loop.h"

#include <algorithm>
#include <chrono>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/models/localization/localization_scenario.h"

namespace rbplan::sim::experiments {

absl::StatusOr<EpisodeRecord> PlayEpisode(const PlannerPoint& point, uint64_t world_seed,
                                          const std::shared_ptr<QuadratureRuleCache>& rules,
                                          const WorldFactories* worlds) {
  AgentConfig config = point.agent;
  config.seed = AgentSeed(world_seed);
  absl::StatusOr<std::unique_ptr<PlanningAgent>> agent = PlanningAgent::Create(config, rules);
  if (!agent.ok()) return agent.status();
  absl::StatusOr<std::unique_ptr<TrueWorld>> world =
      (worlds != nullptr ? *worlds : WorldFactories::BuiltIn()).Create(*config.scenario,
                                                                       world_seed);
  if (!world.ok()) return world.status();
  EpisodeRecord record;
  TrueWorld& truth = **world;
  record.upper_bound = truth.upper_bound();
  while (!truth.done()) {
    absl::StatusOr<PlanResult> plan = (*agent)->Plan(point.budget);
    if (!plan.ok()) return plan.status();
    record.plan_seconds += static_cast<double>(plan->elapsed_nanos) * 1e-9;
    record.iterations += plan->iterations;
    ++record.plans;
    absl::StatusOr<WorldStep> step = truth.Step(plan->best_action);
    if (!step.ok()) return step.status();
    if (truth.done()) break;  // no plan follows, so the last update is not needed
    const auto update_start = std::chrono::steady_clock::now();
    absl::StatusOr<FilterStepReport> report =
        (*agent)->UpdateBelief(plan->best_action, step->observation);
    if (!report.ok()) return report.status();
    record.update_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - update_start).count();
    ++record.updates;
  }
  record.discounted_return = truth.discounted_return();
  record.outcome = truth.outcome();
  record.outcome_name = truth.outcome_name();
  record.steps = truth.steps();
  return record;
}

PointSummary SummarizeEpisodes(const std::vector<EpisodeRecord>& records) {
  PointSummary summary;
  summary.episodes = static_cast<int>(records.size());
  std::vector<double> returns, bounds;
  double steps = 0, plan_seconds = 0, iterations = 0, plans = 0, goals = 0, obstacles = 0;
  double update_seconds = 0, updates = 0;
  for (const EpisodeRecord& r : records) {
    returns.push_back(r.discounted_return);
    bounds.push_back(r.upper_bound);
    steps += r.steps;
    plan_seconds += r.plan_seconds;
    iterations += static_cast<double>(r.iterations);
    plans += r.plans;
    update_seconds += r.update_seconds;
    updates += r.updates;
    goals += r.outcome == EpisodeOutcome::kGoal;
    obstacles += r.outcome == EpisodeOutcome::kObstacle;
  }
  const double n = std::max<double>(1.0, static_cast<double>(records.size()));
  summary.mean_return = Mean(returns);
  summary.se_return = StandardError(returns);
  summary.mean_upper_bound = Mean(bounds);
  summary.goal_rate = goals / n;
  summary.obstacle_rate = obstacles / n;
  summary.mean_steps = steps / n;
  summary.mean_plan_ms = plans > 0 ? 1e3 * plan_seconds / plans : 0.0;
  summary.mean_update_ms = updates > 0 ? 1e3 * update_seconds / updates : 0.0;
  summary.mean_iterations = plans > 0 ? iterations / plans : 0.0;
  return summary;
}

std::pair<double, double> PairedReturnDifference(const std::vector<EpisodeRecord>& a,
                                                 const std::vector<EpisodeRecord>& b) {
  std::vector<double> d;
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) {
    d.push_back(a[i].discounted_return - b[i].discounted_return);
  }
  return {Mean(d), StandardError(d)};
}

absl::StatusOr<MapPointRecords> PlayOnMaps(const std::vector<PlannerPoint>& points,
                                           const std::vector<NamedMap>& maps, int episodes,
                                           uint64_t seed, int threads,
                                           const std::shared_ptr<QuadratureRuleCache>& rules) {
  const int num_points = static_cast<int>(points.size());
  const int num_maps = static_cast<int>(maps.size());
  MapPointRecords records(
      static_cast<size_t>(num_maps),
      std::vector<std::vector<EpisodeRecord>>(
          static_cast<size_t>(num_points),
          std::vector<EpisodeRecord>(static_cast<size_t>(std::max(episodes, 0)))));
  const absl::Status status =
      ParallelFor(num_maps * std::max(episodes, 0) * num_points, threads, [&](int job) {
        const int p = job % num_points;
        const int e = (job / num_points) % episodes;
        const int m = job / (num_points * episodes);
        PlannerPoint point = points[static_cast<size_t>(p)];
        point.agent.scenario = MakeLocalizationScenario(maps[static_cast<size_t>(m)].scenario);
        absl::StatusOr<EpisodeRecord> record =
            PlayEpisode(point, seed + static_cast<uint64_t>(e), rules);
        if (!record.ok()) {
          return absl::Status(record.status().code(),
                              absl::StrCat(maps[static_cast<size_t>(m)].name, " ", point.label,
                                           " episode ", e, ": ", record.status().message()));
        }
        records[static_cast<size_t>(m)][static_cast<size_t>(p)][static_cast<size_t>(e)] = *record;
        return absl::OkStatus();
      });
  if (!status.ok()) return status;
  return records;
}

absl::StatusOr<PointSummary> RunPoint(const PlannerPoint& point, const ExperimentSettings& settings,
                                      const std::shared_ptr<QuadratureRuleCache>& rules) {
  std::vector<EpisodeRecord> records(static_cast<size_t>(settings.episodes));
  absl::Status status = ParallelFor(settings.episodes, settings.threads, [&](int i) {
    absl::StatusOr<EpisodeRecord> record = PlayEpisode(point, WorldSeed(settings, i), rules);
    if (!record.ok()) {
      return absl::Status(record.status().code(), absl::StrCat(point.label, ", episode ", i, ": ",
                                                               record.status().message()));
    }
    records[static_cast<size_t>(i)] = *record;
    return absl::OkStatus();
  });
  if (!status.ok()) return status;
  return SummarizeEpisodes(records);
}

namespace {

// Section IV's points keep the paper's configuration (PlannerPreset
// ("paper")), so that they measure what the paper describes whatever the
// tuned defaults are (those are map_experiments.h's).
PlannerOptions PaperOptions() { return *PlannerPreset("paper"); }

}  // namespace

PlannerPoint RbPomcpowPoint(int smolyak_level, int iterations) {
  PlannerPoint point;
  point.agent.planner = PaperOptions();
  point.label = absl::StrCat("rb-pomcpow q=", smolyak_level);
  point.filter_label = "rbpf-100";
  point.agent.filter = FilterKind::kRbpf;
  point.agent.rbpf.num_particles = 100;
  point.agent.planner.algorithm = PlannerAlgorithm::kRbPomcpow;
  // The paper's setting: the sparse grid in Simulate, the mean in Rollout.
  point.agent.planner.simulate_quadrature = {QuadratureKind::kSmolyak, smolyak_level};
  point.agent.planner.rollout_quadrature = {QuadratureKind::kMean, 1};
  point.agent.planner.max_iterations = iterations;
  point.budget.max_iterations = iterations;
  return point;
}

PlannerPoint PomcpowSirpfPoint(int iterations) {
  PlannerPoint point;
  point.agent.planner = PaperOptions();
  point.label = "pomcpow";
  point.filter_label = "sirpf-1000";
  point.agent.filter = FilterKind::kSirpf;
  point.agent.sirpf.num_particles = 1000;
  point.agent.planner.algorithm = PlannerAlgorithm::kPomcpow;
  point.agent.planner.max_iterations = iterations;
  point.budget.max_iterations = iterations;
  return point;
}

PlannerPoint PomcpowRbSampledPoint(int iterations) {
  PlannerPoint point;
  point.agent.planner = PaperOptions();
  point.label = "pomcpow-rb-sampled";
  point.filter_label = "rbpf-100";
  point.agent.filter = FilterKind::kRbpf;
  point.agent.rbpf.num_particles = 100;
  point.agent.planner.algorithm = PlannerAlgorithm::kPomcpowRbSampled;
  point.agent.planner.max_iterations = iterations;
  point.budget.max_iterations = iterations;
  return point;
}

}  // namespace rbplan::sim::experiments
