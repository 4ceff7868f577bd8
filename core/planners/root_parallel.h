#ifndef RBPLAN_CORE_PLANNERS_ROOT_PARALLEL_H_
#define RBPLAN_CORE_PLANNERS_ROOT_PARALLEL_H_

// Root parallelism (docs/ARCHITECTURE.md, Planners): `threads` independent trees, each with its
// own generator Rng(seed).Fork(tree index), whose root statistics are merged.
//
// Iterations: a cap of N over T trees gives tree t ⌊N / T⌋ iterations, plus
// one for the first N mod T trees; when N < T only N trees run. The time
// budget and cancellation are shared (every tree has the same deadline).
// When only the iteration cap binds, each tree's work is a function of its
// seed and its share alone, and the merge goes in tree order, so a plan is
// the same bit for bit whatever the threads' timing.

#include <cstdint>
#include <thread>
#include <utility>
#include <vector>

#include "core/planners/plan_result.h"

namespace rbplan {
namespace planner_internal {

// What one tree's search produced.
struct TreeOutcome {
  std::vector<ActionStatistics> root_actions;  // C(root) with N(ha) > 0
  int64_t iterations = 0;
  PlanStopReason stop_reason = PlanStopReason::kIterations;
  int64_t tree_nodes = 0;
  int max_depth = 0;
  PlanTree tree;  // filled when the caller asked for it
};

// The iteration share of each tree (see above); only trees with a share > 0
// are listed.
std::vector<int64_t> SplitIterations(int64_t total_iterations, int trees);

// Runs run_tree(t) for t = 0..trees−1: tree 0 on the calling thread, the
// others on their own std::threads; returns when all are done.
template <typename Fn>
void RunTrees(int trees, Fn&& run_tree) {
  std::vector<std::thread> workers;
  workers.reserve(static_cast<size_t>(trees > 1 ? trees - 1 : 0));
  for (int t = 1; t < trees; ++t) workers.emplace_back([&run_tree, t] { run_tree(t); });
  run_tree(0);
  for (std::thread& worker : workers) worker.join();
}

// Merges the trees' root statistics: per action, the visits are summed and
// Q is the visit-weighted mean Σ_t N_t Q_t / Σ_t N_t (an action seen by one
// tree keeps that tree's Q exactly). The best action is the argmax of Q among
// the visited root actions; ties go to more visits, then to the lower index.
// The stop reason is cancellation if any tree was cancelled, else the
// deadline if any tree stopped on it, else the iteration cap. Fills every
// field except elapsed_nanos.
PlanResult MergeTreeOutcomes(std::vector<TreeOutcome> outcomes, bool keep_trees);

// The best entry of `actions` by the rule above; -1 when empty.
int BestActionIndex(const std::vector<ActionStatistics>& actions);

}  // namespace planner_internal
}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_ROOT_PARALLEL_H_
