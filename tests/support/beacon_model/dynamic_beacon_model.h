#ifndef RBPLAN_TESTS_SUPPORT_BEACON_MODEL_DYNAMIC_BEACON_MODEL_H_
#define RBPLAN_TESTS_SUPPORT_BEACON_MODEL_DYNAMIC_BEACON_MODEL_H_

// The run-time-sized twin of BeaconModel (beacon_model.h): the same robot on
// a line at x (s^π), but kPiDim, kAlphaDim and kStateDim are Eigen::Dynamic
// (core/models/rb_model.h), the sizes known only when the model is built, as
// a plug-in model's are (issue 27). The analytic part is k static beacons
// b_0..b_{k−1} (k = `beacons`, at most kMaxAlphaDim), each read as an offset
// z_j = b_j − x + v_j, v_j ~ N(0, r) independent. Beacon 0 is BeaconModel's
// beacon: the reward, the end of the episode and the rollout policies look at
// it only; beacon j's prior mean is beacon_mean + j · spacing.
//
// With k = 1 every number — the draws from the generator in their order, the
// transition, h, R, the rewards, the likelihoods — is BeaconModel's, so that
// the filters and planners must give BeaconModel's results on it
// (tests/core/dynamic_model_test.cc). Since the beacons are independent and
// h is linear, with no control noise (every particle at the same x) each
// beacon's column of the RBPF's analytic part is exactly a one-dimensional
// Kalman filter, for any k: the closed-form reference of the k-dimensional
// tests.
//
// LightBeaconModel adds observation noise that depends on the sampled part,
// R(x) = r (1 + growth (x − light)²) I (light-dark: the readings are sharp
// near the light and blur away from it).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/types/span.h"
#include "core/math/rng.h"
#include "core/models/rb_model.h"
#include "tests/support/beacon_model/beacon_model.h"

namespace rbplan::testing {

struct DynamicBeaconOptions {
  BeaconOptions beacon;  // BeaconModel's numbers (beacon 0's prior, r, the motion, rewards)
  int beacons = 1;       // k, the dimension of s^α, in [1, kMaxAlphaDim]
  double spacing = 1.5;  // prior mean of b_j: beacon_mean + j · spacing
};

//
// The capacities are template arguments (BoundedBeaconModel<MaxPi, MaxAlpha>),
// as a plug-in model's would be: instantiated at a few capacities, the
// smallest that fits chosen when the model is built, so that a particle's
// storage and copies are proportional to what it uses (docs/PERFORMANCE.md,
// Run-time model sizes). DynamicBeaconModel is the roomy instantiation
// (s^π has room for more than the one coordinate it uses, so that the
// bounded types are exercised with a capacity above their size).
template <int MaxPi, int MaxAlpha>
class BoundedBeaconModel {
 public:
  static constexpr int kPiDim = Eigen::Dynamic;
  static constexpr int kAlphaDim = Eigen::Dynamic;
  static constexpr int kStateDim = Eigen::Dynamic;
  static constexpr int kMaxPiDim = MaxPi;
  static constexpr int kMaxAlphaDim = MaxAlpha;
  static constexpr int kMaxStateDim = kMaxPiDim + kMaxAlphaDim;
  using PiState = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxPiDim, 1>;
  using AlphaState = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxAlphaDim, 1>;
  using AlphaCovariance = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor,
                                        kMaxAlphaDim, kMaxAlphaDim>;
  using State = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxStateDim, 1>;
  static constexpr int kReachedEvent = 0;

  // `options` must be valid (Validate).
  explicit BoundedBeaconModel(const DynamicBeaconOptions& options)
      : options_(options), beacon_(options.beacon), k_(options.beacons) {
    noise_covariance_ = ObservationMatrix::Identity(k_, k_) * options.beacon.offset_noise_variance;
    initial_alpha_mean_.resize(k_);
    for (int j = 0; j < k_; ++j) initial_alpha_mean_(j) = options.beacon.beacon_mean + j * options.spacing;
    initial_alpha_covariance_ =
        AlphaCovariance::Identity(k_, k_) * options.beacon.beacon_variance;
  }

  static absl::Status Validate(const DynamicBeaconOptions& options) {
    if (options.beacons < 1 || options.beacons > kMaxAlphaDim) {
      return absl::InvalidArgumentError(absl::StrCat("scenario.beacons: must be in [1, ",
                                                     kMaxAlphaDim, "], got ", options.beacons));
    }
    if (!std::isfinite(options.spacing)) {
      return absl::InvalidArgumentError("scenario.spacing: must be finite");
    }
    return options.beacon.Validate();
  }

  int pi_dim() const { return 1; }
  int alpha_dim() const { return k_; }
  int state_dim() const { return 1 + k_; }
  absl::Span<const int> angle_state_components() const { return {}; }
  absl::Span<const int> angle_pi_components() const { return {}; }

  const DynamicBeaconOptions& options() const { return options_; }
  int num_actions() const { return 3; }
  double discount() const { return options_.beacon.discount; }
  int observation_dim() const { return k_; }
  int max_steps() const { return options_.beacon.max_steps; }
  double Move(int action) const { return (action - 1) * options_.beacon.step; }

  absl::Status CheckObservation(const ObservationVector& observation) const {
    for (int j = 0; j < observation.size(); ++j) {
      if (std::abs(observation(j)) > 1e6) {
        return absl::InvalidArgumentError(absl::StrCat(
            "observation[", j, "]: an offset beyond 1e6 is no reading of this sensor, got ",
            observation(j)));
      }
    }
    return absl::OkStatus();
  }

  // What concerns x and beacon 0 only is BeaconModel's own code (`beacon_`),
  // so that the numbers are its numbers by construction.
  PiState SamplePiTransition(const PiState& pi, int action, Rng& rng) const {
    return Pi(beacon_.SamplePiTransition(BeaconModel::PiState(pi(0)), action, rng)(0));
  }
  // The beacons do not move: F = I, b = 0, Q = 0.
  AlphaTransitionOf<BoundedBeaconModel> TractableTransition(const PiState&, const PiState&,
                                                            int) const {
    return {AlphaCovariance::Identity(k_, k_), AlphaState::Zero(k_),
            AlphaCovariance::Zero(k_, k_)};
  }
  ObservationVector Measure(const PiState& pi, const AlphaState& alpha) const {
    ObservationVector z(k_);
    MeasureInto(pi, alpha, z);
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
    for (int j = 0; j < k_; ++j) out(j) = alpha(j) - pi(0);
  }
  template <typename Derived>
  void WrapResidualAngles(Eigen::MatrixBase<Derived>&) const {}

  StepOutcome EvaluateStep(const PiState& pi_next, const AlphaState& alpha_next,
                           int action) const {
    return beacon_.EvaluateStep(BeaconModel::PiState(pi_next(0)),
                                BeaconModel::AlphaState(alpha_next(0)), action);
  }
  int num_terminal_events() const { return beacon_.num_terminal_events(); }
  double terminal_event_reward(int event) const { return beacon_.terminal_event_reward(event); }

  int HeuristicAction(const PiState& pi, const AlphaState& alpha_mean) const {
    return beacon_.HeuristicAction(BeaconModel::PiState(pi(0)),
                                   BeaconModel::AlphaState(alpha_mean(0)));
  }
  int GuidedAction(const PiState& pi, const AlphaState& alpha_mean) const {
    return beacon_.GuidedAction(BeaconModel::PiState(pi(0)),
                                BeaconModel::AlphaState(alpha_mean(0)));
  }
  double HeuristicValue(const PiState& pi, const AlphaState& alpha) const {
    return beacon_.HeuristicValue(BeaconModel::PiState(pi(0)), BeaconModel::AlphaState(alpha(0)));
  }

  PiState SampleInitialPi(Rng& rng) const { return Pi(beacon_.SampleInitialPi(rng)(0)); }
  const AlphaState& initial_alpha_mean() const { return initial_alpha_mean_; }
  const AlphaCovariance& initial_alpha_covariance() const { return initial_alpha_covariance_; }

  // State order (x, b_0, ..., b_{k−1}). Members: the layout depends on k.
  State Compose(const PiState& pi, const AlphaState& alpha) const {
    State state(1 + k_);
    state(0) = pi(0);
    state.tail(k_) = alpha;
    return state;
  }
  PiState PiPart(const State& state) const { return Pi(state(0)); }
  AlphaState AlphaPart(const State& state) const { return state.tail(k_); }

  State SampleInitialState(Rng& rng) const {
    const PiState pi = SampleInitialPi(rng);
    State state(1 + k_);
    state(0) = pi(0);
    const double stddev = std::sqrt(options_.beacon.beacon_variance);
    for (int j = 0; j < k_; ++j) state(1 + j) = initial_alpha_mean_(j) + stddev * rng.Normal();
    return state;
  }
  State SampleTransition(const State& state, int action, Rng& rng) const {
    return Compose(SamplePiTransition(PiPart(state), action, rng), AlphaPart(state));
  }
  ObservationVector SampleObservation(const State& state, Rng& rng) const {
    return SampleObservationWith(state, options_.beacon.offset_noise_variance, rng);
  }
  double ObservationLogLikelihood(const ObservationVector& observation, const State& state) const {
    return LogLikelihoodWith(observation, state, options_.beacon.offset_noise_variance);
  }
  void ObservationLogLikelihoods(const ObservationVector& observation, const State* states,
                                 int count, double* log_likelihoods) const {
    for (int i = 0; i < count; ++i)
      log_likelihoods[i] = ObservationLogLikelihood(observation, states[i]);
  }

 protected:
  // s^π = (x). (PiState(x) would be a vector of x coefficients.)
  static PiState Pi(double x) {
    PiState pi(1);
    pi(0) = x;
    return pi;
  }
  // z = h(s) + v, v ~ N(0, r I), the noise drawn in component order.
  ObservationVector SampleObservationWith(const State& state, double r, Rng& rng) const {
    ObservationVector z = Measure(PiPart(state), AlphaPart(state));
    for (int j = 0; j < k_; ++j) z(j) += std::sqrt(r) * rng.Normal();
    return z;
  }
  // Σ_j log N(z_j; b_j − x, r), BeaconModel's formula per component.
  double LogLikelihoodWith(const ObservationVector& observation, const State& state,
                           double r) const {
    double total = 0.0;
    for (int j = 0; j < k_; ++j) {
      const double e = observation(j) - (state(1 + j) - state(0));
      total += -0.5 * (e * e / r + std::log(2.0 * M_PI * r));
    }
    return total;
  }

 private:
  DynamicBeaconOptions options_;
  BeaconModel beacon_;
  int k_;
  ObservationMatrix noise_covariance_;
  AlphaState initial_alpha_mean_;
  AlphaCovariance initial_alpha_covariance_;
};

using DynamicBeaconModel = BoundedBeaconModel<4, 12>;

// DynamicBeaconModel with R(x) = r (1 + growth (x − light)²) I: the model
// declares ObservationNoiseCovariance(pi) (rb_model.h), and its full-state
// likelihood and observations use the same R(x).
class LightBeaconModel : public DynamicBeaconModel {
 public:
  LightBeaconModel(const DynamicBeaconOptions& options, double light, double growth)
      : DynamicBeaconModel(options), light_(light), growth_(growth) {}

  double NoiseVarianceAt(double x) const {
    return options().beacon.offset_noise_variance * (1.0 + growth_ * (x - light_) * (x - light_));
  }
  ObservationMatrix ObservationNoiseCovariance(const PiState& pi) const {
    return ObservationMatrix::Identity(alpha_dim(), alpha_dim()) * NoiseVarianceAt(pi(0));
  }
  ObservationVector SampleObservation(const State& state, Rng& rng) const {
    return SampleObservationWith(state, NoiseVarianceAt(state(0)), rng);
  }
  double ObservationLogLikelihood(const ObservationVector& observation, const State& state) const {
    return LogLikelihoodWith(observation, state, NoiseVarianceAt(state(0)));
  }
  void ObservationLogLikelihoods(const ObservationVector& observation, const State* states,
                                 int count, double* log_likelihoods) const {
    for (int i = 0; i < count; ++i)
      log_likelihoods[i] = ObservationLogLikelihood(observation, states[i]);
  }

 private:
  double light_;
  double growth_;
};

// BeaconModel's numbers with a spread start and control noise, so that
// particles differ and filters resample; a beacon this far (30) is never
// reached in a drive of the benchmarks' length.
inline BeaconOptions NoisyBeaconOptions(double beacon_mean = 30.0) {
  BeaconOptions options;
  options.start_stddev = 0.5;
  options.control_noise_stddev = 0.3;
  options.beacon_mean = beacon_mean;
  return options;
}

inline DynamicBeaconOptions DynamicBeaconOptionsOf(const BeaconOptions& beacon, int beacons) {
  DynamicBeaconOptions options;
  options.beacon = beacon;
  options.beacons = beacons;
  return options;
}

}  // namespace rbplan::testing

#endif  // RBPLAN_TESTS_SUPPORT_BEACON_MODEL_DYNAMIC_BEACON_MODEL_H_
