#ifndef RBPLAN_CORE_PLANNERS_POMCPOW_SEARCH_H_
#define RBPLAN_CORE_PLANNERS_POMCPOW_SEARCH_H_

// The control flow of POMCPOW (Sunberg & Kochenderfer 2018) as the paper's
// Algorithm 2 writes it for RB-POMCPOW. Line numbers below are Algorithm 2's
// (the paper's own numbering, in which lines 17, 27 and 28 are the ones
// marked "Quadrature Techniques").
//
// What a step of the generative model is, is left to a Stepper (static
// polymorphism, no virtual call per step):
//
//   using Particle;  // what Simulate carries: an RB particle or a full state
//   using Entry;     // an element of B(hao): (ŝ', r̂) plus the continuation
//   struct Generated { Entry entry; ObservationVector observation; };
//   Generated Generate(const Particle& p, int action, Rng&);     // line 28
//   // Line 36, for the entry just generated and the o of the node it joins.
//   // The stepper may complete the entry for o here (RB-POMCPOW makes the
//   // entry's analytical update, which then belongs to the stored entry).
//   double LogWeight(const ObservationVector& o, Entry&);
//   // AnalyticalUpdate (lines 39, 43) of a stored entry of the node of o.
//   // `reuses_last_weight`: the entry and o are those of the last LogWeight
//   // call, whose work may be reused.
//   Particle Update(const Entry&, const ObservationVector& o, bool reuses_last_weight);
//   // Line 40 for a new node (after line 39's update, which the stepper
//   // does or skips): the leaf value of p'. Entry and o are those of the
//   // last LogWeight call.
//   double LeafValue(const Entry&, const ObservationVector& o, int depth, Rng&);
//   static double Reward(const Entry&);        // r̂
//   static double Continuation(const Entry&);  // 1 − p_term (0 or 1 when sampled)
//   // For the tree export only (ExportTree, tree_export.h): the particle an
//   // entry of the node keyed on o stands for — its full-state mean and its
//   // own covariance (zero for a point) — and the state's angle components.
//   using StateVector; using StateMatrix;  // fixed-size or bounded-dynamic Eigen types
//   void EntryMoments(const Entry&, const ObservationVector& o, StateVector* mean,
//                     StateMatrix* covariance) const;
//   absl::Span<const int> AngleStateComponents() const;  // may be static
//
// Simulate is written as a loop that walks down the tree and then backs the
// values up the path: nothing in the recursive pseudocode happens after the
// recursive call except lines 44 and 46–48, so the order of every draw and
// every update is the pseudocode's, and the depth limit (up to
// PlannerOptions::kMaxDepth) never meets the thread's stack size.

#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "core/math/rng.h"
#include "core/planners/block_vector.h"
#include "core/planners/expected_transition.h"
#include "core/planners/search_tree.h"
#include "core/planners/tree_export.h"
#include "core/planners/tree_policy.h"

namespace rbplan {
namespace planner_internal {

struct PomcpowParameters {
  int num_actions = 1;
  double discount = 1.0;
  int max_depth = 1;  // d_max
  double exploration_constant = 0.0;
  double action_widening_k = 1.0;
  double action_widening_alpha = 0.5;
  double observation_widening_k = 1.0;
  double observation_widening_alpha = 0.5;
};

template <typename Stepper>
class PomcpowSearch {
 public:
  using Particle = typename Stepper::Particle;
  using Entry = typename Stepper::Entry;

  // An element of B(hao) and W(hao): the entry, its log weight, and the next
  // entry of the same node.
  struct StoredEntry {
    Entry entry;
    double log_weight = 0.0;       // log W
    double relative_weight = 0.0;  // exp(log W − the node's weight_reference)
    int32_t next = kNoNode;
  };

  PomcpowSearch(Stepper stepper, const PomcpowParameters& parameters, int observation_dim,
                int64_t expected_iterations)
      : stepper_(std::move(stepper)),
        parameters_(parameters),
        tree_(observation_dim, ChildLabel::kObservation) {
    const int64_t nodes = expected_iterations * 2 + 16;
    tree_.Reserve(nodes, nodes);
    entries_.reserve(static_cast<size_t>(nodes));
    path_.reserve(static_cast<size_t>(parameters.max_depth));
  }

  // One iteration of Search (line 3): Simulate(p, h, d_max) from the root
  // with a particle p ~ b(h) drawn by the caller.
  void Simulate(const Particle& root_particle, Rng& rng) {
    path_.clear();
    int32_t node = SearchTree::root();
    int depth_left = parameters_.max_depth;  // d
    Particle particle = root_particle;
    double leaf_value = 0.0;
    while (true) {
      // Lines 23–25: at d = 0 the simulation ends with value 0.
      if (depth_left == 0) break;
      // Line 26: a ← ActionProgWiden(h) (lines 6–10).
      const int32_t action_node = ActionProgWiden(node, rng);
      const int action = tree_.action(action_node).action;
      // Line 27, ŝ ← E[p], has no separate existence here: Z(o | ŝ, a, ŝ')
      // depends on ŝ' only (the observation model acts on the next state).
      // Line 28: (ŝ', ô, r̂) ← E[G(p, a)].
      typename Stepper::Generated generated = stepper_.Generate(particle, action, rng);
      int32_t child;
      bool new_node;
      const ActionNode& an = tree_.action(action_node);
      if (AllowsNewChild(an.num_children, an.visits, parameters_.observation_widening_k,
                         parameters_.observation_widening_alpha)) {
        // Lines 29–31: o ← ô, M(hao) ← M(hao) + 1. A continuous ô is never
        // already in C(ha), so the node is new with M(hao) = 1 (lines 37–38
        // are done here, where the node is created).
        child = tree_.AddObservationChild(action_node, tree_.belief(node).depth + 1,
                                          generated.observation);
        new_node = true;
      } else {
        // Line 33: o ← an existing o ∈ C(ha) w.p. M(hao) / Σ M(hao).
        child = SelectObservationChild(tree_, action_node, rng);
        new_node = false;
      }
      const ObservationVector observation =
          new_node ? generated.observation : tree_.Observation(child);
      // Lines 35–36: append (ŝ', r̂) to B(hao) and Z(o | ŝ, a, ŝ') to W(hao).
      const double log_weight = stepper_.LogWeight(observation, generated.entry);
      const int32_t appended = AppendEntry(child, std::move(generated.entry), log_weight);
      if (new_node) {
        // Lines 37–40: p' ← AnalyticalUpdate(p, ŝ', ô, a);
        // total ← r̂ + γ Rollout(p', hao, d − 1).
        const Entry& entry = entries_[appended].entry;
        const double continuation = Stepper::Continuation(entry);
        path_.push_back({node, action_node, Stepper::Reward(entry), continuation});
        if (continuation >= kMinContinuation) {
          leaf_value = stepper_.LeafValue(entry, observation, tree_.belief(child).depth, rng);
        }
        break;
      }
      // Lines 41–44: (s', r) ← B(hao)[i] w.p. W(hao)[i] / Σ W(hao);
      // p' ← AnalyticalUpdate(p, s', o, a); total ← r + γ Simulate(p', hao, d − 1).
      const int32_t selected = SelectEntry(child, rng);
      const Entry& entry = entries_[selected].entry;
      const double continuation = Stepper::Continuation(entry);
      path_.push_back({node, action_node, Stepper::Reward(entry), continuation});
      if (continuation < kMinContinuation) break;  // a terminal s': nothing follows
      particle = stepper_.Update(entry, observation, selected == appended);
      node = child;
      --depth_left;
    }
    // Lines 40/44 and 46–48, from the deepest step back to the root.
    BackUpPath(tree_, path_, parameters_.discount, leaf_value);
  }

  const SearchTree& tree() const { return tree_; }
  const Stepper& stepper() const { return stepper_; }

  // The tree flattened to `max_depth` (SearchTree::Flatten), each belief
  // node under an action with the observation o it is keyed on and the
  // summary of its particles B(hao) weighted by W(hao), each particle as the
  // stepper says the entry stands for at o. The summaries cost one pass over
  // the entries of the nodes exported, once per plan, and nothing while
  // searching.
  PlanTree ExportTree(int max_depth) const {
    using StateVector = typename Stepper::StateVector;
    using StateMatrix = typename Stepper::StateMatrix;
    std::vector<StateVector> means;
    std::vector<StateMatrix> covariances;
    std::vector<double> weights;
    return tree_.Flatten(max_depth, [&](int32_t index, PlanTreeNode* flat) {
      const ObservationVector observation = tree_.Observation(index);
      flat->observation.assign(observation.data(), observation.data() + observation.size());
      means.clear();
      covariances.clear();
      weights.clear();
      ForEachEntry(index, [&](const StoredEntry& stored) {
        means.emplace_back();
        covariances.emplace_back();
        stepper_.EntryMoments(stored.entry, observation, &means.back(), &covariances.back());
        weights.push_back(stored.relative_weight);
      });
      flat->belief = SummarizeNodeBelief<StateVector::RowsAtCompileTime,
                                         StateVector::MaxRowsAtCompileTime>(
          means, covariances, weights, stepper_.AngleStateComponents());
    });
  }

  // B(hao) of a belief node (for ExportTree and tests): the stored entries,
  // newest first.
  template <typename Fn>
  void ForEachEntry(int32_t belief_index, Fn&& fn) const {
    for (int32_t e = tree_.belief(belief_index).first_entry; e != kNoNode; e = entries_[e].next) {
      fn(entries_[e]);
    }
  }

 private:
  // Lines 6–10.
  int32_t ActionProgWiden(int32_t node, Rng& rng) {
    const BeliefNode& belief = tree_.belief(node);
    // Line 7: |C(h)| ≤ k_a N(h)^α_a.
    if (AllowsNewChild(belief.num_actions, belief.visits, parameters_.action_widening_k,
                       parameters_.action_widening_alpha)) {
      // Lines 8–9: a ← NextAction(h); C(h) ← C(h) ∪ {a}. Once every action
      // is in C(h) there is nothing left to add.
      const int action =
          NextUntriedAction(tree_, node, parameters_.num_actions, rng, &action_scratch_);
      if (action >= 0) tree_.AddActionChild(node, action);
    }
    // Line 10: argmax Q(ha) + c sqrt(log N(h) / N(ha)).
    return SelectUcbAction(tree_, node, parameters_.exploration_constant);
  }

  // Lines 35–36. The weight is stored as exp(log W − reference), the
  // reference being the first finite log weight of the node, raised (and the
  // node's weights rescaled) only if a later one exceeds it by so much that
  // exp would overflow; the node keeps the running sum. Selection (line 42)
  // is then one pass of additions, with no exp per entry and no underflow of
  // every weight to zero.
  int32_t AppendEntry(int32_t node, Entry entry, double log_weight) {
    constexpr double kMaxRelativeLogWeight = 500.0;  // exp(500) ≈ 1e217
    BeliefNode& belief = tree_.belief(node);
    double relative_weight = 0.0;
    // NaN and −inf count as zero weight.
    if (log_weight > -std::numeric_limits<double>::infinity()) {
      if (belief.weight_reference == -std::numeric_limits<double>::infinity()) {
        belief.weight_reference = log_weight;  // every earlier weight is zero
      } else if (log_weight - belief.weight_reference > kMaxRelativeLogWeight) {
        const double scale = std::exp(belief.weight_reference - log_weight);
        for (int32_t e = belief.first_entry; e != kNoNode; e = entries_[e].next) {
          entries_[e].relative_weight *= scale;
        }
        belief.weight_sum *= scale;
        belief.weight_reference = log_weight;
      }
      relative_weight = std::exp(log_weight - belief.weight_reference);
    }
    const int32_t index = static_cast<int32_t>(entries_.size());
    entries_.push_back({std::move(entry), log_weight, relative_weight, belief.first_entry});
    belief.first_entry = index;
    ++belief.num_entries;
    belief.weight_sum += relative_weight;
    return index;
  }

  // Line 42: B(hao)[i] w.p. W(hao)[i] / Σ_j W(hao)[j].
  int32_t SelectEntry(int32_t node, Rng& rng) {
    const BeliefNode& belief = tree_.belief(node);
    if (!(belief.weight_sum > 0.0)) {
      // Every weight is zero: no entry is preferred.
      int64_t pick =
          static_cast<int64_t>(rng.UniformInt(static_cast<uint64_t>(belief.num_entries)));
      int32_t e = belief.first_entry;
      while (pick-- > 0) e = entries_[e].next;
      return e;
    }
    double pick = rng.Uniform() * belief.weight_sum;
    int32_t last_positive = belief.first_entry;
    for (int32_t e = belief.first_entry; e != kNoNode; e = entries_[e].next) {
      const double w = entries_[e].relative_weight;
      if (w > 0.0) last_positive = e;
      pick -= w;
      if (pick < 0.0) return e;
    }
    return last_positive;  // rounding left `pick` at or just above zero
  }

  Stepper stepper_;
  PomcpowParameters parameters_;
  SearchTree tree_;
  BlockVector<StoredEntry> entries_;  // appended, never moved
  std::vector<PathStep> path_;
  std::vector<char> action_scratch_;
};

}  // namespace planner_internal
}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_POMCPOW_SEARCH_H_
