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
#include <type_traits>
#include <utility>

#include "absl/base/attributes.h"
#include "core/filters/rb_particle.h"
#include "core/filters/small_cholesky.h"
#include "core/filters/ukf.h"
#include "core/math/gaussian.h"
#include "core/math/rng.h"
#include "core/models/rb_model.h"
#include "core/planners/quadrature_source.h"

namespace rbplan {

// Below this probability of continuing, a step is treated as terminal.
inline constexpr double kMinContinuation = 1e-3;

// The quadrature rules over a model's tractable part (bounded run-time
// dimension for a dynamic model, rb_model.h).
template <typename Model>
using AlphaQuadratureRule = FixedQuadratureRule<Model::kAlphaDim, kMaxAlphaDimOf<Model>>;
template <typename Model>
using AlphaQuadratureSource = QuadratureSource<Model::kAlphaDim, kMaxAlphaDimOf<Model>>;

// The observation algebra of the planners at observation length M: fixed at
// compile time when the planner has dispatched on the model's observation
// length (Planner::PlanFromRb, the lengths of RbParticleFilter::Update), so
// that h, the residuals and the UKF's matrices are fixed-size Eigen types
// with every loop bound known to the compiler; Eigen::Dynamic otherwise
// (the run-time-sized ObservationVector, through Measure and
// ObservationResidual as before).
template <int M, typename Model>
ObservationVectorOf<M> MeasureObservation(const Model& model, const typename Model::PiState& pi,
                                          const typename Model::AlphaState& alpha) {
  if constexpr (M == Eigen::Dynamic) {
    return model.Measure(pi, alpha);
  } else {
    ObservationVectorOf<M> z;
    model.MeasureInto(pi, alpha, z);
    return z;
  }
}

// a ⊖ b: the residual with its angular components wrapped. Always inlined:
// called for every sigma point, GCC kept it out of line, and the call with
// its vector returned through memory was 8 % of an RB-POMCPOW iteration.
template <int M, typename Model>
ABSL_ATTRIBUTE_ALWAYS_INLINE inline ObservationVectorOf<M> ObservationDifference(
    const Model& model, const ObservationVectorOf<M>& a, const ObservationVectorOf<M>& b) {
  if constexpr (M == Eigen::Dynamic) {
    return model.ObservationResidual(a, b);
  } else {
    ObservationVectorOf<M> r = a - b;
    model.WrapResidualAngles(r);
    return r;
  }
}

// The zero observation of length m (m is M when M is fixed).
template <int M>
ObservationVectorOf<M> ZeroObservation(int m) {
  if constexpr (M == Eigen::Dynamic) {
    return ObservationVectorOf<M>::Zero(m);
  } else {
    return ObservationVectorOf<M>::Zero();
  }
}

// Whether a model has the fixed-size measurement functions of rb_model.h
// (MeasureInto, WrapResidualAngles). The filters require them; the planners
// take the run-time-sized path for a model without them (the planner tests'
// small models).
template <typename Model, typename = void>
struct HasFixedSizeMeasurement : std::false_type {};
template <typename Model>
struct HasFixedSizeMeasurement<
    Model, std::void_t<decltype(std::declval<const Model&>().MeasureInto(
                           std::declval<const typename Model::PiState&>(),
                           std::declval<const typename Model::AlphaState&>(),
                           std::declval<Eigen::MatrixBase<ObservationVectorOf<8>>&>())),
                       decltype(std::declval<const Model&>().WrapResidualAngles(
                           std::declval<Eigen::MatrixBase<ObservationVectorOf<8>>&>()))>>
    : std::true_type {};

template <typename Model, int M = Eigen::Dynamic>
struct ExpectedTransition {
  RbParticle<Model> predicted;           // ŝ' = (s'^π, μ', Σ'), survival-conditioned if asked
  ObservationVectorOf<M> observation;    // ô = E[h(s'^π, s'^α)] (unset unless requested)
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

namespace expected_transition_internal {

// The model's own AlphaState for a point of the quadrature loop: the same
// object when the loop runs at the model's types, a copy (n doubles) when it
// runs at a fixed kernel size for a run-time-sized model.
template <typename Model, typename Vector>
decltype(auto) AsModelAlpha(const Vector& x) {
  if constexpr (std::is_same_v<Vector, typename Model::AlphaState>) {
    return (x);
  } else {
    return typename Model::AlphaState(x);
  }
}

// Column k of a rule's points at the loop's size K.
template <int K, typename Points>
decltype(auto) RulePoint(const Points& points, int k) {
  if constexpr (K == Eigen::Dynamic || Points::RowsAtCompileTime == K) {
    return points.col(k);
  } else {
    return points.col(k).template head<K>();
  }
}

// ComputeExpectedTransition with the quadrature loop's algebra (μ', L, the
// points, the survivors' moments) at tractable size K: the model's
// kAlphaDim, or, for a run-time-sized model, a fixed n ≤ kMaxFixedKernelDim
// (the UKF's hand-off, ukf.h), where loops with run-time bounds, Eigen's
// run-time product dispatch and SmallCholesky's run-time elimination made the
// loop 4× the fixed model's instructions (docs/PERFORMANCE.md, Plug-in models
// against compiled-in). At a fixed K this is the fixed-size model's code on
// the same numbers: the run-time-sized twin of a fixed model plans bit for
// bit as it.
template <int M, int K, typename Model>
ExpectedTransition<Model, M> ComputeExpectedTransitionAt(
    const Model& model, const RbParticle<Model>& particle, int action,
    const typename Model::PiState& pi_next, const AlphaQuadratureRule<Model>& rule,
    const ExpectationRequest& request) {
  static constexpr int kMaxK = K == Eigen::Dynamic ? kMaxAlphaDimOf<Model> : K;
  using AlphaState = VectorOf<K, kMaxK>;
  using AlphaCovariance = SquareMatrixOf<K, kMaxK>;
  using Observation = ObservationVectorOf<M>;
  ExpectedTransition<Model, M> result;
  result.predicted = PredictRbParticle(model, particle, pi_next, action);
  const AlphaState mean = result.predicted.mean;
  const int alpha_dim = AlphaDim(model);

  // L with L Lᵀ = Σ'. Σ' = F Σ Fᵀ + Q is positive definite whenever Σ is and
  // Q has its floor; a covariance that is not (corrupt input) is repaired on
  // a copy, so that the quadrature never sees NaN.
  // At a run-time size SmallCholesky's elimination (Eigen's LLT goes through
  // its run-time-sized blocks; at n = 1 both are one square root).
  using Factorization = std::conditional_t<K == Eigen::Dynamic, SmallCholesky<Eigen::Dynamic, kMaxK>,
                                           Eigen::LLT<AlphaCovariance>>;
  const AlphaCovariance predicted_covariance = result.predicted.covariance;
  Factorization llt(predicted_covariance);
  if (llt.info() != Eigen::Success) {
    AlphaCovariance repaired = predicted_covariance;
    RepairCovariance(repaired, 1e-12);
    llt.compute(repaired);
  }
  const AlphaCovariance factor = llt.matrixL();

  // Without ô nothing below reads these (m = 0 at run-time size).
  const int m = request.observation ? model.observation_dim() : 0;
  const Observation centre = request.observation
                                 ? MeasureObservation<M>(model, pi_next, result.predicted.mean)
                                 : ZeroObservation<M>(m);
  Observation offset_sum = ZeroObservation<M>(m);
  Observation survivor_offset_sum = ZeroObservation<M>(m);
  double running_reward = 0.0;
  double event_mass[kMaxTerminalEvents] = {};
  bool any_terminal = false;
  // Moments of the surviving points, about μ' (so that a rule's points
  // enter as L z_k and the sums stay well scaled).
  double survivor_weight = 0.0;
  AlphaState survivor_first = AlphaState::Zero(alpha_dim);
  AlphaCovariance survivor_second = AlphaCovariance::Zero(alpha_dim, alpha_dim);
  for (int k = 0; k < rule.size(); ++k) {
    const double w = rule.weights(k);
    const bool at_mean = k == rule.mean_point;
    const AlphaState delta = at_mean ? AlphaState::Zero(alpha_dim).eval()
                                     : AlphaState(factor * RulePoint<K>(rule.points, k));
    const AlphaState x = mean + delta;
    decltype(auto) model_x = AsModelAlpha<Model>(x);
    const StepOutcome outcome = model.EvaluateStep(pi_next, model_x, action);
    running_reward += w * outcome.running_reward;
    if (request.observation && !at_mean) {
      // Both offset sums here, in the order of k as ever: a residual kept
      // for a later branch drew a false maybe-uninitialized from GCC.
      const Observation residual =
          ObservationDifference<M>(model, MeasureObservation<M>(model, pi_next, model_x), centre);
      offset_sum.noalias() += w * residual;
      if (!outcome.terminal) survivor_offset_sum.noalias() += w * residual;
    }
    if (outcome.terminal) {
      event_mass[outcome.terminal_event] += w;
      any_terminal = true;
      continue;
    }
    survivor_weight += w;
    survivor_first.noalias() += w * delta;
    survivor_second.noalias() += w * delta * delta.transpose();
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
    const Observation& offsets =
        conditioned ? Observation(survivor_offset_sum / survivor_weight) : offset_sum;
    // Residual against zero wraps the angular components of the sum.
    result.observation = ObservationDifference<M>(model, (centre + offsets).eval(),
                                                  ZeroObservation<M>(m));
  }
  return result;
}

}  // namespace expected_transition_internal

// E[G(p, a)] given the sampled s'^π: deterministic in its inputs. M: the
// observation length of ô (see MeasureObservation). A run-time-sized model
// with n ≤ kMaxFixedKernelDim runs the loop at the fixed size n.
template <int M = Eigen::Dynamic, typename Model>
ExpectedTransition<Model, M> ComputeExpectedTransition(
    const Model& model, const RbParticle<Model>& particle, int action,
    const typename Model::PiState& pi_next, const AlphaQuadratureRule<Model>& rule,
    const ExpectationRequest& request = ExpectationRequest()) {
  if constexpr (Model::kAlphaDim == Eigen::Dynamic) {
    ExpectedTransition<Model, M> result;
    if (WithFixedKernelDim<kMaxAlphaDimOf<Model>>(AlphaDim(model), [&](auto size_tag) {
          result = expected_transition_internal::ComputeExpectedTransitionAt<
              M, decltype(size_tag)::value>(model, particle, action, pi_next, rule, request);
        })) {
      return result;
    }
  }
  return expected_transition_internal::ComputeExpectedTransitionAt<M, Model::kAlphaDim>(
      model, particle, action, pi_next, rule, request);
}

// E[G(p, a)] with s'^π ~ p(· | s^π, a) drawn from `rng` (one sample).
template <int M = Eigen::Dynamic, typename Model>
ExpectedTransition<Model, M> SampleExpectedTransition(
    const Model& model, const RbParticle<Model>& particle, int action,
    const AlphaQuadratureRule<Model>& rule, Rng& rng,
    const ExpectationRequest& request = ExpectationRequest()) {
  const typename Model::PiState pi_next = model.SamplePiTransition(particle.pi, action, rng);
  return ComputeExpectedTransition<M>(model, particle, action, pi_next, rule, request);
}

// The unscented prediction of the measurement of a predicted particle: the
// Gaussian N(ẑ, S) that gives the Rao-Blackwellized weight Z(o | ŝ, a, ŝ')
// and that the analytical update starts from. R is R(ŝ'^π) for a model with
// state-dependent noise (rb_model.h).
template <typename Model>
typename AlphaUkf<Model>::template Prediction<Eigen::Dynamic> PredictParticleMeasurement(
    const Model& model, const AlphaUkf<Model>& ukf, RbParticle<Model>& predicted) {
  return ukf.PredictMeasurement(
      predicted.mean, predicted.covariance, ObservationNoiseCovarianceAt(model, predicted.pi),
      [&](const typename Model::AlphaState& alpha) { return model.Measure(predicted.pi, alpha); },
      [&](const ObservationVector& a, const ObservationVector& b) {
        return model.ObservationResidual(a, b);
      });
}

// log Z(o | ŝ, a, ŝ') = log N(o; ẑ, S) (Algorithm 2, line 36).
template <typename Model>
double ObservationLogWeight(
    const Model& model,
    const typename AlphaUkf<Model>::template Prediction<Eigen::Dynamic>& prediction,
    const ObservationVector& observation) {
  return AlphaUkf<Model>::LogLikelihood(
      prediction, observation, [&](const ObservationVector& a, const ObservationVector& b) {
        return model.ObservationResidual(a, b);
      });
}

// AnalyticalUpdate(p, ŝ', o, a) (Algorithm 2, lines 18, 39, 43): the UKF
// update of the predicted particle with o, from its measurement prediction.
template <typename Model>
RbParticle<Model> AnalyticalUpdateFromPrediction(
    const Model& model, const AlphaUkf<Model>& ukf, const RbParticle<Model>& predicted,
    const typename AlphaUkf<Model>::template Prediction<Eigen::Dynamic>& prediction,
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
RbParticle<Model> AnalyticalUpdate(const Model& model, const AlphaUkf<Model>& ukf,
                                   const RbParticle<Model>& predicted,
                                   const ObservationVector& observation) {
  RbParticle<Model> prior = predicted;
  const typename AlphaUkf<Model>::template Prediction<Eigen::Dynamic> prediction =
      PredictParticleMeasurement(model, ukf, prior);
  return AnalyticalUpdateFromPrediction(model, ukf, prior, prediction, observation);
}

// The UKF work of the RB planners (Algorithm 2, lines 36, 39 and 43; the
// appendix's line 13) at observation length M, fixed at compile time or
// Eigen::Dynamic: the measurement prediction N(ẑ, S) of a predicted
// particle, the weight log N(o; ẑ, S) and the analytical update. R is
// converted to the M-sized type once, when the search is built, not at every
// step; a model with state-dependent noise (rb_model.h) gets R(ŝ'^π) of each
// predicted particle instead, converted per prediction. The free functions
// above are the Eigen::Dynamic case one call at a time (the filters' tests
// compare against them).
template <typename Model, int M>
class RbMeasurementUpdater {
 public:
  static constexpr int kAlphaDim = Model::kAlphaDim;
  static constexpr bool kStateDependentNoise = HasStateDependentObservationNoise<Model>::value;
  using Ukf = AlphaUkf<Model>;
  using Observation = ObservationVectorOf<M>;
  using Prediction = typename Ukf::template Prediction<M>;

  RbMeasurementUpdater(const Model* model, const Ukf* ukf) : model_(model), ukf_(ukf) {
    static_assert(M == Eigen::Dynamic || M > 0, "M: a positive length or Eigen::Dynamic");
    if constexpr (!kStateDependentNoise) {
      noise_covariance_ = model->observation_noise_covariance();
    } else if constexpr (M != Eigen::Dynamic) {
      noise_covariance_.setZero();  // unread; set so that copies copy numbers
    }
  }

  const Model& model() const { return *model_; }

  // N(ẑ, S) of `predicted`, whose covariance is repaired in place if it is
  // not positive definite (as PredictParticleMeasurement).
  Prediction Predict(RbParticle<Model>& predicted) const {
    if constexpr (kStateDependentNoise) {
      // R(ŝ'^π): the noise of a reading taken at the predicted s^π.
      const ObservationMatrixOf<M> noise = model_->ObservationNoiseCovariance(predicted.pi);
      return PredictWith(predicted, noise);
    } else {
      return PredictWith(predicted, noise_covariance_);
    }
  }

 private:
  Prediction PredictWith(RbParticle<Model>& predicted,
                         const ObservationMatrixOf<M>& noise_covariance) const {
    const auto& pi = predicted.pi;
    return ukf_->template PredictMeasurement<M>(
        predicted.mean, predicted.covariance, noise_covariance,
        [&](const typename Model::AlphaState& alpha) {
          return MeasureObservation<M>(*model_, pi, alpha);
        },
        [&](const Observation& a, const Observation& b) {
          return ObservationDifference<M>(*model_, a, b);
        });
  }

 public:
  // ẑ wrapped like an observation (ô of lines 28 and 12): a residual
  // against zero wraps the angles.
  Observation PredictedObservation(const Prediction& prediction) const {
    return ObservationDifference<M>(*model_, prediction.mean,
                                    ZeroObservation<M>(static_cast<int>(prediction.mean.size())));
  }

  // log Z(o | ŝ, a, ŝ') = log N(o; ẑ, S) (Algorithm 2, line 36).
  double LogWeight(const Prediction& prediction, const Observation& observation) const {
    return Ukf::template LogLikelihood<M>(
        prediction, observation, [&](const Observation& a, const Observation& b) {
          return ObservationDifference<M>(*model_, a, b);
        });
  }

  // AnalyticalUpdate from a measurement prediction of `predicted`; a failed
  // update (non-finite) keeps the prediction, as AnalyticalUpdateFromPrediction.
  // `log_weight`, if not null, receives log N(o; ẑ, S) from the update's own
  // forward substitution (UkfUpdateResult::log_likelihood, LogWeight's
  // formula), so that a weight and an update of the same prediction and o
  // cost one.
  RbParticle<Model> UpdateFromPrediction(const RbParticle<Model>& predicted,
                                         const Prediction& prediction,
                                         const Observation& observation,
                                         double* log_weight = nullptr) const {
    const auto updated = ukf_->UpdateFromPrediction(
        predicted.mean, predicted.covariance, prediction, observation,
        [&](const Observation& a, const Observation& b) {
          return ObservationDifference<M>(*model_, a, b);
        });
    if (log_weight != nullptr) *log_weight = updated.log_likelihood;
    if (!updated.mean.allFinite() || !updated.covariance.allFinite()) return predicted;
    return RbParticle<Model>{predicted.pi, updated.mean, updated.covariance};
  }

  // AnalyticalUpdate from scratch (prediction and update).
  RbParticle<Model> Update(const RbParticle<Model>& predicted,
                           const Observation& observation) const {
    RbParticle<Model> prior = predicted;
    const Prediction prediction = Predict(prior);
    return UpdateFromPrediction(prior, prediction, observation);
  }

 private:
  const Model* model_;
  const Ukf* ukf_;
  // The constant R at length M (unset for state-dependent noise).
  ObservationMatrixOf<M> noise_covariance_;
};

}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_EXPECTED_TRANSITION_H_
