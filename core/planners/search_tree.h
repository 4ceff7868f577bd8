#ifndef RBPLAN_CORE_PLANNERS_SEARCH_TREE_H_
#define RBPLAN_CORE_PLANNERS_SEARCH_TREE_H_

// The search tree shared by the four tree searches: belief nodes (histories h
// and hao) and action nodes (ha), held in arena vectors and linked by index,
// so that growing the tree never allocates one object per node and a whole
// tree is freed at once.
//
// What each algorithm hangs on a belief node (the particle lists B(hao) and
// W(hao) of POMCPOW, the observation o or its discretized key for POMCP) is
// kept in side arenas indexed by the node: the node itself stays small.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/models/rb_model.h"
#include "core/planners/plan_result.h"

namespace rbplan {
namespace planner_internal {

inline constexpr int32_t kNoNode = -1;

struct BeliefNode {
  int64_t visits = 0;             // N(h)
  int64_t observation_count = 0;  // M(hao): times o was generated at ha (0 at the root)
  // W(hao) is kept as weights relative to a reference log weight,
  // exp(log W − weight_reference), and their running sum (see
  // PomcpowSearch::AppendEntry).
  double weight_reference = -std::numeric_limits<double>::infinity();
  double weight_sum = 0.0;
  int32_t first_action = kNoNode;  // C(h), in insertion order
  int32_t last_action = kNoNode;
  int32_t num_actions = 0;         // |C(h)|
  int32_t first_entry = kNoNode;   // B(hao)/W(hao): head of the algorithm's entry list
  int32_t num_entries = 0;         // |B(hao)|
  int32_t next_sibling = kNoNode;  // the next child of the same action node
  int32_t depth = 0;               // 0 at the root
  uint64_t key_hash = 0;           // POMCP: hash of the observation key
};

struct ActionNode {
  int64_t visits = 0;                 // N(ha)
  double q = 0.0;                     // Q(ha)
  int64_t observation_count_sum = 0;  // Σ_o M(hao)
  int32_t action = -1;
  int32_t first_child = kNoNode;  // C(ha), in insertion order
  int32_t last_child = kNoNode;
  int32_t num_children = 0;  // |C(ha)|
  int32_t next_sibling = kNoNode;
};

// How the children of an action node are labelled: by the observation itself
// (POMCPOW, continuous observations) or by a discretized key (POMCP).
enum class ChildLabel { kObservation, kObservationKey };

class SearchTree {
 public:
  SearchTree(int observation_dim, ChildLabel label)
      : observation_dim_(observation_dim), label_(label) {
    Clear();
  }

  // Back to a root with no children; keeps the arenas' capacity.
  void Clear() {
    beliefs_.clear();
    actions_.clear();
    observations_.clear();
    keys_.clear();
    max_depth_ = 0;
    beliefs_.emplace_back();
    GrowLabelArena();
  }

  void Reserve(int64_t belief_nodes, int64_t action_nodes) {
    beliefs_.reserve(static_cast<size_t>(belief_nodes));
    actions_.reserve(static_cast<size_t>(action_nodes));
    if (label_ == ChildLabel::kObservation) {
      observations_.reserve(static_cast<size_t>(belief_nodes * observation_dim_));
    } else {
      keys_.reserve(static_cast<size_t>(belief_nodes * observation_dim_));
    }
  }

  static constexpr int32_t root() { return 0; }
  BeliefNode& belief(int32_t index) { return beliefs_[index]; }
  const BeliefNode& belief(int32_t index) const { return beliefs_[index]; }
  ActionNode& action(int32_t index) { return actions_[index]; }
  const ActionNode& action(int32_t index) const { return actions_[index]; }
  int64_t num_belief_nodes() const { return static_cast<int64_t>(beliefs_.size()); }
  int64_t num_action_nodes() const { return static_cast<int64_t>(actions_.size()); }
  // Depth of the deepest belief node created.
  int max_depth() const { return max_depth_; }
  int observation_dim() const { return observation_dim_; }

  // C(h) ← C(h) ∪ {a}; returns the new action node.
  int32_t AddActionChild(int32_t belief_index, int action) {
    const int32_t index = static_cast<int32_t>(actions_.size());
    actions_.emplace_back();
    actions_.back().action = action;
    BeliefNode& parent = beliefs_[belief_index];
    if (parent.last_action == kNoNode) {
      parent.first_action = index;
    } else {
      actions_[parent.last_action].next_sibling = index;
    }
    parent.last_action = index;
    ++parent.num_actions;
    return index;
  }

  // C(ha) ← C(ha) ∪ {o} with M(hao) = 1, labelled by the observation; `depth`
  // is the new node's (its parent belief node's + 1).
  int32_t AddObservationChild(int32_t action_index, int depth,
                              const ObservationVector& observation) {
    const int32_t index = AddBeliefChild(action_index, depth);
    double* stored = &observations_[static_cast<size_t>(index) * observation_dim_];
    for (int i = 0; i < observation_dim_; ++i) stored[i] = observation(i);
    return index;
  }

  // C(ha) ← C(ha) ∪ {key} with M(hao) = 1, labelled by a discretized key.
  int32_t AddKeyedChild(int32_t action_index, int depth, const int64_t* key, uint64_t hash) {
    const int32_t index = AddBeliefChild(action_index, depth);
    int64_t* stored = &keys_[static_cast<size_t>(index) * observation_dim_];
    for (int i = 0; i < observation_dim_; ++i) stored[i] = key[i];
    beliefs_[index].key_hash = hash;
    return index;
  }

  // The child of `action_index` whose key equals `key`, or kNoNode.
  int32_t FindKeyedChild(int32_t action_index, const int64_t* key, uint64_t hash) const {
    for (int32_t child = actions_[action_index].first_child; child != kNoNode;
         child = beliefs_[child].next_sibling) {
      if (beliefs_[child].key_hash != hash) continue;
      const int64_t* stored = &keys_[static_cast<size_t>(child) * observation_dim_];
      bool equal = true;
      for (int i = 0; i < observation_dim_ && equal; ++i) equal = stored[i] == key[i];
      if (equal) return child;
    }
    return kNoNode;
  }

  // The observation o that labels belief node `index` (POMCPOW trees).
  ObservationVector Observation(int32_t index) const {
    return Eigen::Map<const Eigen::VectorXd>(
        &observations_[static_cast<size_t>(index) * observation_dim_], observation_dim_);
  }

  // Root statistics: one entry per action in C(root) with N(ha) > 0, in the
  // order the actions were added.
  std::vector<ActionStatistics> RootStatistics() const {
    std::vector<ActionStatistics> statistics;
    for (int32_t a = beliefs_[root()].first_action; a != kNoNode; a = actions_[a].next_sibling) {
      if (actions_[a].visits == 0) continue;
      statistics.push_back({actions_[a].action, actions_[a].visits, actions_[a].q});
    }
    return statistics;
  }

  // The tree down to belief nodes of depth `max_depth` (and the action nodes
  // below them), flattened breadth first: nodes[0] is the root.
  // describe(index, &flat) is called on every belief node but the root, after
  // its counts are set: the search adds what it hangs on the node (its
  // observation, its belief summary; the searches' ExportTree).
  template <typename Describe>
  PlanTree Flatten(int max_depth, const Describe& describe) const;

  // The key of belief node `index` (POMCP trees).
  const int64_t* Key(int32_t index) const {
    return &keys_[static_cast<size_t>(index) * observation_dim_];
  }

 private:
  int32_t AddBeliefChild(int32_t action_index, int depth) {
    const int32_t index = static_cast<int32_t>(beliefs_.size());
    beliefs_.emplace_back();
    GrowLabelArena();
    beliefs_[index].depth = depth;
    if (depth > max_depth_) max_depth_ = depth;
    ActionNode& parent = actions_[action_index];
    if (parent.last_child == kNoNode) {
      parent.first_child = index;
    } else {
      beliefs_[parent.last_child].next_sibling = index;
    }
    parent.last_child = index;
    ++parent.num_children;
    beliefs_[index].observation_count = 1;
    ++parent.observation_count_sum;
    return index;
  }

  void GrowLabelArena() {
    if (label_ == ChildLabel::kObservation) {
      observations_.resize(observations_.size() + observation_dim_, 0.0);
    } else {
      keys_.resize(keys_.size() + observation_dim_, 0);
    }
  }

  int observation_dim_;
  ChildLabel label_;
  std::vector<BeliefNode> beliefs_;
  std::vector<ActionNode> actions_;
  std::vector<double> observations_;  // observation_dim_ per belief node
  std::vector<int64_t> keys_;         // observation_dim_ per belief node
  int max_depth_ = 0;
};

template <typename Describe>
PlanTree SearchTree::Flatten(int max_depth, const Describe& describe) const {
  PlanTree tree;
  struct Pending {
    bool is_belief;
    int32_t source;  // index in this tree
    int flat;        // index in tree.nodes
  };
  std::vector<Pending> queue;
  tree.nodes.emplace_back();
  queue.push_back({true, root(), 0});
  for (size_t head = 0; head < queue.size(); ++head) {
    const Pending item = queue[head];
    if (item.is_belief) {
      const BeliefNode& node = beliefs_[item.source];
      PlanTreeNode& flat = tree.nodes[item.flat];
      flat.kind = PlanTreeNode::Kind::kBelief;
      flat.depth = node.depth;
      flat.visits = node.visits;
      flat.observation_count = node.observation_count;
      flat.particles = node.num_entries;
      if (item.source != root()) describe(item.source, &flat);
      for (int32_t a = node.first_action; a != kNoNode; a = actions_[a].next_sibling) {
        const int child = static_cast<int>(tree.nodes.size());
        tree.nodes.emplace_back();
        tree.nodes[item.flat].children.push_back(child);
        tree.nodes[child].depth = node.depth;
        queue.push_back({false, a, child});
      }
    } else {
      const ActionNode& node = actions_[item.source];
      const int depth = tree.nodes[item.flat].depth;
      {
        PlanTreeNode& flat = tree.nodes[item.flat];
        flat.kind = PlanTreeNode::Kind::kAction;
        flat.action = node.action;
        flat.visits = node.visits;
        flat.q = node.q;
      }
      if (depth + 1 > max_depth) continue;
      for (int32_t b = node.first_child; b != kNoNode; b = beliefs_[b].next_sibling) {
        const int child = static_cast<int>(tree.nodes.size());
        tree.nodes.emplace_back();
        tree.nodes[item.flat].children.push_back(child);
        queue.push_back({true, b, child});
      }
    }
  }
  return tree;
}

}  // namespace planner_internal
}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_SEARCH_TREE_H_
