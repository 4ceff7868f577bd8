#ifndef RBPLAN_CORE_PLANNERS_TREE_POLICY_H_
#define RBPLAN_CORE_PLANNERS_TREE_POLICY_H_

// The decisions a tree search makes at a node: UCB action selection,
// progressive widening tests, NextAction, and the weighted choices of
// POMCPOW (an observation child w.p. M/ΣM, a particle w.p. W/ΣW).

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/math/rng.h"
#include "core/planners/search_tree.h"

namespace rbplan {
namespace planner_internal {

// argmax_{a ∈ C(h)} Q(ha) + c sqrt(log N(h) / N(ha)) (Algorithm 2, line 10;
// RB-POMCP line 11). A child with N(ha) = 0 has an infinite bonus: the first
// such child in C(h)'s order is chosen. Exact ties go to the earlier child.
inline int32_t SelectUcbAction(const SearchTree& tree, int32_t belief_index,
                               double exploration_constant) {
  const BeliefNode& node = tree.belief(belief_index);
  const double log_visits = node.visits > 0 ? std::log(static_cast<double>(node.visits)) : 0.0;
  int32_t best = kNoNode;
  double best_score = -std::numeric_limits<double>::infinity();
  for (int32_t a = node.first_action; a != kNoNode; a = tree.action(a).next_sibling) {
    const ActionNode& child = tree.action(a);
    if (child.visits == 0) return a;
    const double score =
        child.q + exploration_constant * std::sqrt(log_visits / static_cast<double>(child.visits));
    if (best == kNoNode || score > best_score) {
      best = a;
      best_score = score;
    }
  }
  return best;
}

// The progressive widening test |C| ≤ k N^α (Algorithm 2, lines 7 and 29),
// with N the visit count before this visit is counted (0^α = 1 for α = 0,
// 0 otherwise: either way the first child is admitted).
inline bool AllowsNewChild(int64_t children, int64_t visits, double k, double alpha) {
  return static_cast<double>(children) <= k * std::pow(static_cast<double>(visits), alpha);
}

// NextAction(h) (Algorithm 2, line 8): the untried actions in a seeded random
// order, i.e. a uniformly random action not yet in C(h). Returns -1 when every
// action is in C(h). `scratch` is reused between calls (no allocation per step).
inline int NextUntriedAction(const SearchTree& tree, int32_t belief_index, int num_actions,
                             Rng& rng, std::vector<char>* scratch) {
  const BeliefNode& node = tree.belief(belief_index);
  const int untried = num_actions - node.num_actions;
  if (untried <= 0) return -1;
  std::vector<char>& tried = *scratch;
  tried.assign(static_cast<size_t>(num_actions), 0);
  for (int32_t a = node.first_action; a != kNoNode; a = tree.action(a).next_sibling) {
    tried[static_cast<size_t>(tree.action(a).action)] = 1;
  }
  int pick = static_cast<int>(rng.UniformInt(static_cast<uint64_t>(untried)));
  for (int action = 0; action < num_actions; ++action) {
    if (tried[static_cast<size_t>(action)]) continue;
    if (pick-- == 0) return action;
  }
  return -1;  // unreachable
}

// Fills `order` with a uniformly random permutation of the actions (POMCP
// creates all of C(h) at once, in this order, so that the untried-first rule
// of UCB does not always favour low action indices).
inline void RandomActionOrder(int num_actions, Rng& rng, std::vector<int>* order) {
  order->resize(static_cast<size_t>(num_actions));
  for (int i = 0; i < num_actions; ++i) (*order)[static_cast<size_t>(i)] = i;
  for (int i = num_actions - 1; i > 0; --i) {
    const int j = static_cast<int>(rng.UniformInt(static_cast<uint64_t>(i + 1)));
    std::swap((*order)[static_cast<size_t>(i)], (*order)[static_cast<size_t>(j)]);
  }
}

// o ∈ C(ha) w.p. M(hao) / Σ_o M(hao) (Algorithm 2, line 33).
inline int32_t SelectObservationChild(const SearchTree& tree, int32_t action_index, Rng& rng) {
  const ActionNode& node = tree.action(action_index);
  int64_t pick =
      static_cast<int64_t>(rng.UniformInt(static_cast<uint64_t>(node.observation_count_sum)));
  int32_t child = node.first_child;
  for (; child != kNoNode; child = tree.belief(child).next_sibling) {
    pick -= tree.belief(child).observation_count;
    if (pick < 0) return child;
  }
  return node.last_child;  // unreachable while the counts are consistent
}

// One step of a simulation's path through the tree, kept for the back-up.
struct PathStep {
  int32_t belief;       // h
  int32_t action;       // ha
  double reward;        // r̂ (or r) of the step taken
  double continuation;  // 1 − p_term of that step
};

// The updates after the recursive call, from the deepest step up:
// total ← r + γ (1 − p_term) V (Algorithm 2, lines 40/44; RB-POMCP line 14),
// N(h) ← N(h) + 1, N(ha) ← N(ha) + 1, Q(ha) ← Q(ha) + (total − Q(ha)) / N(ha)
// (Algorithm 2, lines 46–48; RB-POMCP lines 15–17). `leaf_value` is what the
// deepest call returned (0, or a rollout).
inline void BackUpPath(SearchTree& tree, const std::vector<PathStep>& path, double discount,
                       double leaf_value) {
  double value = leaf_value;
  for (size_t i = path.size(); i-- > 0;) {
    const PathStep& step = path[i];
    value = step.reward + discount * step.continuation * value;
    ++tree.belief(step.belief).visits;
    ActionNode& action = tree.action(step.action);
    ++action.visits;
    action.q += (value - action.q) / static_cast<double>(action.visits);
  }
}

}  // namespace planner_internal
}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_TREE_POLICY_H_
