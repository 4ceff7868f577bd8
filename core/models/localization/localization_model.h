#ifndef RBPLAN_CORE_MODELS_LOCALIZATION_LOCALIZATION_MODEL_H_
#define RBPLAN_CORE_MODELS_LOCALIZATION_LOCALIZATION_MODEL_H_

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/math/angles.h"
#include "core/math/fast_atan2.h"
#include "core/math/rng.h"
#include "core/models/localization/cost_to_go_field.h"
#include "core/models/rb_model.h"

namespace rbplan {

// One action of the localization problem: forward speed v (m/s) and turn
// rate omega (rad/s), held for one step of length dt.
struct LocalizationAction {
  std::string name;
  double speed = 0.0;
  double turn_rate = 0.0;
};

struct Disc {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0.0;
  bool Contains(const Eigen::Vector2d& point) const {
    return (point - center).squaredNorm() <= radius * radius;
  }
};

// Every number of the canonical scenario (docs/ARCHITECTURE.md, The canonical
// scenario) as a defaulted field.
struct LocalizationOptions {
  double dt = 1.0;
  std::vector<LocalizationAction> actions = DefaultActions();
  std::vector<Eigen::Vector2d> landmarks = DefaultLandmarks();
  double range_noise_variance = 0.25;
  double bearing_noise_variance = 0.01;
  // Multiplicative control noise (w_v, w_ω) ~ N(mean, variance · I), drawn
  // each step.
  Eigen::Vector2d control_noise_mean = Eigen::Vector2d(1.0, 1.0);
  double control_noise_variance = 0.1;
  // Variance added on each position axis of every Kalman predict, so that the
  // covariance stays positive definite when v = 0 (the position noise is rank
  // one otherwise).
  double process_noise_floor = 1e-6;
  Disc goal = {Eigen::Vector2d(0.0, 0.0), 1.0};
  double goal_reward = 100.0;
  // Touching any obstacle disc ends the episode with obstacle_reward. The
  // canonical scenario has one, on the straight line from start to goal.
  std::vector<Disc> obstacles = DefaultObstacles();
  double obstacle_reward = -100.0;
  // Running reward −(sᵀΨs + aᵀΦa): Ψ's diagonal over (ξ, η, θ), Φ's over (v, ω).
  Eigen::Vector3d state_cost = Eigen::Vector3d(0.01, 0.01, 0.0);
  Eigen::Vector2d action_cost = Eigen::Vector2d(0.01, 0.01);
  double discount = 0.95;
  double initial_heading_mean = 0.78539816339744830962;  // π/4
  double initial_heading_stddev = 0.2;
  Eigen::Vector2d initial_position_mean = Eigen::Vector2d(-10.0, -10.0);
  Eigen::Matrix2d initial_position_covariance = Eigen::Matrix2d::Identity();
  int max_steps = 50;
  // Within this distance of an obstacle disc (m) a metre of the guided
  // rollout policy's and the heuristic leaf value's way home costs more, up
  // to 1 + CostToGoField::kClearanceCostFactor at the surface
  // (cost_to_go_field.h). A planning aid, not part of the world.
  double guidance_clearance = 1.0;

  static std::vector<LocalizationAction> DefaultActions();
  static std::vector<Eigen::Vector2d> DefaultLandmarks();
  static std::vector<Disc> DefaultObstacles();

  static constexpr int kMaxObstacles = 64;
  // Two observation values per landmark.
  static constexpr int kMaxLandmarks = 16;
  // A bound on the action set, so that one session cannot make the search's
  // per-node action statistics arbitrarily large.
  static constexpr int kMaxActions = 256;

  // True if `point` lies in any obstacle disc.
  bool InObstacle(const Eigen::Vector2d& point) const;

  // OK, or INVALID_ARGUMENT naming the first field that is out of range.
  absl::Status Validate() const;
};

// The GPS-denied localization POMDP of the paper's Section IV.
// State (ξ, η, θ): s^π = θ (heading, sampled), s^α = (ξ, η) (position,
// Gaussian given the heading history). Observation: (ρ_1, φ_1, …, ρ_J, φ_J),
// range and bearing to each landmark, bearing relative to the heading and
// wrapped to (−π, π].
class LocalizationModel {
 public:
  static constexpr int kPiDim = 1;
  static constexpr int kAlphaDim = 2;
  static constexpr int kStateDim = 3;
  // The state's angles: the heading θ, component 2 of the state and 0 of
  // s^π. The filters carry it unwrapped (θ' = θ + ω dt, continuous, so that
  // their linear moments stay right); only the bearing residuals are wrapped.
  // What the belief reports outside is wrapped, with circular moments
  // (PlanningAgent::Summary, Particles).
  static constexpr std::array<int, 1> kAngleStateComponents = {2};
  static constexpr std::array<int, 1> kAnglePiComponents = {0};
  using PiState = Eigen::Matrix<double, 1, 1>;
  using AlphaState = Eigen::Vector2d;
  using AlphaCovariance = Eigen::Matrix2d;
  using State = Eigen::Vector3d;

  // `cost_to_go`: the field of these options (SolveCostToGo's, shared by
  // the models of one map); null: the model solves its own.
  static absl::StatusOr<LocalizationModel> Create(
      const LocalizationOptions& options, std::shared_ptr<const CostToGoField> cost_to_go = nullptr);
  // The bytes a model of these options holds in its cost-to-go field.
  static int64_t CostToGoBytes(const LocalizationOptions& options);
  // The field a model of these options reads.
  static std::shared_ptr<const CostToGoField> SolveCostToGo(const LocalizationOptions& options);
  // Equal for options whose fields are equal: the field's inputs, bit for
  // bit (the goal, the obstacles, the clearance, the start's box, the
  // margin), after "localization/cost-to-go:".
  static std::string CostToGoKey(const LocalizationOptions& options);

  const LocalizationOptions& options() const { return options_; }
  int num_actions() const { return static_cast<int>(options_.actions.size()); }
  double discount() const { return options_.discount; }
  int observation_dim() const { return 2 * static_cast<int>(options_.landmarks.size()); }
  int max_steps() const { return options_.max_steps; }
  const LocalizationAction& action(int index) const { return options_.actions[index]; }
  // Indices of the observation vector that are angles (wrapped residuals).
  bool IsAngleComponent(int index) const { return index % 2 == 1; }
  // Whether a finite observation of the right length can come from the
  // sensors (docs/API.md): ranges >= −5σ_ρ (the Gaussian range noise reads
  // slightly below 0 near a landmark; further below, no reading of this
  // sensor model); bearings in radians within [−2π, 2π] — both the (−π, π]
  // and the [0, 2π) conventions, which the filter wraps — beyond which a
  // value cannot be a bearing in radians (degrees, or a wrong order).
  // INVALID_ARGUMENT naming observation[i] otherwise.
  absl::Status CheckObservation(const ObservationVector& observation) const;
  static constexpr double kImplausibleNoiseSigmas = 5.0;

  PiState SamplePiTransition(const PiState& pi, int action, Rng& rng) const;
  LinearGaussianTransition<kAlphaDim> TractableTransition(const PiState& pi,
                                                          const PiState& pi_next,
                                                          int action) const;
  ObservationVector Measure(const PiState& pi, const AlphaState& alpha) const;
  const ObservationMatrix& observation_noise_covariance() const { return noise_covariance_; }
  ObservationVector ObservationResidual(const ObservationVector& a,
                                        const ObservationVector& b) const;
  // Measure and ObservationResidual's wrap for vectors of any Eigen type:
  // the RBPF's inner loop uses them at a fixed size (rb_model.h). `out` has
  // observation_dim() entries; for a fixed-size `out` the landmark loop has a
  // compile-time count. The heading is first brought to [−π, π] (without
  // std::remainder), so that each bearing's wrap takes WrapAngle's
  // one-conditional path: the filters carry θ unwrapped, and after a few
  // turns θ − atan2 left (−3π, 3π] and every bearing went through
  // std::remainder (9 % of an RBPF update late in a long drive). The
  // arctangent is the branch-free one: the table-and-branches atan2 it
  // replaced mispredicted often enough to cost 11 % of an RBPF-100 update
  // (51 → 45 µs).
  template <typename Derived>
  void MeasureInto(const PiState& pi, const AlphaState& alpha,
                   Eigen::MatrixBase<Derived>& out) const {
    const double heading = WrapAngleBranchFree(pi(0));
    const int landmarks = static_cast<int>(out.size()) / 2;
    for (int j = 0; j < landmarks; ++j) {
      const double dx = options_.landmarks[j](0) - alpha(0);
      const double dy = options_.landmarks[j](1) - alpha(1);
      out(2 * j) = std::sqrt(dx * dx + dy * dy);
      out(2 * j + 1) = WrapAngle(BranchFreeAtan2(dy, dx) - heading);
    }
  }
  template <typename Derived>
  void WrapResidualAngles(Eigen::MatrixBase<Derived>& residual) const {
    for (int i = 1; i < residual.size(); i += 2) residual(i) = WrapAngle(residual(i));
  }
  StepOutcome EvaluateStep(const PiState& pi_next, const AlphaState& alpha_next,
                           int action) const;
  // Terminal events: 0 = an obstacle (tested first), 1 = the goal.
  static constexpr int kObstacleEvent = 0;
  static constexpr int kGoalEvent = 1;
  int num_terminal_events() const { return 2; }
  double terminal_event_reward(int event) const {
    return event == kObstacleEvent ? options_.obstacle_reward : options_.goal_reward;
  }
  // Obstacle-blind: the one-step greedy move towards the goal.
  int HeuristicAction(const PiState& pi, const AlphaState& alpha_mean) const;
  // Obstacle-aware: the same greedy move along the cost-to-go field's way
  // home (around the obstacles, through a gap when it is worth its price),
  // never into an obstacle when another action avoids it.
  int GuidedAction(const PiState& pi, const AlphaState& alpha_mean) const;
  // The leaf value (Algorithm 2, line 40, leaf_value = heuristic): the
  // discounted return of turning to and driving the cost-to-go field's way
  // home with the noise at its mean; continuous in pi and alpha.
  double HeuristicValue(const PiState& pi, const AlphaState& alpha) const;
  const CostToGoField& cost_to_go() const { return *cost_to_go_; }

  PiState SampleInitialPi(Rng& rng) const;
  const AlphaState& initial_alpha_mean() const { return options_.initial_position_mean; }
  const AlphaCovariance& initial_alpha_covariance() const {
    return options_.initial_position_covariance;
  }
  State SampleInitialState(Rng& rng) const;

  static State Compose(const PiState& pi, const AlphaState& alpha) {
    return State(alpha(0), alpha(1), pi(0));
  }
  static PiState PiPart(const State& state) { return PiState(state(2)); }
  static AlphaState AlphaPart(const State& state) { return state.head<2>(); }

  State SampleTransition(const State& state, int action, Rng& rng) const;
  ObservationVector SampleObservation(const State& state, Rng& rng) const;
  double ObservationLogLikelihood(const ObservationVector& observation,
                                  const State& state) const;
  // ObservationLogLikelihood of states[0..count) into log_likelihoods,
  // vectorized over the states (the SIR filter's step), same numbers.
  void ObservationLogLikelihoods(const ObservationVector& observation, const State* states,
                                 int count, double* log_likelihoods) const;

  // The paper's "theoretical upper bound" from a known start state: the agent
  // turns to face the goal at no cost, then drives straight at full forward
  // speed with the noise at its mean, ignoring the obstacle (docs/ARCHITECTURE.md,
  // The canonical scenario).
  double TheoreticalUpperBound(const State& start) const;

 private:
  LocalizationModel(const LocalizationOptions& options,
                    std::shared_ptr<const CostToGoField> cost_to_go);

  LocalizationOptions options_;
  ObservationMatrix noise_covariance_;
  Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxObservationDim, 1>
      inverse_noise_variance_;
  double observation_log_normalizer_ = 0.0;
  double control_noise_stddev_ = 0.0;
  // GuidedAction's and HeuristicValue's cost to the goal around the
  // obstacles, solved once and shared by the copies of the model (immutable).
  std::shared_ptr<const CostToGoField> cost_to_go_;
};

}  // namespace rbplan

#endif  // RBPLAN_CORE_MODELS_LOCALIZATION_LOCALIZATION_MODEL_H_
