#ifndef RBPLAN_CORE_PLANNERS_RB_POMCPOW_H_
#define RBPLAN_CORE_PLANNERS_RB_POMCPOW_H_

// RB-POMCPOW (Algorithm 2): the POMCPOW control flow of pomcpow_search.h
// over Rao-Blackwellized particles, with the blue lines of the pseudocode
// implemented here:
//   line 28      (ŝ', ô, r̂) ← E[G(p, a)] with the Simulate quadrature rule;
//   lines 35–36  B(hao) holds the predicted particle ŝ' and r̂; W(hao) the
//                Rao-Blackwellized weight Z(o | ŝ, a, ŝ') = N(o; ẑ, S), the
//                UKF innovation likelihood of o under the predicted Gaussian;
//   lines 39, 43 AnalyticalUpdate = the UKF update of the predicted particle
//                with the node's observation;
//   line 40      Rollout with the Rollout quadrature rule (rollout.h).

#include <memory>
#include <utility>

#include "core/filters/rb_particle.h"
#include "core/filters/ukf.h"
#include "core/math/rng.h"
#include "core/planners/expected_transition.h"
#include "core/planners/pomcpow_search.h"
#include "core/planners/quadrature_source.h"
#include "core/planners/rollout.h"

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

  // Line 28.
  Generated Generate(const Particle& particle, int action, Rng& rng) {
    ExpectedTransition<Model> expected =
        SampleExpectedTransition(*model_, particle, action, simulate_rule_.Draw(rng), rng);
    return Generated{Entry{expected.predicted, expected.reward, expected.continuation()},
                     expected.observation};
  }

  // Line 36: log N(o; ẑ, S) under ŝ'. The measurement prediction is kept:
  // when the next update is of the same entry with the same o (always for a
  // new node, often otherwise), it is the first half of that update.
  double LogWeight(const ObservationVector& observation, const Entry& entry) {
    LastWeight& last = *last_weight_;
    last.predicted = entry.predicted;
    last.prediction = PredictParticleMeasurement(*model_, *ukf_, last.predicted);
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

  // Line 40.
  double Rollout(const Particle& particle, int depth, Rng& rng) {
    return RbRollout(*model_, *ukf_, particle, depth, rollout_, rollout_rule_, rng);
  }

  static double Reward(const Entry& entry) { return entry.reward; }
  static double Continuation(const Entry& entry) { return entry.continuation; }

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
