#ifndef RBPLAN_TESTS_SUPPORT_LIGHT_DARK_MODEL_DYNAMIC_LIGHT_DARK_MODEL_H_
#define RBPLAN_TESTS_SUPPORT_LIGHT_DARK_MODEL_DYNAMIC_LIGHT_DARK_MODEL_H_

// The light-dark plug-in's model compiled in with its sizes known only when
// the model is built, as rbplan compiles in a model whose sizes come with
// the session (search and rescue's grid, core/models/rb_model.h): kPiDim,
// kAlphaDim and kStateDim are Eigen::Dynamic, the dimension d a constructor
// argument, the capacities template arguments — those of the plug-in rung a
// session of that d gets (core/models/plugin/plugin_agents.h), so that its
// particles are the plug-in's bounded-dynamic types.
//
// It is the third party of bench/plugin_model.cc: against the plug-in it
// isolates what the plug-in boundary costs (the C table's calls, F, Q and R
// handed over as dense matrices, the plug-in's code at a run-time d), since
// both run at the same run-time sizes; against LightDarkModel<D>
// (light_dark_model.h) it shows what run-time sizes cost a compiled-in
// model. Like LightDarkModel<D> it uses what it knows of the model (F = I, R
// and Q multiples of I, σ rather than a factorization of σ² I) and computes
// every number in the plug-in's order (LightDarkRules), so that the same seed
// gives the same bits (tests/plugins/light_dark_twin_test.cc).

#include <Eigen/Core>

#include "absl/status/status.h"
#include "absl/types/span.h"
#include "core/math/rng.h"
#include "core/models/rb_model.h"
#include "tests/support/light_dark_model/light_dark_model.h"

namespace rbplan::testing {

template <int MaxPi, int MaxAlpha>
class BoundedLightDarkModel {
 public:
  static_assert(MaxPi >= 1 && MaxAlpha >= 1);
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

  // d in [2, min(12, MaxAlpha + 1)] (the plug-in's dimension parameter).
  BoundedLightDarkModel(const LightDarkOptions& options, int dimension)
      : rules_(options), d_(dimension) {
    initial_alpha_mean_ = AlphaState::Constant(d_ - 1, options.start);
    initial_alpha_covariance_ = AlphaCovariance::Identity(d_ - 1, d_ - 1);
    initial_alpha_covariance_ *= options.start_stddev * options.start_stddev;
    Rng rng(0);
    initial_noise_ = ObservationNoiseCovariance(SampleInitialPi(rng));
  }

  const LightDarkOptions& options() const { return rules_.options(); }
  int pi_dim() const { return 1; }
  int alpha_dim() const { return d_ - 1; }
  int state_dim() const { return d_; }
  absl::Span<const int> angle_state_components() const { return {}; }
  absl::Span<const int> angle_pi_components() const { return {}; }
  int num_actions() const { return 2 * d_ + 1; }
  double discount() const { return options().discount; }
  int observation_dim() const { return d_; }
  int max_steps() const { return options().max_steps; }

  absl::Status CheckObservation(const ObservationVector& observation) const {
    return rules_.CheckObservation(observation);
  }

  PiState SamplePiTransition(const PiState& pi, int action, Rng& rng) const {
    PiState next(1);
    next(0) = rules_.SampleNextX1(pi(0), action, rng);
    return next;
  }
  AlphaTransitionOf<BoundedLightDarkModel> TractableTransition(const PiState&, const PiState&,
                                                               int action) const {
    const int n = d_ - 1;
    AlphaTransitionOf<BoundedLightDarkModel> t;
    t.F = AlphaCovariance::Identity(n, n);
    t.b.resize(n);
    for (int j = 0; j < n; ++j) t.b(j) = LightDarkRules::Move(action, j + 1);
    t.Q = AlphaCovariance::Identity(n, n);
    t.Q *= options().process_stddev * options().process_stddev;
    return t;
  }
  ObservationVector Measure(const PiState& pi, const AlphaState& alpha) const {
    ObservationVector z(d_);
    MeasureInto(pi, alpha, z);
    return z;
  }
  template <typename Derived>
  void MeasureInto(const PiState& pi, const AlphaState& alpha,
                   Eigen::MatrixBase<Derived>& out) const {
    out(0) = pi(0);
    for (int j = 0; j < d_ - 1; ++j) out(j + 1) = alpha(j);
  }
  // R(s^π) = σ(x₁)² I (rb_model.h, HasStateDependentObservationNoise).
  ObservationMatrix ObservationNoiseCovariance(const PiState& pi) const {
    const double sigma = rules_.NoiseStddev(pi(0));
    ObservationMatrix r = ObservationMatrix::Identity(d_, d_);
    r *= sigma * sigma;
    return r;
  }
  // As LightDarkModel<D>'s: R at an initial sampled part of seed 0.
  const ObservationMatrix& observation_noise_covariance() const { return initial_noise_; }
  ObservationVector ObservationResidual(const ObservationVector& a,
                                        const ObservationVector& b) const {
    return a - b;
  }
  template <typename Derived>
  void WrapResidualAngles(Eigen::MatrixBase<Derived>&) const {}

  StepOutcome EvaluateStep(const PiState& pi_next, const AlphaState& alpha_next,
                           int action) const {
    return rules_.Outcome(pi_next.squaredNorm() + alpha_next.squaredNorm(), action);
  }
  int num_terminal_events() const { return 2; }
  double terminal_event_reward(int event) const { return rules_.TerminalEventReward(event); }

  int HeuristicAction(const PiState& pi, const AlphaState& alpha_mean) const {
    return rules_.template RolloutAction<Eigen::Dynamic>(
        Compose(pi, alpha_mean).data(), d_, pi.squaredNorm() + alpha_mean.squaredNorm());
  }
  int GuidedAction(const PiState& pi, const AlphaState& alpha_mean) const {
    return HeuristicAction(pi, alpha_mean);
  }
  double HeuristicValue(const PiState& pi, const AlphaState& alpha) const {
    return rules_.template LeafValue<Eigen::Dynamic>(Compose(pi, alpha).data(), d_);
  }

  PiState SampleInitialPi(Rng& rng) const {
    PiState pi(1);
    pi(0) = rules_.SampleStartX1(rng);
    return pi;
  }
  const AlphaState& initial_alpha_mean() const { return initial_alpha_mean_; }
  const AlphaCovariance& initial_alpha_covariance() const { return initial_alpha_covariance_; }

  State Compose(const PiState& pi, const AlphaState& alpha) const {
    State state(d_);
    state(0) = pi(0);
    for (int j = 0; j < d_ - 1; ++j) state(j + 1) = alpha(j);
    return state;
  }
  PiState PiPart(const State& state) const { return state.head(1); }
  AlphaState AlphaPart(const State& state) const { return state.tail(d_ - 1); }

  State SampleInitialState(Rng& rng) const {
    State state(d_);
    rules_.template SampleStart<Eigen::Dynamic>(d_, rng, state.data());
    return state;
  }
  State SampleTransition(const State& state, int action, Rng& rng) const {
    State next(d_);
    rules_.template SampleTransition<Eigen::Dynamic>(state.data(), d_, action, rng, next.data());
    return next;
  }
  ObservationVector SampleObservation(const State& state, Rng& rng) const {
    ObservationVector z(d_);
    rules_.template SampleObservation<Eigen::Dynamic>(state.data(), d_, rng, z.data());
    return z;
  }
  double ObservationLogLikelihood(const ObservationVector& observation, const State& state) const {
    return rules_.template ObservationLogLikelihood<Eigen::Dynamic>(observation.data(),
                                                                    state.data(), d_);
  }
  void ObservationLogLikelihoods(const ObservationVector& observation, const State* states,
                                 int count, double* log_likelihoods) const {
    for (int i = 0; i < count; ++i) {
      log_likelihoods[i] = ObservationLogLikelihood(observation, states[i]);
    }
  }

 private:
  LightDarkRules rules_;
  int d_;
  AlphaState initial_alpha_mean_;
  AlphaCovariance initial_alpha_covariance_;
  ObservationMatrix initial_noise_;
};

}  // namespace rbplan::testing

#endif  // RBPLAN_TESTS_SUPPORT_LIGHT_DARK_MODEL_DYNAMIC_LIGHT_DARK_MODEL_H_
