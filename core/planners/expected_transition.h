#ifndef RBPLAN_CORE_PLANNERS_EXPECTED_TRANSITION_H_
#define RBPLAN_CORE_PLANNERS_EXPECTED_TRANSITION_H_

// The expected generative step (ŝ', ô, r̂) = E[G(p, a)] of RB-POMCPOW
// (Algorithm 2, lines 17 and 28) and RB-POMCP (appendix, line 12), and the
// analytical update of a Rao-Blackwellized particle (lines 18, 39, 43).
//
// The non-tractable part stays Monte Carlo: one s'^π ~ p(· | s^π, a) is drawn
// with the model. Given it, the tractable part is integrated out:
//   (μ', Σ') = exact Kalman predict of (μ, Σ) (PredictRbParticle),
//   x_k      = μ' + L z_k, L Lᵀ = Σ', (z_k, w_k) the quadrature rule,
//   ô        = h(s'^π, μ') ⊕ Σ_k w_k [h(s'^π, x_k) ⊖ h(s'^π, μ')]
//              (residuals about the mean, so that angles average on the
//              right branch; the sum is wrapped at the end),
//   r̂        = Σ_k w_k R(s'^π, x_k, a),
//   p_term   = clamp(Σ_k w_k [x_k is terminal], 0, 1),
//   ŝ'       = (s'^π, μ', Σ'), the predicted particle.
//
// Terminal states (the paper is silent on them): p_term is the probability
// that s' ends the episode. A planner backs up r̂ + γ (1 − p_term) V(next),
// i.e. the continuation is weighted by the probability of not having
// terminated (the continuing Gaussian is not re-conditioned on survival), and
// a branch whose continuation 1 − p_term is below kMinContinuation is treated
// as terminal. Smolyak weights can be negative, hence the clamp.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>

#include "core/filters/rb_particle.h"
#include "core/filters/ukf.h"
#include "core/math/gaussian.h"
#include "core/math/rng.h"
#include "core/models/rb_model.h"
#include "core/planners/quadrature_source.h"

namespace rbplan {

// Below this probability of continuing, a step is treated as terminal.
inline constexpr double kMinContinuation = 1e-3;

template <typename Model>
struct ExpectedTransition {
  RbParticle<Model> predicted;           // ŝ' = (s'^π, μ', Σ')
  ObservationVector observation;         // ô = E[h(s'^π, s'^α)]
  double reward = 0.0;                   // r̂ = E[R(s'^π, s'^α, a)]
  double termination_probability = 0.0;  // p_term
  double continuation() const { return 1.0 - termination_probability; }
};

// E[G(p, a)] given the sampled s'^π: deterministic in its inputs.
template <typename Model>
ExpectedTransition<Model> ComputeExpectedTransition(
    const Model& model, const RbParticle<Model>& particle, int action,
    const typename Model::PiState& pi_next, const FixedQuadratureRule<Model::kAlphaDim>& rule) {
  using AlphaState = typename Model::AlphaState;
  using AlphaCovariance = typename Model::AlphaCovariance;
  ExpectedTransition<Model> result;
  result.predicted = PredictRbParticle(model, particle, pi_next, action);
  const AlphaState& mean = result.predicted.mean;

  // L with L Lᵀ = Σ'. Σ' = F Σ Fᵀ + Q is positive definite whenever Σ is and
  // Q has its floor; a covariance that is not (corrupt input) is repaired on
  // a copy, so that the quadrature never sees NaN.
  Eigen::LLT<AlphaCovariance> llt(result.predicted.covariance);
  if (llt.info() != Eigen::Success) {
    AlphaCovariance repaired = result.predicted.covariance;
    RepairCovariance(repaired, 1e-12);
    llt.compute(repaired);
  }
  const AlphaCovariance factor = llt.matrixL();

  const ObservationVector centre = model.Measure(pi_next, mean);
  const int m = static_cast<int>(centre.size());
  ObservationVector offset_sum = ObservationVector::Zero(m);
  double reward = 0.0;
  double termination = 0.0;
  for (int k = 0; k < rule.size(); ++k) {
    const double w = rule.weights(k);
    const AlphaState x =
        k == rule.mean_point ? mean : AlphaState(mean + factor * rule.points.col(k));
    if (k != rule.mean_point) {
      offset_sum.noalias() += w * model.ObservationResidual(model.Measure(pi_next, x), centre);
    }
    const StepOutcome outcome = model.EvaluateStep(pi_next, x, action);
    reward += w * outcome.reward;
    if (outcome.terminal) termination += w;
  }
  // Residual against zero wraps the angular components of the sum.
  result.observation =
      model.ObservationResidual(centre + offset_sum, ObservationVector::Zero(m).eval());
  result.reward = reward;
  result.termination_probability = std::clamp(termination, 0.0, 1.0);
  return result;
}

// E[G(p, a)] with s'^π ~ p(· | s^π, a) drawn from `rng` (one sample).
template <typename Model>
ExpectedTransition<Model> SampleExpectedTransition(
    const Model& model, const RbParticle<Model>& particle, int action,
    const FixedQuadratureRule<Model::kAlphaDim>& rule, Rng& rng) {
  const typename Model::PiState pi_next = model.SamplePiTransition(particle.pi, action, rng);
  return ComputeExpectedTransition(model, particle, action, pi_next, rule);
}

// The unscented prediction of the measurement of a predicted particle: the
// Gaussian N(ẑ, S) that gives the Rao-Blackwellized weight Z(o | ŝ, a, ŝ')
// and that the analytical update starts from.
template <typename Model>
UkfMeasurementPrediction<Model::kAlphaDim> PredictParticleMeasurement(
    const Model& model, const UnscentedKalmanFilter<Model::kAlphaDim>& ukf,
    RbParticle<Model>& predicted) {
  return ukf.PredictMeasurement(
      predicted.mean, predicted.covariance, model.observation_noise_covariance(),
      [&](const typename Model::AlphaState& alpha) { return model.Measure(predicted.pi, alpha); },
      [&](const ObservationVector& a, const ObservationVector& b) {
        return model.ObservationResidual(a, b);
      });
}

// log Z(o | ŝ, a, ŝ') = log N(o; ẑ, S) (Algorithm 2, line 36).
template <typename Model>
double ObservationLogWeight(const Model& model,
                            const UkfMeasurementPrediction<Model::kAlphaDim>& prediction,
                            const ObservationVector& observation) {
  return UnscentedKalmanFilter<Model::kAlphaDim>::LogLikelihood(
      prediction, observation, [&](const ObservationVector& a, const ObservationVector& b) {
        return model.ObservationResidual(a, b);
      });
}

// AnalyticalUpdate(p, ŝ', o, a) (Algorithm 2, lines 18, 39, 43): the UKF
// update of the predicted particle with o, from its measurement prediction.
template <typename Model>
RbParticle<Model> AnalyticalUpdateFromPrediction(
    const Model& model, const UnscentedKalmanFilter<Model::kAlphaDim>& ukf,
    const RbParticle<Model>& predicted,
    const UkfMeasurementPrediction<Model::kAlphaDim>& prediction,
    const ObservationVector& observation) {
  const auto updated =
      ukf.UpdateFromPrediction(predicted.mean, predicted.covariance, prediction, observation,
                               [&](const ObservationVector& a, const ObservationVector& b) {
                                 return model.ObservationResidual(a, b);
                               });
  // A failed update (non-finite mean) keeps the prediction: the search goes
  // on with a less informed particle rather than with NaN.
  if (!updated.mean.allFinite() || !updated.covariance.allFinite()) return predicted;
  return RbParticle<Model>{predicted.pi, updated.mean, updated.covariance};
}

// AnalyticalUpdate from scratch (prediction and update).
template <typename Model>
RbParticle<Model> AnalyticalUpdate(const Model& model,
                                   const UnscentedKalmanFilter<Model::kAlphaDim>& ukf,
                                   const RbParticle<Model>& predicted,
                                   const ObservationVector& observation) {
  RbParticle<Model> prior = predicted;
  const UkfMeasurementPrediction<Model::kAlphaDim> prediction =
      PredictParticleMeasurement(model, ukf, prior);
  return AnalyticalUpdateFromPrediction(model, ukf, prior, prediction, observation);
}

}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_EXPECTED_TRANSITION_H_
