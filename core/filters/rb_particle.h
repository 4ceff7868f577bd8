#ifndef RBPLAN_CORE_FILTERS_RB_PARTICLE_H_
#define RBPLAN_CORE_FILTERS_RB_PARTICLE_H_

#include "core/filters/ukf.h"
#include "core/models/rb_model.h"

namespace rbplan {

// A Rao-Blackwellized particle: a sample of the non-tractable part s^π and the
// sufficient statistics Θ = (μ, Σ) of the Gaussian s^α | s^π
// (docs/ARCHITECTURE.md, The Rao-Blackwell factorization). A run-time-sized
// model's parts are bounded-dynamic Eigen types (rb_model.h): a particle is
// still one flat object, never on the heap.
template <typename Model>
struct RbParticle {
  typename Model::PiState pi;
  typename Model::AlphaState mean;
  typename Model::AlphaCovariance covariance;
};

// The UKF over a model's tractable part (a run-time size bounded by
// kMaxAlphaDim for a dynamic model; UnscentedKalmanFilter<kAlphaDim> for a
// fixed one).
template <typename Model>
using AlphaUkf = UnscentedKalmanFilter<Model::kAlphaDim, kMaxAlphaDimOf<Model>>;

// The Kalman predict of AnalytUpd given the sampled s'^π (Algorithm 1, lines
// 2–3): exact, because the tractable process model is linear-Gaussian given
// (s^π, s'^π, a).
template <typename Model>
RbParticle<Model> PredictRbParticle(const Model& model, const RbParticle<Model>& particle,
                                    const typename Model::PiState& pi_next, int action) {
  RbParticle<Model> predicted{pi_next, particle.mean, particle.covariance};
  KalmanPredict(model.TractableTransition(particle.pi, pi_next, action), predicted.mean,
                predicted.covariance);
  return predicted;
}

// The unscented measurement update of a predicted particle with observation o:
// the posterior Θ' and the innovation likelihood Λ (Algorithm 1, line 3). It
// is the iterated update (UnscentedKalmanFilter::IteratedUpdate), which is the
// single pass unless h is strongly nonlinear over the particle's prior. R is
// R(s'^π) of the predicted particle for a model with state-dependent noise
// (rb_model.h), else the constant R.
template <typename Model>
typename AlphaUkf<Model>::template Result<Eigen::Dynamic> CorrectRbParticle(
    const Model& model, const AlphaUkf<Model>& ukf, const RbParticle<Model>& predicted,
    const ObservationVector& observation, UkfIterationReport* iteration = nullptr) {
  return ukf.IteratedUpdate(
      predicted.mean, predicted.covariance, observation,
      ObservationNoiseCovarianceAt(model, predicted.pi),
      [&](const typename Model::AlphaState& alpha) { return model.Measure(predicted.pi, alpha); },
      [&](const ObservationVector& a, const ObservationVector& b) {
        return model.ObservationResidual(a, b);
      },
      iteration);
}

// CorrectRbParticle at a fixed observation length M (the RBPF's dispatch,
// RbParticleFilter::Update): the same update through the model's MeasureInto
// and WrapResidualAngles on M-sized vectors, with the observation and R
// converted once per step by the caller (per particle, R(s'^π), for a model
// with state-dependent noise). Agrees with CorrectRbParticle to rounding
// (tests/core/rb_particle_test.cc).
template <int M, typename Model>
typename AlphaUkf<Model>::template Result<M> CorrectRbParticleFixedSize(
    const Model& model, const AlphaUkf<Model>& ukf, const RbParticle<Model>& predicted,
    const ObservationVectorOf<M>& observation,
    const ObservationMatrixOf<M>& noise_covariance, UkfIterationReport* iteration = nullptr) {
  static_assert(M != Eigen::Dynamic, "the run-time-sized update is CorrectRbParticle");
  using ObservationVectorM = ObservationVectorOf<M>;
  return ukf.template IteratedUpdate<M>(
      predicted.mean, predicted.covariance, observation, noise_covariance,
      [&](const typename Model::AlphaState& alpha) {
        ObservationVectorM z;
        model.MeasureInto(predicted.pi, alpha, z);
        return z;
      },
      [&](const auto& a, const auto& b) {
        ObservationVectorM r = a - b;
        model.WrapResidualAngles(r);
        return r;
      },
      iteration);
}

}  // namespace rbplan

#endif  // RBPLAN_CORE_FILTERS_RB_PARTICLE_H_
