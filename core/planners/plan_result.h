#ifndef RBPLAN_CORE_PLANNERS_PLAN_RESULT_H_
#define RBPLAN_CORE_PLANNERS_PLAN_RESULT_H_

#include <cstdint>
#include <optional>
#include <vector>

namespace rbplan {

struct ActionStatistics {
  int action = 0;
  int64_t visits = 0;
  double q = 0.0;
};

enum class PlanStopReason { kIterations, kDeadline, kCancelled };

// One angle component of a tree node's belief (the heading θ for the
// localization model): circular moments of the node's particles, as the
// belief summary of a session has them (core/math/circular_statistics.h).
struct PlanTreeAngle {
  int component = 0;                   // its index in the state
  double circular_mean = 0.0;          // in (−π, π]; also mean[component]
  double mean_resultant_length = 1.0;  // R in [0, 1]
  double circular_stddev = 0.0;        // √(−2 ln R); +∞ when R = 0
};

// The belief a node's particles B(hao), weighted by W(hao), stand for, over
// the full state in the model's state order (localization: ξ, η, θ). An RB
// particle counts as its Gaussian after the update with the node's o (the
// particle the search goes on with from the node): the mean is the
// mixture's and the covariance is within + between, Σ wᵢ Cᵢ + Σ wᵢ dᵢ dᵢᵀ
// (dᵢ its mean's deviation); a full-state particle is a point. Angle components have their
// circular mean and deviations wrapped around it, as a session's belief
// summary. Only computed when a tree is exported, never during the search.
struct PlanTreeBelief {
  std::vector<double> mean;        // state_dim values
  std::vector<double> covariance;  // state_dim × state_dim, row-major
  std::vector<PlanTreeAngle> angles;
  // (1 / Σ w̄ᵢ²) / |B| of the normalized weights, in (0, 1].
  double normalized_ess = 1.0;
};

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
  // Belief nodes under an action: the observation o the tree keys the node
  // on (POMCPOW: the o that created it, sampled, or RB-POMCPOW's predicted
  // ô; POMCP: the centre of its key's cell, key × resolution). Empty at the
  // root and for action nodes.
  std::vector<double> observation;
  // Belief nodes with particles (POMCPOW's B(hao); POMCP keeps none, and the
  // root's are the plan's input belief): what they stand for.
  std::optional<PlanTreeBelief> belief;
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
