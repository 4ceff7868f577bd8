#ifndef RBPLAN_TESTS_SUPPORT_LIGHT_DARK_MODEL_LIGHT_DARK_MODEL_H_
#define RBPLAN_TESTS_SUPPORT_LIGHT_DARK_MODEL_LIGHT_DARK_MODEL_H_

// The compiled-in twin of the example light-dark plug-in
// (examples/light_dark_plugin/light_dark.cc, model "light-dark"), at a
// compile-time dimension D: a model of core/models/rb_model.h with fixed
// sizes (kPiDim = 1, kAlphaDim = D − 1, kStateDim = D), so that what a
// plug-in costs against the same model compiled in can be measured
// (bench/plugin_model.cc, docs/PERFORMANCE.md) and checked to be the same
// model (tests/plugins/light_dark_twin_test.cc).
//
// The robot is at x ∈ R^D and sees o = x + v, v ~ N(0, σ(x₁)² I),
// σ(x₁) = noise_floor + noise_slope · |x₁ − light|. Action 0 declares arrival
// (+goal_reward within goal_radius of the origin, −miss_penalty outside: the
// terminal events 0 "goal" and 1 "miss"); 1 + 2i and 2 + 2i move +1 and −1
// along axis i, with process noise process_stddev per axis. −step_cost per
// step. s^π = x₁ (it sets the noise), s^α = (x₂, …, x_D): F = I, b = the
// move, Q = process_stddev² I.
//
// Every number is computed in the order the plug-in computes it, and the
// full-state views in the order BoundedPluginRbModel
// (core/models/plugin/plugin_rb_model.h) makes them from the plug-in's
// parts: the sampled draw, then one normal per analytic component; h, then
// one normal per observation component. Only what the twin knows at compile
// time is used to make it cheap (F = I, R and Q diagonal, σ itself rather
// than a factorization of σ² I).

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <type_traits>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/math/rng.h"
#include "core/models/rb_model.h"

namespace rbplan::testing {

// The plug-in's parameters (light_dark.cc, Family::Parameters), with its
// defaults; the dimension is the twin's template argument.
struct LightDarkOptions {
  double light = 5.0;
  double noise_floor = 0.05;
  double noise_slope = 0.5;
  double start = 2.0;
  double start_stddev = 1.5;
  double process_stddev = 0.05;
  double goal_radius = 1.0;
  double goal_reward = 100.0;
  double miss_penalty = 100.0;
  double step_cost = 1.0;
  double discount = 0.95;
  int max_steps = 60;

  // The plug-in's parameter values by name for a dimension-`dimension` model
  // of these options (PluginModelFamily::ResolveParameters).
  std::map<std::string, double> PluginParameters(int dimension) const {
    return {{"dimension", dimension},
            {"light", light},
            {"noise_floor", noise_floor},
            {"noise_slope", noise_slope},
            {"start", start},
            {"start_stddev", start_stddev},
            {"process_stddev", process_stddev},
            {"goal_radius", goal_radius},
            {"goal_reward", goal_reward},
            {"miss_penalty", miss_penalty},
            {"step_cost", step_cost},
            {"discount", discount},
            {"max_steps", max_steps}};
  }
};

// The light-dark numbers both twins compute (LightDarkModel<D> below, at a
// compile-time D; BoundedLightDarkModel, dynamic_light_dark_model.h, at a
// run-time d), each in the order the plug-in computes it, over a position
// x[0..d) with x₁ first. `D` is the compile-time dimension or Eigen::Dynamic
// (then the loops run to `d`).
class LightDarkRules {
 public:
  static constexpr int kGoalEvent = 0;
  static constexpr int kMissEvent = 1;
  static constexpr int kMaxDimension = 12;  // the plug-in's bound on d
  static constexpr double kLogTwoPi = 1.8378770664093454835606594728112;

  explicit LightDarkRules(const LightDarkOptions& options) : options_(options) {}
  const LightDarkOptions& options() const { return options_; }

  // The displacement of `action` along axis `axis`.
  static double Move(int action, int axis) {
    if (action == 1 + 2 * axis) return 1.0;
    if (action == 2 + 2 * axis) return -1.0;
    return 0.0;
  }
  // σ(x₁) = noise_floor + noise_slope · |x₁ − light|.
  double NoiseStddev(double x1) const {
    return options_.noise_floor + options_.noise_slope * std::abs(x1 - options_.light);
  }
  // The same reason as the plug-in's.
  absl::Status CheckObservation(const ObservationVector& observation) const {
    for (int i = 0; i < observation.size(); ++i) {
      if (!std::isfinite(observation(i))) {
        return absl::InvalidArgumentError(
            absl::StrCat("observation[", i, "]: must be a finite position"));
      }
    }
    return absl::OkStatus();
  }
  // The step's outcome for `action` landing at squared distance `squared`
  // from the origin.
  StepOutcome Outcome(double squared, int action) const {
    StepOutcome outcome;
    outcome.running_reward = -options_.step_cost;
    if (action == 0) {
      outcome.terminal_event =
          squared <= options_.goal_radius * options_.goal_radius ? kGoalEvent : kMissEvent;
    }
    outcome.terminal = outcome.terminal_event >= 0;
    outcome.reward = outcome.running_reward +
                     (outcome.terminal ? TerminalEventReward(outcome.terminal_event) : 0.0);
    return outcome;
  }
  double TerminalEventReward(int event) const {
    return event == kGoalEvent ? options_.goal_reward : -options_.miss_penalty;
  }
  // The plug-in's RolloutAction: straight home from the estimate x (at
  // squared distance `squared`), the farthest axis first, declaring once
  // within the goal.
  template <int D>
  int RolloutAction(const double* x, int d, double squared) const {
    const int n = D == Eigen::Dynamic ? d : D;
    int axis = 0;
    double farthest = std::abs(x[0]);
    for (int j = 1; j < n; ++j) {
      if (std::abs(x[j]) > farthest) {
        farthest = std::abs(x[j]);
        axis = j;
      }
    }
    if (squared <= options_.goal_radius * options_.goal_radius) return 0;
    return x[axis] > 0 ? 2 + 2 * axis : 1 + 2 * axis;
  }
  // x₁ ~ N(start, start_stddev²): the initial belief's sampled part.
  double SampleStartX1(Rng& rng) const {
    return options_.start + options_.start_stddev * rng.Normal();
  }
  // x₁ after `action`, with its process noise.
  double SampleNextX1(double x1, int action, Rng& rng) const {
    return x1 + Move(action, 0) + options_.process_stddev * rng.Normal();
  }
  // A true initial state: x₁, then x₂, …, x_d from N(start, start_stddev²).
  template <int D>
  void SampleStart(int d, Rng& rng, double* x) const {
    const int n = D == Eigen::Dynamic ? d : D;
    x[0] = SampleStartX1(rng);
    for (int j = 1; j < n; ++j) x[j] = options_.start + options_.start_stddev * rng.Normal();
  }
  // The full-state views in the order BoundedPluginRbModel composes them
  // from the plug-in's parts: the sampled draw, then one normal per analytic
  // component; h, then one normal per observation component.
  template <int D>
  void SampleTransition(const double* x, int d, int action, Rng& rng, double* next) const {
    const int n = D == Eigen::Dynamic ? d : D;
    next[0] = SampleNextX1(x[0], action, rng);
    for (int j = 1; j < n; ++j) next[j] = x[j] + Move(action, j);
    for (int j = 1; j < n; ++j) next[j] += options_.process_stddev * rng.Normal();
  }
  template <int D>
  void SampleObservation(const double* x, int d, Rng& rng, double* z) const {
    const int n = D == Eigen::Dynamic ? d : D;
    const double sigma = NoiseStddev(x[0]);
    for (int i = 0; i < n; ++i) z[i] = x[i] + sigma * rng.Normal();
  }
  // log N(o; x, σ(x₁)² I), summed as the plug-in path sums it (the whitened
  // residual's squared norm, then log σ² per component), over the vector
  // type the plug-in path uses at a run-time d.
  template <int D>
  double ObservationLogLikelihood(const double* o, const double* x, int d) const {
    const int n = D == Eigen::Dynamic ? d : D;
    using Whitened =
        std::conditional_t<D == Eigen::Dynamic, ObservationVector, Eigen::Matrix<double, D, 1>>;
    const double sigma = NoiseStddev(x[0]);
    Whitened whitened(n);
    for (int i = 0; i < n; ++i) whitened(i) = (o[i] - x[i]) / sigma;
    double log_determinant = 0.0;
    const double log_variance = 2.0 * std::log(sigma);
    for (int i = 0; i < n; ++i) log_determinant += log_variance;
    return -0.5 * (whitened.squaredNorm() + log_determinant + n * kLogTwoPi);
  }

  // The plug-in's LeafValue: the return of the rollout policy's path from x
  // without noise, at most max_steps steps of it.
  template <int D>
  double LeafValue(const double* x, int d) const {
    const int n = D == Eigen::Dynamic ? d : D;
    double position[kMaxDimension];
    for (int j = 0; j < n; ++j) position[j] = x[j];
    double value = 0.0;
    double weight = 1.0;
    for (int step = 0; step < options_.max_steps; ++step) {
      double squared = 0.0;
      int axis = 0;
      for (int j = 0; j < n; ++j) {
        squared += position[j] * position[j];
        if (std::abs(position[j]) > std::abs(position[axis])) axis = j;
      }
      value -= weight * options_.step_cost;
      if (squared <= options_.goal_radius * options_.goal_radius) {
        return value + weight * options_.goal_reward;
      }
      position[axis] += position[axis] > 0 ? -1.0 : 1.0;
      weight *= options_.discount;
    }
    return value;
  }

 private:
  LightDarkOptions options_;
};

template <int D>
class LightDarkModel {
 public:
  static_assert(D >= 2 && D <= LightDarkRules::kMaxDimension, "the plug-in's dimensions are 2 to 12");
  static constexpr int kPiDim = 1;
  static constexpr int kAlphaDim = D - 1;
  static constexpr int kStateDim = D;
  static constexpr std::array<int, 0> kAngleStateComponents = {};
  static constexpr std::array<int, 0> kAnglePiComponents = {};
  using PiState = Eigen::Matrix<double, 1, 1>;
  using AlphaState = Eigen::Matrix<double, kAlphaDim, 1>;
  using AlphaCovariance = Eigen::Matrix<double, kAlphaDim, kAlphaDim>;
  using State = Eigen::Matrix<double, D, 1>;

  explicit LightDarkModel(const LightDarkOptions& options) : rules_(options) {
    initial_alpha_mean_.setConstant(options.start);
    initial_alpha_covariance_.setIdentity();
    initial_alpha_covariance_ *= options.start_stddev * options.start_stddev;
    Rng rng(0);
    initial_noise_ = ObservationNoiseCovariance(SampleInitialPi(rng));
  }

  const LightDarkOptions& options() const { return rules_.options(); }
  int num_actions() const { return 2 * D + 1; }
  double discount() const { return options().discount; }
  int observation_dim() const { return D; }
  int max_steps() const { return options().max_steps; }

  absl::Status CheckObservation(const ObservationVector& observation) const {
    return rules_.CheckObservation(observation);
  }

  PiState SamplePiTransition(const PiState& pi, int action, Rng& rng) const {
    PiState next;
    next(0) = rules_.SampleNextX1(pi(0), action, rng);
    return next;
  }
  LinearGaussianTransition<kAlphaDim> TractableTransition(const PiState&, const PiState&,
                                                          int action) const {
    LinearGaussianTransition<kAlphaDim> t;
    t.F.setIdentity();
    for (int j = 0; j < kAlphaDim; ++j) t.b(j) = LightDarkRules::Move(action, j + 1);
    t.Q.setIdentity();
    t.Q *= options().process_stddev * options().process_stddev;
    return t;
  }
  ObservationVector Measure(const PiState& pi, const AlphaState& alpha) const {
    ObservationVector z(D);
    MeasureInto(pi, alpha, z);
    return z;
  }
  template <typename Derived>
  void MeasureInto(const PiState& pi, const AlphaState& alpha,
                   Eigen::MatrixBase<Derived>& out) const {
    out(0) = pi(0);
    for (int j = 0; j < kAlphaDim; ++j) out(j + 1) = alpha(j);
  }
  // R(s^π) = σ(x₁)² I (rb_model.h, HasStateDependentObservationNoise).
  ObservationMatrix ObservationNoiseCovariance(const PiState& pi) const {
    const double sigma = rules_.NoiseStddev(pi(0));
    ObservationMatrix r(D, D);
    r.setIdentity();
    r *= sigma * sigma;
    return r;
  }
  // R at a sampled part drawn from the initial belief with seed 0, as the
  // plug-in's BoundedPluginRbModel answers; the core's paths use
  // ObservationNoiseCovariance(pi) for this model.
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
    const State x = Compose(pi, alpha_mean);
    return rules_.template RolloutAction<D>(x.data(), D,
                                            pi.squaredNorm() + alpha_mean.squaredNorm());
  }
  int GuidedAction(const PiState& pi, const AlphaState& alpha_mean) const {
    return HeuristicAction(pi, alpha_mean);
  }
  double HeuristicValue(const PiState& pi, const AlphaState& alpha) const {
    return rules_.template LeafValue<D>(Compose(pi, alpha).data(), D);
  }

  PiState SampleInitialPi(Rng& rng) const {
    PiState pi;
    pi(0) = rules_.SampleStartX1(rng);
    return pi;
  }
  const AlphaState& initial_alpha_mean() const { return initial_alpha_mean_; }
  const AlphaCovariance& initial_alpha_covariance() const { return initial_alpha_covariance_; }

  static State Compose(const PiState& pi, const AlphaState& alpha) {
    State state;
    state(0) = pi(0);
    state.template tail<kAlphaDim>() = alpha;
    return state;
  }
  static PiState PiPart(const State& state) { return state.template head<1>(); }
  static AlphaState AlphaPart(const State& state) { return state.template tail<kAlphaDim>(); }

  State SampleInitialState(Rng& rng) const {
    State state;
    rules_.template SampleStart<D>(D, rng, state.data());
    return state;
  }
  State SampleTransition(const State& state, int action, Rng& rng) const {
    State next;
    rules_.template SampleTransition<D>(state.data(), D, action, rng, next.data());
    return next;
  }
  ObservationVector SampleObservation(const State& state, Rng& rng) const {
    ObservationVector z(D);
    rules_.template SampleObservation<D>(state.data(), D, rng, z.data());
    return z;
  }
  double ObservationLogLikelihood(const ObservationVector& observation, const State& state) const {
    return rules_.template ObservationLogLikelihood<D>(observation.data(), state.data(), D);
  }
  void ObservationLogLikelihoods(const ObservationVector& observation, const State* states,
                                 int count, double* log_likelihoods) const {
    for (int i = 0; i < count; ++i) {
      log_likelihoods[i] = ObservationLogLikelihood(observation, states[i]);
    }
  }

 private:
  LightDarkRules rules_;
  AlphaState initial_alpha_mean_;
  AlphaCovariance initial_alpha_covariance_;
  ObservationMatrix initial_noise_;
};

}  // namespace rbplan::testing

#endif  // RBPLAN_TESTS_SUPPORT_LIGHT_DARK_MODEL_LIGHT_DARK_MODEL_H_
