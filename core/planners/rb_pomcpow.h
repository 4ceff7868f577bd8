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

template <typename Model>
class RbPomcpowStepper {
 public:
  using Particle = RbParticle<Model>;
  struct Entry {
    RbParticle<Model> predicted;  // ŝ'
    double reward = 0.0;          // r̂
    double continuation = 1.0;    // 1 − p_term
  };
  struct Generated {
    Entry entry;
    ObservationVector observation;  // ô
  };

  RbPomcpowStepper(const Model* model, const UnscentedKalmanFilter<Model::kAlphaDim>* ukf,
                   QuadratureSource<Model::kAlphaDim> simulate_rule,
                   QuadratureSource<Model::kAlphaDim> rollout_rule, const RolloutSettings& rollout)
      : model_(model),
        ukf_(ukf),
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
    ExpectedTransition<Model> expected = SampleExpectedTransition(
        *model_, particle, action, simulate_rule_.Draw(rng), rng, request);
    LastWeight& last = *last_weight_;
    last.predicted = expected.predicted;
    last.prediction = PredictParticleMeasurement(*model_, *ukf_, last.predicted);
    // ẑ wrapped like an observation (a residual against zero wraps angles).
    const ObservationVector zero = ObservationVector::Zero(last.prediction.mean.size());
    return Generated{Entry{last.predicted, expected.reward, expected.continuation()},
                     model_->ObservationResidual(last.prediction.mean, zero)};
  }

  // Line 36: log N(o; ẑ, S) under ŝ', from the prediction Generate kept (the
  // search asks for the weight of the entry it has just generated; another
  // entry gets its own prediction).
  double LogWeight(const ObservationVector& observation, const Entry& entry) {
    LastWeight& last = *last_weight_;
    if (!(entry.predicted.pi == last.predicted.pi && entry.predicted.mean == last.predicted.mean &&
          entry.predicted.covariance == last.predicted.covariance)) {
      last.predicted = entry.predicted;
      last.prediction = PredictParticleMeasurement(*model_, *ukf_, last.predicted);
    }
    return ObservationLogWeight(*model_, last.prediction, observation);
  }

  // Lines 39 and 43.
  Particle Update(const Entry& entry, const ObservationVector& observation,
                  bool reuses_last_weight) {
    if (reuses_last_weight) {
      return AnalyticalUpdateFromPrediction(*model_, *ukf_, last_weight_->predicted,
                                            last_weight_->prediction, observation);
    }
    return AnalyticalUpdate(*model_, *ukf_, entry.predicted, observation);
  }

  // Lines 39–40 for a new node: p' ← AnalyticalUpdate(p, ŝ', ô, a), then
  // the value of p'. The entry and o are those of the last LogWeight call.
  // The update is skipped where nothing reads it: a zero leaf value, and a
  // heuristic value at the mean (o = ô moves the mean only by the sigma
  // points' second-order term).
  double LeafValue(const Entry& entry, const ObservationVector& observation, int depth,
                   Rng& rng) {
    if (rollout_.leaf == LeafValueKind::kZero) return 0.0;
    if (rollout_.leaf == LeafValueKind::kHeuristic && rollout_rule_.is_mean()) {
      return model_->HeuristicValue(entry.predicted.pi, entry.predicted.mean);
    }
    const Particle next = Update(entry, observation, /*reuses_last_weight=*/true);
    return RbLeafValue(*model_, *ukf_, next, depth, rollout_, rollout_rule_, rng);
  }

  static double Reward(const Entry& entry) { return entry.reward; }
  static double Continuation(const Entry& entry) { return entry.continuation; }

  // The tree export: B(hao) holds ŝ', predicted before o; the particle the
  // node stands for is p' = AnalyticalUpdate(ŝ', o), the one Simulate goes
  // on with from hao (lines 39, 43). Recomputed here from scratch (one UKF
  // update per exported entry, once per plan) rather than kept in the tree,
  // which would cost every iteration a particle's worth of memory.
  using StateVector = typename Model::State;
  using StateMatrix = Eigen::Matrix<double, Model::kStateDim, Model::kStateDim>;
  void EntryMoments(const Entry& entry, const ObservationVector& observation, StateVector* mean,
                    StateMatrix* covariance) const {
    const Particle updated = AnalyticalUpdate(*model_, *ukf_, entry.predicted, observation);
    *mean = Model::Compose(updated.pi, updated.mean);
    *covariance = EmbedAlphaCovariance<Model>(updated.covariance);
  }
  static absl::Span<const int> AngleStateComponents() {
    return AngleStateComponentsOf<Model>::Get();
  }

 private:
  const Model* model_;
  const UnscentedKalmanFilter<Model::kAlphaDim>* ukf_;
  QuadratureSource<Model::kAlphaDim> simulate_rule_;
  QuadratureSource<Model::kAlphaDim> rollout_rule_;
  RolloutSettings rollout_;
  // The last LogWeight's predicted particle (its covariance as repaired by
  // the prediction, if it had to be) and measurement prediction. On the heap:
  // the prediction is large (fixed-capacity observation matrices), and the
  // stepper is moved into its search.
  struct LastWeight {
    RbParticle<Model> predicted;
    UkfMeasurementPrediction<Model::kAlphaDim> prediction;
  };
  std::unique_ptr<LastWeight> last_weight_;
};

template <typename Model>
using RbPomcpowSearch = PomcpowSearch<RbPomcpowStepper<Model>>;

}  // namespace planner_internal
}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_RB_POMCPOW_H_
