#ifndef RBPLAN_CORE_MODELS_PLUGIN_PLUGIN_RB_MODEL_H_
#define RBPLAN_CORE_MODELS_PLUGIN_PLUGIN_RB_MODEL_H_

// A plug-in's model (core/plugin/plugin_model.h) as a model of
// core/models/rb_model.h with run-time sizes: the same RBPF, SIR filter and
// planners as the built-in models run it (docs/MODELS.md). The
// Rao-Blackwell parts are the plug-in's; the full-state views the SIR filter
// and plain POMCP/POMCPOW need are the plug-in's own when it gives them
// (model_plugin_abi.h, sample_transition), else made here from the parts: a
// full transition is the sampled one followed by a draw from
// N(F s^α + b, Q), an observation is h plus a draw from N(0, R(s^π)), its
// likelihood the Gaussian density with the angle components of the residual
// wrapped.
//
// The capacities are template arguments: a session's model is the smallest
// BoundedPluginRbModel of a short ladder that holds its sizes
// (plugin_agents.h), so that a 1 + 3 light-dark model's particles and
// kernels are not those of the ABI's 8 + 16 bounds (docs/PERFORMANCE.md,
// Run-time model sizes).

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/types/span.h"
#include "core/math/angles.h"
#include "core/math/rng.h"
#include "core/models/rb_model.h"
#include "core/plugin/plugin_model.h"

namespace rbplan {

namespace plugin_rb_model_internal {

inline constexpr double kLogTwoPi = 1.8378770664093454835606594728112;

// Whether Eigen's Cholesky factorizations (which read the lower triangle
// only) see `c` as a diagonal matrix with finite entries >= 0: every
// coefficient below the diagonal is zero. For such a matrix the draws and
// densities below take a shortcut that gives Eigen's numbers bit for bit
// (tests/plugins/light_dark_twin_test.cc checks it against Eigen on
// diagonals with ties, zeros and every order); any other matrix takes
// Eigen's LDLT / LLT. It is a run-time check, not an assumption: a model
// whose R or Q is not diagonal gets the general path at that call.
template <typename Matrix>
bool IsNonNegativeDiagonal(const Matrix& c) {
  const int n = static_cast<int>(c.rows());
  for (int j = 0; j < n; ++j) {
    const double d = c(j, j);
    if (!(d >= 0.0) || !std::isfinite(d)) return false;
    for (int i = j + 1; i < n; ++i) {
      if (c(i, j) != 0.0) return false;
    }
  }
  return true;
}

// A draw from N(0, c), c symmetric positive semidefinite (a transition may
// leave a component noise-free: Q singular), through Eigen's LDLT with
// pivoting (which handles the semidefinite case; D's tiny negative rounding
// is clamped). `z` holds n standard normals.
template <typename Vector, typename Matrix>
Vector GaussianDrawLdlt(const Matrix& c, Vector z) {
  const int n = static_cast<int>(c.rows());
  const Eigen::LDLT<Matrix> ldlt(c);
  const auto d = ldlt.vectorD();
  for (int i = 0; i < n; ++i) z(i) *= std::sqrt(std::max(d(i), 0.0));
  // c = Pᵀ L D Lᵀ P: x = Pᵀ L D^½ z has covariance c.
  const Vector x = ldlt.matrixL() * z;
  return ldlt.transpositionsP().transpose() * x;
}

// GaussianDrawLdlt for a diagonal c (IsNonNegativeDiagonal) without the
// factorization, to the bit: LDLT's pivoting on a diagonal matrix only
// permutes the diagonal (at step k the largest |d| of d[k..], its first
// occurrence, swapped to k), L is the identity, so x = D^½ z (+ 0.0: the
// product L z starts from +0, which turns a −0 into +0) and Pᵀ undoes the
// transpositions in reverse order.
template <typename Vector, typename Matrix>
Vector GaussianDrawDiagonal(const Matrix& c, Vector z) {
  const int n = static_cast<int>(c.rows());
  Vector d = c.diagonal();
  int transpositions[RBPLAN_MODEL_MAX_OBSERVATION_DIM];
  for (int k = 0; k < n; ++k) {
    int biggest = k;
    for (int j = k + 1; j < n; ++j) {
      if (std::abs(d(j)) > std::abs(d(biggest))) biggest = j;
    }
    transpositions[k] = biggest;
    std::swap(d(k), d(biggest));
  }
  for (int i = 0; i < n; ++i) z(i) = z(i) * std::sqrt(std::max(d(i), 0.0)) + 0.0;
  for (int k = n - 1; k >= 0; --k) {
    if (transpositions[k] != k) std::swap(z(k), z(transpositions[k]));
  }
  return z;
}

// A draw from N(0, c): n normals from `rng`, then c's square root.
template <typename Vector, typename Matrix>
Vector GaussianDraw(const Matrix& c, Rng& rng) {
  const int n = static_cast<int>(c.rows());
  Vector z(n);
  for (int i = 0; i < n; ++i) z(i) = rng.Normal();
  return IsNonNegativeDiagonal(c) ? GaussianDrawDiagonal<Vector>(c, std::move(z))
                                  : GaussianDrawLdlt<Vector>(c, std::move(z));
}

// log N(residual; 0, r), r symmetric positive definite, through Eigen's LLT:
// −½ (|L⁻¹ residual|² + log det r + m log 2π).
inline double GaussianLogDensityLlt(const ObservationVector& residual, const ObservationMatrix& r) {
  const int m = static_cast<int>(residual.size());
  const Eigen::LLT<ObservationMatrix> llt(r);
  const ObservationVector whitened = llt.matrixL().solve(residual);
  double log_determinant = 0.0;
  for (int i = 0; i < m; ++i) log_determinant += 2.0 * std::log(llt.matrixL()(i, i));
  return -0.5 * (whitened.squaredNorm() + log_determinant + m * kLogTwoPi);
}

// The same for a diagonal r with entries > 0 and a finite residual, to the
// bit: LLT's L is then diag(√r_ii) (zeros below it), and the triangular
// solve divides each component by its √r_ii (what it subtracts is ±0, which
// can change only a zero's sign, and the residual enters squared).
inline double GaussianLogDensity(const ObservationVector& residual, const ObservationMatrix& r) {
  const int m = static_cast<int>(residual.size());
  if (!IsNonNegativeDiagonal(r) || !residual.allFinite()) {
    return GaussianLogDensityLlt(residual, r);
  }
  ObservationVector whitened(m);
  double log_determinant = 0.0;
  // √r_ii and its log once per run of equal entries (an isotropic R, as
  // the light-dark example's, has one): the same numbers, m − 1 fewer logs.
  double previous_entry = std::numeric_limits<double>::quiet_NaN();
  double l = 0.0;
  double log_l = 0.0;
  for (int i = 0; i < m; ++i) {
    if (!(r(i, i) > 0.0)) return GaussianLogDensityLlt(residual, r);
    if (!(r(i, i) == previous_entry)) {
      previous_entry = r(i, i);
      l = std::sqrt(previous_entry);
      log_l = std::log(l);
    }
    whitened(i) = residual(i) / l;
    log_determinant += 2.0 * log_l;
  }
  return -0.5 * (whitened.squaredNorm() + log_determinant + m * kLogTwoPi);
}

}  // namespace plugin_rb_model_internal

struct ActionInfo;

template <int MaxPi, int MaxAlpha>
class BoundedPluginRbModel {
 public:
  static_assert(MaxPi <= RBPLAN_MODEL_MAX_SAMPLED_DIM && MaxAlpha <= RBPLAN_MODEL_MAX_ANALYTIC_DIM);
  static_assert(RBPLAN_MODEL_MAX_OBSERVATION_DIM <= kMaxObservationDim);
  static_assert(RBPLAN_MODEL_MAX_TERMINAL_EVENTS <= kMaxTerminalEvents);
  static constexpr int kPiDim = Eigen::Dynamic;
  static constexpr int kAlphaDim = Eigen::Dynamic;
  static constexpr int kStateDim = Eigen::Dynamic;
  static constexpr int kMaxPiDim = MaxPi;
  static constexpr int kMaxAlphaDim = MaxAlpha;
  static constexpr int kMaxStateDim = MaxPi + MaxAlpha;
  using PiState = VectorOf<kPiDim, kMaxPiDim>;
  using AlphaState = VectorOf<kAlphaDim, kMaxAlphaDim>;
  using AlphaCovariance = SquareMatrixOf<kAlphaDim, kMaxAlphaDim>;
  using State = VectorOf<kStateDim, kMaxStateDim>;

  // Whether a model of this shape fits these capacities.
  static bool Fits(const rbplan_model_shape& shape) {
    return shape.sampled_dim <= MaxPi && shape.analytic_dim <= MaxAlpha;
  }

  // `model` fits (Fits(model->shape())).
  explicit BoundedPluginRbModel(std::shared_ptr<const PluginModel> model)
      : model_(std::move(model)),
        pi_dim_(model_->shape().sampled_dim),
        alpha_dim_(model_->shape().analytic_dim),
        observation_dim_(model_->shape().observation_dim),
        full_state_views_(model_->family().has_full_state_views()) {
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

  const PluginModel& plugin() const { return *model_; }
  int pi_dim() const { return pi_dim_; }
  int alpha_dim() const { return alpha_dim_; }
  int state_dim() const { return pi_dim_ + alpha_dim_; }
  int num_actions() const { return model_->shape().num_actions; }
  double discount() const { return model_->shape().discount; }
  int observation_dim() const { return observation_dim_; }
  int max_steps() const { return model_->shape().max_steps; }

  // Algorithm 1, line 2: the plug-in's draw of s'^π, angles wrapped.
  PiState SamplePiTransition(const PiState& pi, int action, Rng& rng) const {
    PiState next(pi_dim_);
    model_->SampleSampledTransition(pi.data(), action, rng, next.data());
    for (int c : angle_state_components_) next(c) = WrapAngle(next(c));
    return next;
  }
  // Algorithm 1, line 3: F, b, Q of the analytic part's Kalman predict.
  AlphaTransitionOf<BoundedPluginRbModel> TractableTransition(const PiState& pi,
                                                              const PiState& pi_next,
                                                              int action) const {
    AlphaTransitionOf<BoundedPluginRbModel> t;
    t.F.resize(alpha_dim_, alpha_dim_);
    t.b.resize(alpha_dim_);
    t.Q.resize(alpha_dim_, alpha_dim_);
    model_->AnalyticTransition(pi.data(), pi_next.data(), action, t.F.data(), t.b.data(),
                               t.Q.data());
    return t;
  }

  ObservationVector Measure(const PiState& pi, const AlphaState& alpha) const {
    ObservationVector z(observation_dim_);
    model_->Measure(pi.data(), alpha.data(), z.data());
    return z;
  }
  template <typename Derived>
  void MeasureInto(const PiState& pi, const AlphaState& alpha,
                   Eigen::MatrixBase<Derived>& out) const {
    double z[RBPLAN_MODEL_MAX_OBSERVATION_DIM];
    model_->Measure(pi.data(), alpha.data(), z);
    for (int i = 0; i < observation_dim_; ++i) out(i) = z[i];
  }
  // R(s^π): a plug-in's noise may depend on the sampled part
  // (rb_model.h, HasStateDependentObservationNoise), so the core's paths
  // ask for it at every particle.
  ObservationMatrix ObservationNoiseCovariance(const PiState& pi) const {
    ObservationMatrix r(observation_dim_, observation_dim_);
    model_->ObservationNoise(pi.data(), r.data());
    return r;
  }
  // One R for the whole model, as the constant-R interface asks: R at a
  // sampled part drawn from the initial belief with seed 0. The core's
  // paths use ObservationNoiseCovariance(pi) for this model, never this.
  const ObservationMatrix& observation_noise_covariance() const { return initial_noise_; }
  ObservationVector ObservationResidual(const ObservationVector& a,
                                        const ObservationVector& b) const {
    ObservationVector r = a - b;
    WrapResidualAngles(r);
    return r;
  }
  template <typename Derived>
  void WrapResidualAngles(Eigen::MatrixBase<Derived>& residual) const {
    for (int i : angle_observation_components_) residual(i) = WrapAngle(residual(i));
  }
  absl::Status CheckObservation(const ObservationVector& observation) const {
    return model_->CheckObservation(observation.data());
  }

  StepOutcome EvaluateStep(const PiState& pi_next, const AlphaState& alpha_next,
                           int action) const {
    const rbplan_step_outcome got =
        model_->EvaluateStep(pi_next.data(), alpha_next.data(), action);
    StepOutcome outcome;
    outcome.running_reward = got.running_reward;
    outcome.terminal_event = got.terminal_event;
    outcome.terminal = got.terminal_event >= 0;
    outcome.reward = got.running_reward +
                     (outcome.terminal ? model_->terminal_event_reward(got.terminal_event) : 0.0);
    return outcome;
  }
  int num_terminal_events() const { return model_->shape().num_terminal_events; }
  double terminal_event_reward(int event) const { return model_->terminal_event_reward(event); }

  // The plug-in's rollout policy for both kinds (a plug-in has one), and
  // its leaf value or 0 (docs/MODELS.md). PluginScenario refuses a
  // heuristic or guided rollout for a plug-in without a policy.
  int HeuristicAction(const PiState& pi, const AlphaState& alpha_mean) const {
    return model_->family().has_rollout_policy()
               ? model_->RolloutAction(pi.data(), alpha_mean.data())
               : 0;
  }
  int GuidedAction(const PiState& pi, const AlphaState& alpha_mean) const {
    return HeuristicAction(pi, alpha_mean);
  }
  double HeuristicValue(const PiState& pi, const AlphaState& alpha) const {
    return model_->family().has_leaf_value() ? model_->LeafValue(pi.data(), alpha.data()) : 0.0;
  }

  PiState SampleInitialPi(Rng& rng) const {
    PiState pi(pi_dim_);
    model_->SampleInitialSampled(rng, pi.data());
    for (int c : angle_state_components_) pi(c) = WrapAngle(pi(c));
    return pi;
  }
  const AlphaState& initial_alpha_mean() const { return initial_mean_; }
  const AlphaCovariance& initial_alpha_covariance() const { return initial_covariance_; }

  State Compose(const PiState& pi, const AlphaState& alpha) const {
    State state(pi_dim_ + alpha_dim_);
    state.head(pi_dim_) = pi;
    state.tail(alpha_dim_) = alpha;
    return state;
  }
  PiState PiPart(const State& state) const { return state.head(pi_dim_); }
  AlphaState AlphaPart(const State& state) const { return state.tail(alpha_dim_); }
  // The full-state views (the SIR filter, POMCP, POMCPOW): the plug-in's
  // own when it gives them (model_plugin_abi.h, sample_transition), else
  // composed from its Rao-Blackwell parts (the Composed* functions below).
  State SampleTransition(const State& state, int action, Rng& rng) const {
    if (!full_state_views_) return ComposedSampleTransition(state, action, rng);
    State next(pi_dim_ + alpha_dim_);
    model_->SampleTransition(state.data(), action, rng, next.data());
    for (int c : angle_state_components_) next(c) = WrapAngle(next(c));
    return next;
  }
  ObservationVector SampleObservation(const State& state, Rng& rng) const {
    if (!full_state_views_) return ComposedSampleObservation(state, rng);
    ObservationVector z(observation_dim_);
    model_->SampleObservation(state.data(), rng, z.data());
    for (int i : angle_observation_components_) z(i) = WrapAngle(z(i));
    return z;
  }
  double ObservationLogLikelihood(const ObservationVector& z, const State& state) const {
    return full_state_views_ ? model_->ObservationLogLikelihood(z.data(), state.data())
                             : ComposedObservationLogLikelihood(z, state);
  }

  // The sampled part's draw, then the analytic part's from N(F s^α + b, Q)
  // (the order the RBPF's particles see them).
  State ComposedSampleTransition(const State& state, int action, Rng& rng) const {
    const PiState pi = PiPart(state);
    const PiState pi_next = SamplePiTransition(pi, action, rng);
    const AlphaTransitionOf<BoundedPluginRbModel> t = TractableTransition(pi, pi_next, action);
    const AlphaState alpha_next =
        t.F * AlphaPart(state) + t.b +
        plugin_rb_model_internal::GaussianDraw<AlphaState>(t.Q, rng);
    return Compose(pi_next, alpha_next);
  }
  ObservationVector ComposedSampleObservation(const State& state, Rng& rng) const {
    const PiState pi = PiPart(state);
    ObservationVector z =
        Measure(pi, AlphaPart(state)) +
        plugin_rb_model_internal::GaussianDraw<ObservationVector>(ObservationNoiseCovariance(pi),
                                                                  rng);
    for (int i : angle_observation_components_) z(i) = WrapAngle(z(i));
    return z;
  }
  double ComposedObservationLogLikelihood(const ObservationVector& z, const State& state) const {
    const PiState pi = PiPart(state);
    const ObservationVector residual = ObservationResidual(z, Measure(pi, AlphaPart(state)));
    return plugin_rb_model_internal::GaussianLogDensity(residual, ObservationNoiseCovariance(pi));
  }
  void ObservationLogLikelihoods(const ObservationVector& z, const State* states, int count,
                                 double* log_likelihoods) const {
    for (int i = 0; i < count; ++i) log_likelihoods[i] = ObservationLogLikelihood(z, states[i]);
  }

  // Only sampled components may be angles (PluginModelFamily::Create), so
  // the full state's angle components are the sampled part's.
  absl::Span<const int> angle_state_components() const { return angle_state_components_; }
  absl::Span<const int> angle_pi_components() const { return angle_state_components_; }

 private:
  std::shared_ptr<const PluginModel> model_;
  int pi_dim_ = 0;
  int alpha_dim_ = 0;
  int observation_dim_ = 0;
  bool full_state_views_ = false;
  AlphaState initial_mean_;
  AlphaCovariance initial_covariance_;
  ObservationMatrix initial_noise_;
  std::vector<int> angle_state_components_;
  std::vector<int> angle_observation_components_;
};

// The action's name (Session.actions); a plug-in's actions have no
// parameters. Found by argument-dependent lookup (core/agent/model_agent.h).
template <int MaxPi, int MaxAlpha>
ActionInfo DescribeAction(const BoundedPluginRbModel<MaxPi, MaxAlpha>& model, int index);

}  // namespace rbplan

#endif  // RBPLAN_CORE_MODELS_PLUGIN_PLUGIN_RB_MODEL_H_
