// Splitting the iteration cap over trees and merging their root statistics
// (root_parallel.h).

#include "core/planners/root_parallel.h"

#include <algorithm>
#include <map>
#include <utility>
#include <vector>

namespace rbplan {
namespace planner_internal {

std::vector<int64_t> SplitIterations(int64_t total_iterations, int trees) {
  std::vector<int64_t> shares;
  if (total_iterations <= 0 || trees <= 0) return shares;
  const int64_t used = std::min<int64_t>(trees, total_iterations);
  const int64_t base = total_iterations / used;
  const int64_t remainder = total_iterations % used;
  shares.reserve(static_cast<size_t>(used));
  for (int64_t t = 0; t < used; ++t) shares.push_back(base + (t < remainder ? 1 : 0));
  return shares;
}

int BestActionIndex(const std::vector<ActionStatistics>& actions) {
  int best = -1;
  for (int i = 0; i < static_cast<int>(actions.size()); ++i) {
    const ActionStatistics& candidate = actions[i];
    if (candidate.visits <= 0) continue;
    if (best < 0) {
      best = i;
      continue;
    }
    const ActionStatistics& incumbent = actions[best];
    if (candidate.q > incumbent.q ||
        (candidate.q == incumbent.q &&
         (candidate.visits > incumbent.visits ||
          (candidate.visits == incumbent.visits && candidate.action < incumbent.action)))) {
      best = i;
    }
  }
  return best;
}

PlanResult MergeTreeOutcomes(std::vector<TreeOutcome> outcomes, bool keep_trees) {
  PlanResult result;
  struct Sum {
    int64_t visits = 0;
    double weighted_q = 0.0;
    double single_q = 0.0;
    int trees = 0;
  };
  std::map<int, Sum> sums;  // ordered by action index
  bool cancelled = false;
  bool deadline = false;
  for (const TreeOutcome& outcome : outcomes) {
    for (const ActionStatistics& action : outcome.root_actions) {
      Sum& sum = sums[action.action];
      sum.visits += action.visits;
      sum.weighted_q += static_cast<double>(action.visits) * action.q;
      sum.single_q = action.q;
      ++sum.trees;
    }
    result.iterations += outcome.iterations;
    result.tree_nodes += outcome.tree_nodes;
    result.max_depth_reached = std::max(result.max_depth_reached, outcome.max_depth);
    cancelled = cancelled || outcome.stop_reason == PlanStopReason::kCancelled;
    deadline = deadline || outcome.stop_reason == PlanStopReason::kDeadline;
  }
  for (const auto& [action, sum] : sums) {
    const double q =
        sum.trees == 1 ? sum.single_q : sum.weighted_q / static_cast<double>(sum.visits);
    result.actions.push_back({action, sum.visits, q});
  }
  result.stop_reason = cancelled  ? PlanStopReason::kCancelled
                       : deadline ? PlanStopReason::kDeadline
                                  : PlanStopReason::kIterations;
  const int best = BestActionIndex(result.actions);
  if (best >= 0) {
    result.best_action = result.actions[best].action;
    result.best_q = result.actions[best].q;
    result.best_visits = result.actions[best].visits;
  }
  if (keep_trees) {
    result.trees.reserve(outcomes.size());
    for (TreeOutcome& outcome : outcomes) result.trees.push_back(std::move(outcome.tree));
  }
  return result;
}

}  // namespace planner_internal
}  // namespace rbplan
