#ifndef RBPLAN_CORE_PLANNERS_PLAN_RESULT_H_
#define RBPLAN_CORE_PLANNERS_PLAN_RESULT_H_

#include <cstdint>
#include <vector>

namespace rbplan {

struct ActionStatistics {
  int action = 0;
  int64_t visits = 0;
  double q = 0.0;
};

enum class PlanStopReason { kIterations, kDeadline, kCancelled };

// A node of the returned tree (down to the requested depth), flattened:
// children are given by index into PlanTree::nodes.
struct PlanTreeNode {
  enum class Kind { kBelief, kAction };
  Kind kind = Kind::kBelief;
  int depth = 0;          // belief nodes: 0 at the root; action nodes: their parent's
  int action = -1;        // action nodes: the action
  int64_t visits = 0;     // N(h) or N(ha)
  double q = 0.0;         // action nodes: Q(ha)
  int64_t observation_count = 0;  // belief nodes under an action: M(hao)
  int particles = 0;      // belief nodes: |B(hao)|
  std::vector<int> children;
};

struct PlanTree {
  std::vector<PlanTreeNode> nodes;  // nodes[0] is the root
};

struct PlanResult {
  int best_action = 0;
  double best_q = 0.0;
  int64_t best_visits = 0;
  std::vector<ActionStatistics> actions;  // every action tried at the root
  int64_t iterations = 0;
  int64_t elapsed_nanos = 0;
  int64_t tree_nodes = 0;       // belief and action nodes, over all trees
  int max_depth_reached = 0;    // deepest belief node created
  PlanStopReason stop_reason = PlanStopReason::kIterations;
  std::vector<PlanTree> trees;  // one per thread, when requested
};

}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_PLAN_RESULT_H_
