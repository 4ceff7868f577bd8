#ifndef RBPLAN_SIM_EXPERIMENTS_CLOSED_LOOP_H_
#define RBPLAN_SIM_EXPERIMENTS_CLOSED_LOOP_H_

// Closed-loop episodes through the public agent interface: the true world
// (world/world.h) steps, the agent's belief is updated with what it returns,
// one plan per step. The reward experiments run batches of these.

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "core/agent/planning_agent.h"
#include "core/planners/planner_budget.h"
#include "core/quadrature/rule_cache.h"
#include "sim/experiments/experiment_common.h"
#include "world/maps/map_family.h"
#include "world/world.h"

namespace rbplan::sim::experiments {

// One planner configuration of a grid: the agent (filter + planner) and the
// per-plan budget.
struct PlannerPoint {
  std::string label;         // e.g. "rb-pomcpow q=3"
  AgentConfig agent;         // seed is overwritten per episode
  PlannerBudget budget;      // iterations and/or wall clock
  std::string filter_label;  // e.g. "rbpf-100"
};

struct EpisodeRecord {
  double discounted_return = 0.0;
  double upper_bound = 0.0;
  EpisodeOutcome outcome = EpisodeOutcome::kRunning;
  // TrueWorld::outcome_name(): a plug-in's terminal event by its name.
  std::string outcome_name;
  int steps = 0;
  double plan_seconds = 0.0;  // summed over the episode's plans
  int64_t iterations = 0;     // summed tree iterations
  int plans = 0;
  double update_seconds = 0.0;  // summed over the belief updates (wall clock)
  int updates = 0;
};

// Plays one episode of `point` in the world seeded `world_seed`, made by
// `worlds` (null: WorldFactories::BuiltIn(); plug-in models bring theirs).
absl::StatusOr<EpisodeRecord> PlayEpisode(const PlannerPoint& point, uint64_t world_seed,
                                          const std::shared_ptr<QuadratureRuleCache>& rules,
                                          const WorldFactories* worlds = nullptr);

// The aggregate of a batch of episodes of one point.
struct PointSummary {
  int episodes = 0;
  double mean_return = 0.0;
  double se_return = 0.0;
  double goal_rate = 0.0;
  double obstacle_rate = 0.0;
  double mean_steps = 0.0;
  double mean_plan_ms = 0.0;     // over every plan of every episode
  double mean_update_ms = 0.0;   // over every belief update of every episode
  double mean_iterations = 0.0;  // per plan
  double mean_upper_bound = 0.0;
};

// The aggregate of `records` (one point's episodes).
PointSummary SummarizeEpisodes(const std::vector<EpisodeRecord>& records);

// Mean and standard error of the discounted return of a minus that of b over
// common episodes (a[i] and b[i] played the same world seed).
std::pair<double, double> PairedReturnDifference(const std::vector<EpisodeRecord>& a,
                                                 const std::vector<EpisodeRecord>& b);

// Episodes of every point on every map with common random numbers:
// episode e of every point on every map plays the world seeded `seed + e`,
// so that the paired difference of two points over (map, episode) is the
// difference the planners make. Each map's scenario replaces the points'
// own. Jobs run on `threads` workers, episode-major with the points of one
// episode next to each other (every point sees the same machine load).
// Returns records[map][point][episode]; the first failing episode's error
// otherwise, naming its map, point and episode.
using MapPointRecords = std::vector<std::vector<std::vector<EpisodeRecord>>>;
absl::StatusOr<MapPointRecords> PlayOnMaps(const std::vector<PlannerPoint>& points,
                                           const std::vector<NamedMap>& maps, int episodes,
                                           uint64_t seed, int threads,
                                           const std::shared_ptr<QuadratureRuleCache>& rules);

// Plays settings.episodes episodes of `point` (world seeds base + i) on
// settings.threads workers and summarizes them.
absl::StatusOr<PointSummary> RunPoint(const PlannerPoint& point, const ExperimentSettings& settings,
                                      const std::shared_ptr<QuadratureRuleCache>& rules);

// Standard agents of Section IV, with the paper's configuration
// (PlannerPreset("paper")) for every planner.
PlannerPoint RbPomcpowPoint(int smolyak_level, int iterations);
PlannerPoint PomcpowSirpfPoint(int iterations);
PlannerPoint PomcpowRbSampledPoint(int iterations);

}  // namespace rbplan::sim::experiments

#endif  // RBPLAN_SIM_EXPERIMENTS_CLOSED_LOOP_H_
