#ifndef RBPLAN_CORE_FILTERS_RB_PARTICLE_H_
#define RBPLAN_CORE_FILTERS_RB_PARTICLE_H_

#include "core/filters/ukf.h"
#include "core/models/rb_model.h"

namespace rbplan {

// A Rao-Blackwellized particle: a sample of the non-tractable part s^π and the
// sufficient statistics Θ = (μ, Σ) of the Gaussian s^α | s^π
// (docs/ARCHITECTURE.md, The Rao-Blackwell factorization).
template <typename Model>
struct RbParticle {
  typename Model::PiState pi;
  typename Model::AlphaState mean;
  typename Model::AlphaCovariance covariance;
};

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
// single pass unless h is strongly nonlinear over the particle's prior.
template <typename Model>
UkfUpdateResult<Model::kAlphaDim> CorrectRbParticle(
    const Model& model, const UnscentedKalmanFilter<Model::kAlphaDim>& ukf,
    const RbParticle<Model>& predicted, const ObservationVector& observation,
    UkfIterationReport* iteration = nullptr) {
  return ukf.IteratedUpdate(
      predicted.mean, predicted.covariance, observation, model.observation_noise_covariance(),
      [&](const typename Model::AlphaState& alpha) { return model.Measure(predicted.pi, alpha); },
      [&](const ObservationVector& a, const ObservationVector& b) {
        return model.ObservationResidual(a, b);
      },
      iteration);
}

// CorrectRbParticle at a fixed observation length M (the RBPF's dispatch,
// RbParticleFilter::Update): the same update through the model's MeasureInto
// and WrapResidualAngles on M-sized vectors, with the observation and R
// converted once per step by the caller. Agrees with CorrectRbParticle to
// rounding (tests/core/rb_particle_test.cc).
template <int M, typename Model>
UkfUpdateResult<Model::kAlphaDim, M> CorrectRbParticleFixedSize(
    const Model& model, const UnscentedKalmanFilter<Model::kAlphaDim>& ukf,
    const RbParticle<Model>& predicted, const ObservationVectorOf<M>& observation,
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
