#include "core/models/plugin/plugin_rb_model.h"

#include <cmath>
#include <utility>

#include "core/agent/planning_agent.h"

namespace rbplan {
namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;
constexpr double kLogTwoPi = 1.8378770664093454835606594728112;

// A draw from N(0, c), c symmetric positive semidefinite (a transition may
// leave a component noise-free: Q singular). LDLT with pivoting handles the
// semidefinite case; D's tiny negative rounding is clamped.
template <typename Vector, typename Matrix>
Vector GaussianDraw(const Matrix& c, Rng& rng) {
  const int n = static_cast<int>(c.rows());
  Vector z(n);
  for (int i = 0; i < n; ++i) z(i) = rng.Normal();
  const Eigen::LDLT<Matrix> ldlt(c);
  Vector scaled(n);
  const auto d = ldlt.vectorD();
  for (int i = 0; i < n; ++i) scaled(i) = std::sqrt(std::max(d(i), 0.0)) * z(i);
  // c = Pᵀ L D Lᵀ P: x = Pᵀ L D^½ z has covariance c.
  Vector x = ldlt.matrixL() * scaled;
  return ldlt.transpositionsP().transpose() * x;
}

}  // namespace

PluginRbModel::PluginRbModel(std::shared_ptr<const PluginModel> model)
    : model_(std::move(model)),
      pi_dim_(model_->shape().sampled_dim),
      alpha_dim_(model_->shape().analytic_dim),
      observation_dim_(model_->shape().observation_dim) {
  initial_mean_.resize(alpha_dim_);
  initial_covariance_.resize(alpha_dim_, alpha_dim_);
  model_->InitialAnalytic(initial_mean_.data(), initial_covariance_.data());
  for (int c = 0; c < pi_dim_; ++c) {
    if (model_->state_component_is_angle(c)) angle_state_components_.push_back(c);
  }
  for (int c = 0; c < observation_dim_; ++c) {
    if (model_->observation_component_is_angle(c)) angle_observation_components_.push_back(c);
  }
  Rng rng(0);
  initial_noise_ = ObservationNoiseCovariance(SampleInitialPi(rng));
}

double PluginRbModel::WrapAngle(double angle) {
  // (−π, π], as the core's angles are.
  double wrapped = std::remainder(angle, kTwoPi);
  if (wrapped <= -kTwoPi / 2) wrapped += kTwoPi;
  return wrapped;
}

PluginRbModel::PiState PluginRbModel::SamplePiTransition(const PiState& pi, int action,
                                                         Rng& rng) const {
  PiState next(pi_dim_);
  model_->SampleSampledTransition(pi.data(), action, rng, next.data());
  for (int c : angle_state_components_) next(c) = WrapAngle(next(c));
  return next;
}

AlphaTransitionOf<PluginRbModel> PluginRbModel::TractableTransition(const PiState& pi,
                                                                    const PiState& pi_next,
                                                                    int action) const {
  AlphaTransitionOf<PluginRbModel> t;
  t.F.resize(alpha_dim_, alpha_dim_);
  t.b.resize(alpha_dim_);
  t.Q.resize(alpha_dim_, alpha_dim_);
  model_->AnalyticTransition(pi.data(), pi_next.data(), action, t.F.data(), t.b.data(),
                             t.Q.data());
  return t;
}

ObservationVector PluginRbModel::Measure(const PiState& pi, const AlphaState& alpha) const {
  ObservationVector z(observation_dim_);
  model_->Measure(pi.data(), alpha.data(), z.data());
  return z;
}

ObservationMatrix PluginRbModel::ObservationNoiseCovariance(const PiState& pi) const {
  ObservationMatrix r(observation_dim_, observation_dim_);
  model_->ObservationNoise(pi.data(), r.data());
  return r;
}

ObservationVector PluginRbModel::ObservationResidual(const ObservationVector& a,
                                                     const ObservationVector& b) const {
  ObservationVector r = a - b;
  WrapResidualAngles(r);
  return r;
}

absl::Status PluginRbModel::CheckObservation(const ObservationVector& observation) const {
  return model_->CheckObservation(observation.data());
}

StepOutcome PluginRbModel::EvaluateStep(const PiState& pi_next, const AlphaState& alpha_next,
                                        int action) const {
  const rbplan_step_outcome got = model_->EvaluateStep(pi_next.data(), alpha_next.data(), action);
  StepOutcome outcome;
  outcome.running_reward = got.running_reward;
  outcome.terminal_event = got.terminal_event;
  outcome.terminal = got.terminal_event >= 0;
  outcome.reward = got.running_reward +
                   (outcome.terminal ? model_->terminal_event_reward(got.terminal_event) : 0.0);
  return outcome;
}

int PluginRbModel::HeuristicAction(const PiState& pi, const AlphaState& alpha_mean) const {
  return model_->family().has_rollout_policy() ? model_->RolloutAction(pi.data(), alpha_mean.data())
                                               : 0;
}

double PluginRbModel::HeuristicValue(const PiState& pi, const AlphaState& alpha) const {
  return model_->family().has_leaf_value() ? model_->LeafValue(pi.data(), alpha.data()) : 0.0;
}

PluginRbModel::PiState PluginRbModel::SampleInitialPi(Rng& rng) const {
  PiState pi(pi_dim_);
  model_->SampleInitialSampled(rng, pi.data());
  for (int c : angle_state_components_) pi(c) = WrapAngle(pi(c));
  return pi;
}

PluginRbModel::State PluginRbModel::Compose(const PiState& pi, const AlphaState& alpha) const {
  State state(pi_dim_ + alpha_dim_);
  state.head(pi_dim_) = pi;
  state.tail(alpha_dim_) = alpha;
  return state;
}

PluginRbModel::State PluginRbModel::SampleTransition(const State& state, int action,
                                                     Rng& rng) const {
  const PiState pi = PiPart(state);
  const PiState pi_next = SamplePiTransition(pi, action, rng);
  const AlphaTransitionOf<PluginRbModel> t = TractableTransition(pi, pi_next, action);
  const AlphaState alpha_next =
      t.F * AlphaPart(state) + t.b + GaussianDraw<AlphaState>(t.Q, rng);
  return Compose(pi_next, alpha_next);
}

ObservationVector PluginRbModel::SampleObservation(const State& state, Rng& rng) const {
  const PiState pi = PiPart(state);
  return Measure(pi, AlphaPart(state)) +
         GaussianDraw<ObservationVector>(ObservationNoiseCovariance(pi), rng);
}

double PluginRbModel::ObservationLogLikelihood(const ObservationVector& z,
                                               const State& state) const {
  const PiState pi = PiPart(state);
  const ObservationVector residual = ObservationResidual(z, Measure(pi, AlphaPart(state)));
  const Eigen::LLT<ObservationMatrix> llt(ObservationNoiseCovariance(pi));
  const ObservationVector whitened = llt.matrixL().solve(residual);
  double log_determinant = 0.0;
  for (int i = 0; i < observation_dim_; ++i) log_determinant += 2.0 * std::log(llt.matrixL()(i, i));
  return -0.5 * (whitened.squaredNorm() + log_determinant + observation_dim_ * kLogTwoPi);
}

void PluginRbModel::ObservationLogLikelihoods(const ObservationVector& z, const State* states,
                                              int count, double* log_likelihoods) const {
  for (int i = 0; i < count; ++i) log_likelihoods[i] = ObservationLogLikelihood(z, states[i]);
}

ActionInfo DescribeAction(const PluginRbModel& model, int index) {
  ActionInfo info;
  info.name = model.plugin().action_name(index);
  return info;
}

}  // namespace rbplan
