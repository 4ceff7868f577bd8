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
//   r̂        = Σ_k w_k r_run(x_k) + Σ_e p_e R_e,
//   p_e      = clamp(Σ_k w_k [x_k ends the episode by event e], 0, 1),
//   p_term   = Σ_e p_e (scaled down to 1 if the clamped sum exceeds it),
//   ŝ'       = (s'^π, μ', Σ'), the predicted particle.
//
// Terminal states (the paper is silent on them; docs/ARCHITECTURE.md, Planners). The running
// reward is smooth and integrated as it is; each terminal event's reward
// (goal, collision) is a constant R_e times the indicator of a region, and is
// integrated as P(event) × R_e with the clamped probability that the back-up
// uses, so that no rule, not even a Smolyak grid with negative weights, can
// produce an impossible r̂ (a terminal bonus on a branch that goes on, or a
// probability outside [0, 1]). A planner backs up r̂ + γ (1 − p_term) V(next);
// below kMinContinuation the step is treated as terminal.
//
// Survival conditioning: the step's continuation is the surviving mass, so
// the next particle should describe the state given that the episode did
// not end. With `condition_on_survival`, ŝ' and ô are the moments of the
// non-terminal quadrature points (μ_s = Σ_{k∈S} w_k x_k / W_S, Σ_s the same
// for the second moment, W_S = Σ_{k∈S} w_k): a Gaussian moment-matched to
// the predicted Gaussian restricted to the surviving region. Without it, the
// unconditioned Gaussian goes on and the same mass can end the episode again
// at the next step.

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
  RbParticle<Model> predicted;           // ŝ' = (s'^π, μ', Σ'), survival-conditioned if asked
  ObservationVector observation;         // ô = E[h(s'^π, s'^α)]
  double reward = 0.0;                   // r̂ = E[R(s'^π, s'^α, a)]
  double termination_probability = 0.0;  // p_term
  double continuation() const { return 1.0 - termination_probability; }
};

// What a caller of ComputeExpectedTransition needs computed.
struct ExpectationRequest {
  // ô; a rollout that skips the analytical update (mean rule) does not read it.
  bool observation = true;
  // ŝ' and ô given survival (see the top of this file).
  bool condition_on_survival = true;
};

// E[G(p, a)] given the sampled s'^π: deterministic in its inputs.
template <typename Model>
ExpectedTransition<Model> ComputeExpectedTransition(
    const Model& model, const RbParticle<Model>& particle, int action,
    const typename Model::PiState& pi_next, const FixedQuadratureRule<Model::kAlphaDim>& rule,
    const ExpectationRequest& request = ExpectationRequest()) {
  using AlphaState = typename Model::AlphaState;
  using AlphaCovariance = typename Model::AlphaCovariance;
  ExpectedTransition<Model> result;
  result.predicted = PredictRbParticle(model, particle, pi_next, action);
  const AlphaState mean = result.predicted.mean;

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

  ObservationVector centre;
  int m = 0;
  if (request.observation) {
    centre = model.Measure(pi_next, mean);
    m = static_cast<int>(centre.size());
  }
  ObservationVector offset_sum = ObservationVector::Zero(m);
  ObservationVector survivor_offset_sum = ObservationVector::Zero(m);
  double running_reward = 0.0;
  double event_mass[kMaxTerminalEvents] = {};
  bool any_terminal = false;
  // Moments of the surviving points, about μ' (so that a rule's points
  // enter as L z_k and the sums stay well scaled).
  double survivor_weight = 0.0;
  AlphaState survivor_first = AlphaState::Zero();
  AlphaCovariance survivor_second = AlphaCovariance::Zero();
  for (int k = 0; k < rule.size(); ++k) {
    const double w = rule.weights(k);
    const bool at_mean = k == rule.mean_point;
    const AlphaState delta = at_mean ? AlphaState::Zero().eval()
                                     : AlphaState(factor * rule.points.col(k));
    const AlphaState x = mean + delta;
    const StepOutcome outcome = model.EvaluateStep(pi_next, x, action);
    running_reward += w * outcome.running_reward;
    ObservationVector residual;
    if (request.observation && !at_mean) {
      residual = model.ObservationResidual(model.Measure(pi_next, x), centre);
      offset_sum.noalias() += w * residual;
    }
    if (outcome.terminal) {
      event_mass[outcome.terminal_event] += w;
      any_terminal = true;
      continue;
    }
    survivor_weight += w;
    survivor_first.noalias() += w * delta;
    survivor_second.noalias() += w * delta * delta.transpose();
    if (request.observation && !at_mean) survivor_offset_sum.noalias() += w * residual;
  }

  // Terminal rewards as clamped probability × reward.
  double reward = running_reward;
  double termination = 0.0;
  double clamped[kMaxTerminalEvents] = {};
  for (int e = 0; e < model.num_terminal_events(); ++e) {
    clamped[e] = std::clamp(event_mass[e], 0.0, 1.0);
    termination += clamped[e];
  }
  const double scale = termination > 1.0 ? 1.0 / termination : 1.0;
  for (int e = 0; e < model.num_terminal_events(); ++e) {
    reward += scale * clamped[e] * model.terminal_event_reward(e);
  }
  result.reward = reward;
  result.termination_probability = std::min(termination, 1.0);

  bool conditioned = false;
  if (request.condition_on_survival && any_terminal &&
      result.continuation() >= kMinContinuation && survivor_weight > 0.0) {
    const AlphaState shift = survivor_first / survivor_weight;
    AlphaCovariance covariance =
        survivor_second / survivor_weight - shift * shift.transpose();
    // Too few survivors (or negative weights) can leave a covariance that is
    // not positive definite: keep it symmetric with a small floor, as the
    // filter does, rather than continue with a broken Gaussian.
    if (covariance.allFinite() && shift.allFinite()) {
      RepairCovariance(covariance, 1e-9);
      result.predicted.mean = mean + shift;
      result.predicted.covariance = covariance;
      conditioned = true;
    }
  }
  if (request.observation) {
    const ObservationVector& offsets =
        conditioned ? ObservationVector(survivor_offset_sum / survivor_weight) : offset_sum;
    // Residual against zero wraps the angular components of the sum.
    result.observation =
        model.ObservationResidual(centre + offsets, ObservationVector::Zero(m).eval());
  }
  return result;
}

// E[G(p, a)] with s'^π ~ p(· | s^π, a) drawn from `rng` (one sample).
template <typename Model>
ExpectedTransition<Model> SampleExpectedTransition(
    const Model& model, const RbParticle<Model>& particle, int action,
    const FixedQuadratureRule<Model::kAlphaDim>& rule, Rng& rng,
    const ExpectationRequest& request = ExpectationRequest()) {
  const typename Model::PiState pi_next = model.SamplePiTransition(particle.pi, action, rng);
  return ComputeExpectedTransition(model, particle, action, pi_next, rule, request);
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
