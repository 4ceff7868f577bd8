#ifndef RBPLAN_TESTS_SUPPORT_BEACON_MODEL_BEACON_MODEL_H_
#define RBPLAN_TESTS_SUPPORT_BEACON_MODEL_BEACON_MODEL_H_

// A test-only second model, plugged in through the model seam of every layer
// (docs/ARCHITECTURE.md, Adding a model) without touching the localization
// model's files: a robot on a line at x (the sampled part s^π) looks for a
// static beacon at b (the analytic part s^α, Gaussian), and reads the offset
// z = b − x + v, v ~ N(0, r). Actions move it by −step, 0 or +step with
// Gaussian control noise; reaching within `radius` of the beacon ends the
// episode with a reward. The measurement is linear, so with no control noise
// (every particle at the same x) the RBPF's analytic part is exactly a
// one-dimensional Kalman filter: the test's closed-form reference.

#include <Eigen/Core>
#include <array>
#include <cmath>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "core/math/rng.h"
#include "core/models/rb_model.h"

namespace rbplan::testing {

struct BeaconOptions {
  double start = 0.0;         // x at the start
  double start_stddev = 0.0;  // of x at the start
  double beacon_mean = 4.0;   // prior of b
  double beacon_variance = 4.0;
  double offset_noise_variance = 0.25;  // r
  double step = 1.0;
  double control_noise_stddev = 0.0;
  double radius = 0.5;
  double goal_reward = 10.0;
  double step_cost = 0.1;
  double discount = 0.95;
  int max_steps = 20;

  absl::Status Validate() const {
    const auto finite = [](double v) { return std::isfinite(v); };
    if (!finite(start) || !finite(beacon_mean)) {
      return absl::InvalidArgumentError("scenario.start: must be finite");
    }
    if (!(beacon_variance > 0.0) || !finite(beacon_variance)) {
      return absl::InvalidArgumentError(
          absl::StrCat("scenario.beacon_variance: must be > 0, got ", beacon_variance));
    }
    if (!(offset_noise_variance > 0.0) || !finite(offset_noise_variance)) {
      return absl::InvalidArgumentError(
          absl::StrCat("scenario.offset_noise_variance: must be > 0, got ", offset_noise_variance));
    }
    if (!(start_stddev >= 0.0) || !(control_noise_stddev >= 0.0) || !(radius > 0.0) ||
        !(step > 0.0)) {
      return absl::InvalidArgumentError(
          "scenario.step: step and radius must be > 0, the deviations >= 0");
    }
    if (!(discount > 0.0 && discount <= 1.0)) {
      return absl::InvalidArgumentError(
          absl::StrCat("scenario.discount: must be in (0, 1], got ", discount));
    }
    if (max_steps < 1) {
      return absl::InvalidArgumentError(
          absl::StrCat("scenario.max_steps: must be >= 1, got ", max_steps));
    }
    return absl::OkStatus();
  }
};

class BeaconModel {
 public:
  static constexpr int kPiDim = 1;
  static constexpr int kAlphaDim = 1;
  static constexpr int kStateDim = 2;
  // State order (x, b): no angles.
  static constexpr std::array<int, 0> kAngleStateComponents = {};
  static constexpr std::array<int, 0> kAnglePiComponents = {};
  using PiState = Eigen::Matrix<double, 1, 1>;
  using AlphaState = Eigen::Matrix<double, 1, 1>;
  using AlphaCovariance = Eigen::Matrix<double, 1, 1>;
  using State = Eigen::Vector2d;
  static constexpr int kReachedEvent = 0;

  explicit BeaconModel(const BeaconOptions& options) : options_(options) {
    noise_covariance_ = ObservationMatrix::Constant(1, 1, options.offset_noise_variance);
    initial_alpha_mean_(0) = options.beacon_mean;
    initial_alpha_covariance_(0, 0) = options.beacon_variance;
  }

  const BeaconOptions& options() const { return options_; }
  int num_actions() const { return 3; }
  double discount() const { return options_.discount; }
  int observation_dim() const { return 1; }
  int max_steps() const { return options_.max_steps; }
  // Where action `a` moves the robot, before noise.
  double Move(int action) const { return (action - 1) * options_.step; }

  absl::Status CheckObservation(const ObservationVector& observation) const {
    if (std::abs(observation(0)) > 1e6) {
      return absl::InvalidArgumentError(
          absl::StrCat("observation[0]: an offset beyond 1e6 is no reading of this sensor, got ",
                       observation(0)));
    }
    return absl::OkStatus();
  }

  PiState SamplePiTransition(const PiState& pi, int action, Rng& rng) const {
    PiState next = pi;
    next(0) += Move(action);
    if (options_.control_noise_stddev > 0.0)
      next(0) += options_.control_noise_stddev * rng.Normal();
    return next;
  }
  // The beacon does not move: F = 1, b = 0, Q = 0.
  LinearGaussianTransition<kAlphaDim> TractableTransition(const PiState&, const PiState&,
                                                          int) const {
    return {AlphaCovariance::Identity(), AlphaState::Zero(), AlphaCovariance::Zero()};
  }
  ObservationVector Measure(const PiState& pi, const AlphaState& alpha) const {
    ObservationVector z(1);
    z(0) = alpha(0) - pi(0);
    return z;
  }
  const ObservationMatrix& observation_noise_covariance() const { return noise_covariance_; }
  ObservationVector ObservationResidual(const ObservationVector& a,
                                        const ObservationVector& b) const {
    return a - b;
  }
  template <typename Derived>
  void MeasureInto(const PiState& pi, const AlphaState& alpha,
                   Eigen::MatrixBase<Derived>& out) const {
    out(0) = alpha(0) - pi(0);
  }
  template <typename Derived>
  void WrapResidualAngles(Eigen::MatrixBase<Derived>&) const {}

  StepOutcome EvaluateStep(const PiState& pi_next, const AlphaState& alpha_next, int) const {
    StepOutcome outcome;
    outcome.running_reward = -options_.step_cost;
    outcome.reward = outcome.running_reward;
    if (std::abs(alpha_next(0) - pi_next(0)) <= options_.radius) {
      outcome.terminal = true;
      outcome.terminal_event = kReachedEvent;
      outcome.reward += options_.goal_reward;
    }
    return outcome;
  }
  int num_terminal_events() const { return 1; }
  double terminal_event_reward(int) const { return options_.goal_reward; }

  int HeuristicAction(const PiState& pi, const AlphaState& alpha_mean) const {
    const double offset = alpha_mean(0) - pi(0);
    if (std::abs(offset) <= options_.radius) return 1;
    return offset > 0.0 ? 2 : 0;
  }
  int GuidedAction(const PiState& pi, const AlphaState& alpha_mean) const {
    return HeuristicAction(pi, alpha_mean);
  }
  // Steps straight to the beacon, each costing step_cost, then the reward.
  double HeuristicValue(const PiState& pi, const AlphaState& alpha) const {
    const double gap = std::max(0.0, std::abs(alpha(0) - pi(0)) - options_.radius);
    const int steps = static_cast<int>(std::ceil(gap / options_.step));
    double value = 0.0, weight = 1.0;
    for (int k = 0; k < steps; ++k, weight *= options_.discount)
      value -= options_.step_cost * weight;
    return value + weight * options_.goal_reward;
  }

  PiState SampleInitialPi(Rng& rng) const {
    PiState pi;
    pi(0) =
        options_.start + (options_.start_stddev > 0.0 ? options_.start_stddev * rng.Normal() : 0.0);
    return pi;
  }
  const AlphaState& initial_alpha_mean() const { return initial_alpha_mean_; }
  const AlphaCovariance& initial_alpha_covariance() const { return initial_alpha_covariance_; }

  static State Compose(const PiState& pi, const AlphaState& alpha) {
    return State(pi(0), alpha(0));
  }
  static PiState PiPart(const State& state) { return PiState(state(0)); }
  static AlphaState AlphaPart(const State& state) { return AlphaState(state(1)); }

  State SampleInitialState(Rng& rng) const {
    const PiState pi = SampleInitialPi(rng);
    const double b = options_.beacon_mean + std::sqrt(options_.beacon_variance) * rng.Normal();
    return State(pi(0), b);
  }
  State SampleTransition(const State& state, int action, Rng& rng) const {
    return Compose(SamplePiTransition(PiPart(state), action, rng), AlphaPart(state));
  }
  ObservationVector SampleObservation(const State& state, Rng& rng) const {
    ObservationVector z = Measure(PiPart(state), AlphaPart(state));
    z(0) += std::sqrt(options_.offset_noise_variance) * rng.Normal();
    return z;
  }
  double ObservationLogLikelihood(const ObservationVector& observation, const State& state) const {
    const double r = options_.offset_noise_variance;
    const double e = observation(0) - (state(1) - state(0));
    return -0.5 * (e * e / r + std::log(2.0 * M_PI * r));
  }
  void ObservationLogLikelihoods(const ObservationVector& observation, const State* states,
                                 int count, double* log_likelihoods) const {
    for (int i = 0; i < count; ++i)
      log_likelihoods[i] = ObservationLogLikelihood(observation, states[i]);
  }

 private:
  BeaconOptions options_;
  ObservationMatrix noise_covariance_;
  AlphaState initial_alpha_mean_;
  AlphaCovariance initial_alpha_covariance_;
};

}  // namespace rbplan::testing

#endif  // RBPLAN_TESTS_SUPPORT_BEACON_MODEL_BEACON_MODEL_H_
