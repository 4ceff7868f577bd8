#ifndef RBPLAN_CORE_PLANNERS_POMCP_SEARCH_H_
#define RBPLAN_CORE_PLANNERS_POMCP_SEARCH_H_

// The control flow of POMCP (Silver & Veness 2010) as the paper's appendix
// writes it for RB-POMCP; line numbers below are the appendix algorithm's.
// Every history node holds all actions (no widening); a history's children
// are keyed by the discretized observation (observation_key.h).
//
// The generative step is left to a Stepper (static polymorphism):
//
//   using Particle;
//   struct Step { Particle next; ObservationVector observation;
//                 double reward; double continuation; };
//   // Lines 12–13: the step and the particle that continues it.
//   Step Advance(const Particle& p, int action, Rng&);
//   double Rollout(const Particle& p, int depth, Rng&);       // line 9
//
// Like pomcpow_search.h, Simulate is a loop down the tree followed by the
// back-up of lines 14–17 along the path. The root is in T from the start
// (with its actions); POMCP's particle sets B(h) are not kept, because the
// tree is not reused between plans.

#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "core/math/rng.h"
#include "core/planners/expected_transition.h"
#include "core/planners/observation_key.h"
#include "core/planners/search_tree.h"
#include "core/planners/tree_policy.h"

namespace rbplan {
namespace planner_internal {

struct PomcpParameters {
  int num_actions = 1;
  double discount = 1.0;
  int max_depth = 1;
  double exploration_constant = 0.0;
  double discount_epsilon = 0.0;
  double observation_key_resolution = 1.0;
};

template <typename Stepper>
class PomcpSearch {
 public:
  using Particle = typename Stepper::Particle;

  PomcpSearch(Stepper stepper, const PomcpParameters& parameters, int observation_dim,
              int64_t expected_iterations)
      : stepper_(std::move(stepper)),
        parameters_(parameters),
        tree_(observation_dim, ChildLabel::kObservationKey),
        keyer_(observation_dim, parameters.observation_key_resolution) {
    const int64_t nodes = expected_iterations + 16;
    tree_.Reserve(nodes, nodes * parameters.num_actions);
    path_.reserve(static_cast<size_t>(parameters.max_depth));
  }

  // One iteration: Simulate(p, root, 0) with p ~ b drawn by the caller.
  void Simulate(const Particle& root_particle, Rng& rng) {
    path_.clear();
    if (tree_.belief(SearchTree::root()).num_actions == 0) AddAllActions(SearchTree::root(), rng);
    int32_t node = SearchTree::root();
    int32_t parent_action = kNoNode;  // when node == kNoNode: the history is haô of this
    int depth = 0;
    double discount_power = 1.0;  // γ^depth
    Particle particle = root_particle;
    double leaf_value = 0.0;
    while (true) {
      // Lines 2–4: γ^depth < ε (and the depth cap d_max) end the simulation.
      if (discount_power < parameters_.discount_epsilon || depth >= parameters_.max_depth) break;
      if (node == kNoNode) {
        // Lines 5–9: a history not in T is added with T(ha) = (0, 0, ∅) for
        // every action, and its value is a rollout.
        node = tree_.AddKeyedChild(parent_action, depth, keyer_.key(), keyer_.hash());
        AddAllActions(node, rng);
        leaf_value = stepper_.Rollout(particle, depth, rng);
        break;
      }
      // Line 11: a ← argmax_b V(hb) + c sqrt(log N(h) / N(hb)).
      const int32_t action_node = SelectUcbAction(tree_, node, parameters_.exploration_constant);
      // Lines 12–13: (ŝ', ô, r̂) ← E[G(p, a)] and p' ← AnalyticalUpdate
      // (RB-POMCP), or (s', o, r) ~ G(s, a) (POMCP).
      typename Stepper::Step step =
          stepper_.Advance(particle, tree_.action(action_node).action, rng);
      path_.push_back({node, action_node, step.reward, step.continuation});
      if (step.continuation < kMinContinuation) break;  // terminal: nothing follows
      // Line 14: Simulate(p', haô, depth + 1), with ô keyed.
      keyer_.Compute(step.observation);
      const int32_t child = tree_.FindKeyedChild(action_node, keyer_.key(), keyer_.hash());
      if (child != kNoNode) {
        ++tree_.belief(child).observation_count;
        ++tree_.action(action_node).observation_count_sum;
      }
      node = child;
      parent_action = action_node;
      particle = std::move(step.next);
      ++depth;
      discount_power *= parameters_.discount;
    }
    // Lines 14–17, from the deepest step back to the root.
    BackUpPath(tree_, path_, parameters_.discount, leaf_value);
  }

  const SearchTree& tree() const { return tree_; }

  // The tree flattened to `max_depth` (SearchTree::Flatten), each belief
  // node under an action with the observation it is keyed on: the centre of
  // its key's cell, key × resolution (the observations that fell in the
  // cell are not kept). No belief summary: POMCP keeps no particles.
  PlanTree ExportTree(int max_depth) const {
    const double resolution = parameters_.observation_key_resolution;
    return tree_.Flatten(max_depth, [&](int32_t index, PlanTreeNode* flat) {
      const int64_t* key = tree_.Key(index);
      flat->observation.resize(static_cast<size_t>(tree_.observation_dim()));
      for (int i = 0; i < tree_.observation_dim(); ++i) {
        // The keyer's key of NaN (ObservationKeyer::Compute).
        flat->observation[static_cast<size_t>(i)] = key[i] == std::numeric_limits<int64_t>::min()
                                                        ? std::numeric_limits<double>::quiet_NaN()
                                                        : static_cast<double>(key[i]) * resolution;
      }
    });
  }

 private:
  void AddAllActions(int32_t node, Rng& rng) {
    RandomActionOrder(parameters_.num_actions, rng, &order_);
    for (const int action : order_) tree_.AddActionChild(node, action);
  }

  Stepper stepper_;
  PomcpParameters parameters_;
  SearchTree tree_;
  ObservationKeyer keyer_;
  std::vector<PathStep> path_;
  std::vector<int> order_;
};

}  // namespace planner_internal
}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_POMCP_SEARCH_H_
