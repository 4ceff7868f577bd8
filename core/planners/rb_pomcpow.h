#ifndef RBPLAN_CORE_PLANNERS_RB_POMCPOW_H_
#define RBPLAN_CORE_PLANNERS_RB_POMCPOW_H_

// RB-POMCPOW (Algorithm 2): the POMCPOW control flow of pomcpow_search.h
// over Rao-Blackwellized particles, with the blue lines of the pseudocode
// implemented here:
//   line 28      (ŝ', ô, r̂) ← E[G(p, a)]: r̂, p_term and the survival-
//                conditioned ŝ' with the Simulate quadrature rule; ô with the
//                UKF's sigma points (its predicted measurement ẑ of ŝ'), the
//                rule the analytical update of ŝ' uses anyway, so that the
//                measurement function is evaluated at the sigma points only
//                and not again at every node of the Simulate rule;
//   lines 35–36  B(hao) holds the predicted particle ŝ' and r̂; W(hao) the
//                Rao-Blackwellized weight Z(o | ŝ, a, ŝ') = N(o; ẑ, S), the
//                UKF innovation likelihood of o under the predicted Gaussian;
//   lines 39, 43 AnalyticalUpdate = the UKF update of the predicted particle
//                with the node's observation;
//   line 40      the leaf value (rollout.h): Rollout with the Rollout
//                quadrature rule, zero, or the model's heuristic value.

#include <memory>
#include <utility>

#include "core/filters/rb_particle.h"
#include "core/filters/ukf.h"
#include "core/math/rng.h"
#include "core/planners/expected_transition.h"
#include "core/planners/pomcpow_search.h"
#include "core/planners/quadrature_source.h"
#include "core/planners/rollout.h"
#include "core/planners/tree_export.h"

namespace rbplan {
namespace planner_internal {

// M: the observation length, fixed at compile time when Planner::PlanFromRb
// has dispatched on it (the UKF work of every step on fixed-size Eigen
// types, as the RBPF's), or Eigen::Dynamic. The search keeps observations as
// ObservationVector (the tree's keys); the stepper converts them at its
// boundary, a copy of m doubles.
template <typename Model, int M = Eigen::Dynamic>
class RbPomcpowStepper {
 public:
  using Particle = RbParticle<Model>;
  using Updater = RbMeasurementUpdater<Model, M>;
  using Observation = typename Updater::Observation;
  struct Entry {
    RbParticle<Model> predicted;  // ŝ'
    // p' = AnalyticalUpdate(ŝ', o) for the o of the entry's node (lines 39,
    // 43), set by LogWeight; unset for a terminal entry (never updated).
    RbParticle<Model> updated;
    double reward = 0.0;        // r̂
    double continuation = 1.0;  // 1 − p_term
  };
  struct Generated {
    Entry entry;
    ObservationVector observation;  // ô
  };

  RbPomcpowStepper(const Model* model, const AlphaUkf<Model>* ukf,
                   AlphaQuadratureSource<Model> simulate_rule,
                   AlphaQuadratureSource<Model> rollout_rule, const RolloutSettings& rollout)
      : model_(model),
        updater_(model, ukf),
        simulate_rule_(std::move(simulate_rule)),
        rollout_rule_(std::move(rollout_rule)),
        rollout_(rollout),
        last_weight_(std::make_unique<LastWeight>()) {}

  // Line 28. The measurement prediction N(ẑ, S) of ŝ' is kept: it gives ô
  // here, the weight of line 36 (always asked next, for this entry), and the
  // first half of the update when the next update is of this entry (always
  // for a new node, often otherwise).
  Generated Generate(const Particle& particle, int action, Rng& rng) {
    ExpectationRequest request;
    request.observation = false;
    request.condition_on_survival = rollout_.condition_on_survival;
    ExpectedTransition<Model, M> expected = SampleExpectedTransition<M>(
        *model_, particle, action, simulate_rule_.Draw(rng), rng, request);
    LastWeight& last = *last_weight_;
    last.predicted = expected.predicted;
    last.prediction = updater_.Predict(last.predicted);
    Generated generated;
    generated.entry.predicted = last.predicted;
    generated.entry.reward = expected.reward;
    generated.entry.continuation = expected.continuation();
    generated.observation = updater_.PredictedObservation(last.prediction);
    return generated;
  }

  // Line 36: log N(o; ẑ, S) under ŝ', from the prediction Generate kept (the
  // search asks for the weight of the entry it has just generated; another
  // entry gets its own prediction). The entry's AnalyticalUpdate with o
  // (lines 39, 43) is done here too, once, from the same prediction: the
  // entry belongs to the node of o for good, so every later selection of it
  // (line 42) reads the result instead of redoing the unscented prediction
  // of an older entry, which was a second PredictMeasurement on most steps
  // through an existing node (issue 25, item 8). The update is the same
  // computation as before; the weight comes from its forward substitution
  // (at run-time size log det S as the log of Π L_ii², where the separate
  // weight summed the logs: the last bits may differ).
  double LogWeight(const ObservationVector& observation, Entry& entry) {
    LastWeight& last = *last_weight_;
    if (!(entry.predicted.pi == last.predicted.pi && entry.predicted.mean == last.predicted.mean &&
          entry.predicted.covariance == last.predicted.covariance)) {
      last.predicted = entry.predicted;
      last.prediction = updater_.Predict(last.predicted);
    }
    const Observation o(observation);
    if (entry.continuation < kMinContinuation) return updater_.LogWeight(last.prediction, o);
    double log_weight = 0.0;
    entry.updated = updater_.UpdateFromPrediction(last.predicted, last.prediction, o, &log_weight);
    return log_weight;
  }

  // Lines 39 and 43: the update LogWeight made (whichever entry it is).
  Particle Update(const Entry& entry, const ObservationVector& /*observation*/,
                  bool /*reuses_last_weight*/) {
    return entry.updated;
  }

  // Lines 39–40 for a new node: the value of p' = AnalyticalUpdate(p, ŝ',
  // ô, a), which LogWeight made. A zero leaf value reads nothing, and a
  // heuristic value at the mean reads ŝ' (o = ô moves the mean only by the
  // sigma points' second-order term).
  double LeafValue(const Entry& entry, const ObservationVector& /*observation*/, int depth,
                   Rng& rng) {
    if (rollout_.leaf == LeafValueKind::kZero) return 0.0;
    if (rollout_.leaf == LeafValueKind::kHeuristic && rollout_rule_.is_mean()) {
      return model_->HeuristicValue(entry.predicted.pi, entry.predicted.mean);
    }
    return RbLeafValue(updater_, entry.updated, depth, rollout_, rollout_rule_, rng);
  }

  static double Reward(const Entry& entry) { return entry.reward; }
  static double Continuation(const Entry& entry) { return entry.continuation; }

  // The tree export: B(hao) holds ŝ', predicted before o; the particle the
  // node stands for is p' = AnalyticalUpdate(ŝ', o), the one Simulate goes
  // on with from hao (lines 39, 43). Recomputed here from scratch (one UKF
  // update per exported entry, once per plan) rather than kept in the tree,
  // which would cost every iteration a particle's worth of memory.
  using StateVector = typename Model::State;
  using StateMatrix = StateCovarianceOf<Model>;
  void EntryMoments(const Entry& entry, const ObservationVector& observation, StateVector* mean,
                    StateMatrix* covariance) const {
    const Particle updated = updater_.Update(entry.predicted, Observation(observation));
    *mean = model_->Compose(updated.pi, updated.mean);
    *covariance = EmbedAlphaCovariance(*model_, updated.covariance);
  }
  absl::Span<const int> AngleStateComponents() const {
    return rbplan::AngleStateComponents(*model_);
  }

 private:
  const Model* model_;
  Updater updater_;
  AlphaQuadratureSource<Model> simulate_rule_;
  AlphaQuadratureSource<Model> rollout_rule_;
  RolloutSettings rollout_;
  // The last LogWeight's predicted particle (its covariance as repaired by
  // the prediction, if it had to be) and measurement prediction. On the heap:
  // at run-time size the prediction is large (fixed-capacity observation
  // matrices), and the stepper is moved into its search.
  struct LastWeight {
    RbParticle<Model> predicted;
    typename Updater::Prediction prediction;
  };
  std::unique_ptr<LastWeight> last_weight_;
};

template <typename Model, int M = Eigen::Dynamic>
using RbPomcpowSearch = PomcpowSearch<RbPomcpowStepper<Model, M>>;

}  // namespace planner_internal
}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_RB_POMCPOW_H_
