#ifndef RBPLAN_CORE_MODELS_PLUGIN_PLUGIN_RB_MODEL_H_
#define RBPLAN_CORE_MODELS_PLUGIN_PLUGIN_RB_MODEL_H_

// A plug-in's model (core/plugin/plugin_model.h) as a model of
// core/models/rb_model.h, run-time-sized: the same RBPF, SIR filter and
// planners as the built-in models run it (docs/MODELS.md). The
// Rao-Blackwell parts are the plug-in's; the full-state views the SIR filter
// and plain POMCP/POMCPOW need are made here from them: a full transition
// is the sampled one followed by a draw from N(F s^α + b, Q), an observation
// is h plus a draw from N(0, R(s^π)), its likelihood the Gaussian density
// with the angle components of the residual wrapped.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "absl/status/status.h"
#include "absl/types/span.h"
#include "core/math/rng.h"
#include "core/models/rb_model.h"
#include "core/plugin/plugin_model.h"

namespace rbplan {

struct ActionInfo;

class PluginRbModel {
 public:
  static constexpr int kPiDim = Eigen::Dynamic;
  static constexpr int kAlphaDim = Eigen::Dynamic;
  static constexpr int kStateDim = Eigen::Dynamic;
  static constexpr int kMaxPiDim = RBPLAN_MODEL_MAX_SAMPLED_DIM;
  static constexpr int kMaxAlphaDim = RBPLAN_MODEL_MAX_ANALYTIC_DIM;
  static constexpr int kMaxStateDim = RBPLAN_MODEL_MAX_SAMPLED_DIM + RBPLAN_MODEL_MAX_ANALYTIC_DIM;
  using PiState = VectorOf<kPiDim, kMaxPiDim>;
  using AlphaState = VectorOf<kAlphaDim, kMaxAlphaDim>;
  using AlphaCovariance = SquareMatrixOf<kAlphaDim, kMaxAlphaDim>;
  using State = VectorOf<kStateDim, kMaxStateDim>;
  static_assert(RBPLAN_MODEL_MAX_OBSERVATION_DIM <= kMaxObservationDim);
  static_assert(RBPLAN_MODEL_MAX_TERMINAL_EVENTS <= kMaxTerminalEvents);

  explicit PluginRbModel(std::shared_ptr<const PluginModel> model);

  const PluginModel& plugin() const { return *model_; }
  int pi_dim() const { return pi_dim_; }
  int alpha_dim() const { return alpha_dim_; }
  int state_dim() const { return pi_dim_ + alpha_dim_; }
  int num_actions() const { return model_->shape().num_actions; }
  double discount() const { return model_->shape().discount; }
  int observation_dim() const { return observation_dim_; }
  int max_steps() const { return model_->shape().max_steps; }

  PiState SamplePiTransition(const PiState& pi, int action, Rng& rng) const;
  AlphaTransitionOf<PluginRbModel> TractableTransition(const PiState& pi, const PiState& pi_next,
                                                       int action) const;

  ObservationVector Measure(const PiState& pi, const AlphaState& alpha) const;
  template <typename Derived>
  void MeasureInto(const PiState& pi, const AlphaState& alpha,
                   Eigen::MatrixBase<Derived>& out) const {
    double z[RBPLAN_MODEL_MAX_OBSERVATION_DIM];
    model_->Measure(pi.data(), alpha.data(), z);
    for (int i = 0; i < observation_dim_; ++i) out(i) = z[i];
  }
  // R(s^π): the plug-in's noise may depend on the sampled part
  // (rb_model.h, HasStateDependentObservationNoise).
  ObservationMatrix ObservationNoiseCovariance(const PiState& pi) const;
  // One R for the whole model, as the constant-R interface asks: R at a
  // sampled part drawn from the initial belief with seed 0. The core's
  // paths use ObservationNoiseCovariance(pi) for this model, never this.
  const ObservationMatrix& observation_noise_covariance() const { return initial_noise_; }
  ObservationVector ObservationResidual(const ObservationVector& a,
                                        const ObservationVector& b) const;
  template <typename Derived>
  void WrapResidualAngles(Eigen::MatrixBase<Derived>& residual) const {
    for (int i : angle_observation_components_) residual(i) = WrapAngle(residual(i));
  }
  absl::Status CheckObservation(const ObservationVector& observation) const;

  StepOutcome EvaluateStep(const PiState& pi_next, const AlphaState& alpha_next,
                           int action) const;
  int num_terminal_events() const { return model_->shape().num_terminal_events; }
  double terminal_event_reward(int event) const { return model_->terminal_event_reward(event); }

  // The plug-in's rollout policy (both kinds: a plug-in has one), and its
  // leaf value or 0. PluginScenario refuses a heuristic or guided rollout
  // for a plug-in without a policy.
  int HeuristicAction(const PiState& pi, const AlphaState& alpha_mean) const;
  int GuidedAction(const PiState& pi, const AlphaState& alpha_mean) const {
    return HeuristicAction(pi, alpha_mean);
  }
  double HeuristicValue(const PiState& pi, const AlphaState& alpha) const;

  PiState SampleInitialPi(Rng& rng) const;
  const AlphaState& initial_alpha_mean() const { return initial_mean_; }
  const AlphaCovariance& initial_alpha_covariance() const { return initial_covariance_; }

  State Compose(const PiState& pi, const AlphaState& alpha) const;
  PiState PiPart(const State& state) const { return state.head(pi_dim_); }
  AlphaState AlphaPart(const State& state) const { return state.tail(alpha_dim_); }
  State SampleTransition(const State& state, int action, Rng& rng) const;
  ObservationVector SampleObservation(const State& state, Rng& rng) const;
  double ObservationLogLikelihood(const ObservationVector& z, const State& state) const;
  void ObservationLogLikelihoods(const ObservationVector& z, const State* states, int count,
                                 double* log_likelihoods) const;

  absl::Span<const int> angle_state_components() const { return angle_state_components_; }
  absl::Span<const int> angle_pi_components() const { return angle_state_components_; }

 private:
  static double WrapAngle(double angle);

  std::shared_ptr<const PluginModel> model_;
  int pi_dim_ = 0;
  int alpha_dim_ = 0;
  int observation_dim_ = 0;
  AlphaState initial_mean_;
  AlphaCovariance initial_covariance_;
  ObservationMatrix initial_noise_;
  // Only sampled components may be angles (PluginModelFamily::Create).
  std::vector<int> angle_state_components_;
  std::vector<int> angle_observation_components_;
};

// The action's name (Session.actions); a plug-in's actions have no
// parameters.
ActionInfo DescribeAction(const PluginRbModel& model, int index);

}  // namespace rbplan

#endif  // RBPLAN_CORE_MODELS_PLUGIN_PLUGIN_RB_MODEL_H_
