#include "core/models/localization/localization_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/math/angles.h"
#include "core/math/fast_atan2.h"
#include "core/math/gaussian.h"

namespace rbplan {
namespace {

bool IsFinite(const Eigen::Ref<const Eigen::MatrixXd>& m) { return m.allFinite(); }

absl::Status Invalid(const std::string& field, const std::string& reason) {
  return absl::InvalidArgumentError(absl::StrCat("scenario.", field, ": ", reason));
}

}  // namespace

std::vector<LocalizationAction> LocalizationOptions::DefaultActions() {
  return {{"forward", 1.0, 0.0},        {"backward", -1.0, 0.0},
          {"left", 0.0, kPi / 4.0},     {"right", 0.0, -kPi / 4.0},
          {"forward-left", 1.0, kPi / 8.0}, {"forward-right", 1.0, -kPi / 8.0}};
}

std::vector<Disc> LocalizationOptions::DefaultObstacles() {
  return {Disc{Eigen::Vector2d(-5.0, -5.0), 2.0}};
}

bool LocalizationOptions::InObstacle(const Eigen::Vector2d& point) const {
  for (const Disc& obstacle : obstacles) {
    if (obstacle.Contains(point)) return true;
  }
  return false;
}

std::vector<Eigen::Vector2d> LocalizationOptions::DefaultLandmarks() {
  return {Eigen::Vector2d(-10.0, 0.0), Eigen::Vector2d(0.0, -10.0), Eigen::Vector2d(5.0, 5.0),
          Eigen::Vector2d(-5.0, 5.0)};
}

absl::Status LocalizationOptions::Validate() const {
  if (!(dt > 0.0) || !std::isfinite(dt)) return Invalid("dt", "must be a finite number > 0");
  if (actions.empty()) return Invalid("actions", "at least one action is required");
  if (actions.size() > static_cast<size_t>(kMaxActions)) {
    return Invalid("actions", absl::StrCat("at most ", kMaxActions, " actions are supported, got ",
                                           actions.size()));
  }
  for (size_t i = 0; i < actions.size(); ++i) {
    if (!std::isfinite(actions[i].speed) || !std::isfinite(actions[i].turn_rate)) {
      return Invalid(absl::StrCat("actions[", i, "]"), "speed and turn rate must be finite");
    }
  }
  if (landmarks.empty()) return Invalid("landmarks", "at least one landmark is required");
  if (static_cast<int>(landmarks.size()) > kMaxLandmarks) {
    return Invalid("landmarks", absl::StrCat("at most ", kMaxLandmarks,
                                             " landmarks are supported"));
  }
  for (size_t i = 0; i < landmarks.size(); ++i) {
    if (!landmarks[i].allFinite()) {
      return Invalid(absl::StrCat("landmarks[", i, "]"), "coordinates must be finite");
    }
  }
  if (!(range_noise_variance > 0.0) || !std::isfinite(range_noise_variance)) {
    return Invalid("range_noise_variance", "must be a finite number > 0");
  }
  if (!(bearing_noise_variance > 0.0) || !std::isfinite(bearing_noise_variance)) {
    return Invalid("bearing_noise_variance", "must be a finite number > 0");
  }
  if (!IsFinite(control_noise_mean)) return Invalid("control_noise_mean", "must be finite");
  if (!(control_noise_variance >= 0.0) || !std::isfinite(control_noise_variance)) {
    return Invalid("control_noise_variance", "must be a finite number >= 0");
  }
  // 0 is allowed: the predict P' = P + Q then adds a rank-one Q (none when
  // v = 0), and P stays positive definite because the initial covariance is
  // (checked below) and every update keeps it so (R > 0).
  if (!(process_noise_floor >= 0.0) || !std::isfinite(process_noise_floor)) {
    return Invalid("process_noise_floor", "must be a finite number >= 0");
  }
  if (!IsFinite(goal.center) || !(goal.radius >= 0.0) || !std::isfinite(goal.radius)) {
    return Invalid("goal", "center must be finite and radius a finite number >= 0");
  }
  if (obstacles.size() > static_cast<size_t>(kMaxObstacles)) {
    return Invalid("obstacles", absl::StrCat("at most ", kMaxObstacles, " obstacles are supported, got ",
                                             obstacles.size()));
  }
  for (size_t i = 0; i < obstacles.size(); ++i) {
    if (!IsFinite(obstacles[i].center) || !(obstacles[i].radius >= 0.0) ||
        !std::isfinite(obstacles[i].radius)) {
      return Invalid(absl::StrCat("obstacles[", i, "]"),
                     "center must be finite and radius a finite number >= 0");
    }
  }
  if (!(guidance_clearance >= 0.0) || !std::isfinite(guidance_clearance)) {
    return Invalid("guidance_clearance", "must be a finite number >= 0");
  }
  if (!std::isfinite(goal_reward)) return Invalid("goal_reward", "must be finite");
  if (!std::isfinite(obstacle_reward)) return Invalid("obstacle_reward", "must be finite");
  if (!IsFinite(state_cost) || (state_cost.array() < 0.0).any()) {
    return Invalid("state_cost", "must be finite and >= 0");
  }
  if (!IsFinite(action_cost) || (action_cost.array() < 0.0).any()) {
    return Invalid("action_cost", "must be finite and >= 0");
  }
  if (!(discount > 0.0 && discount <= 1.0)) return Invalid("discount", "must be in (0, 1]");
  if (!std::isfinite(initial_heading_mean)) {
    return Invalid("initial_heading_mean", "must be finite");
  }
  if (!(initial_heading_stddev >= 0.0) || !std::isfinite(initial_heading_stddev)) {
    return Invalid("initial_heading_stddev", "must be a finite number >= 0");
  }
  if (!IsFinite(initial_position_mean)) {
    return Invalid("initial_position_mean", "must be finite");
  }
  if (!IsFinite(initial_position_covariance) ||
      (initial_position_covariance - initial_position_covariance.transpose()).norm() > 1e-9 *
          (1.0 + initial_position_covariance.norm()) ||
      Eigen::LLT<Eigen::Matrix2d>(initial_position_covariance).info() != Eigen::Success) {
    return Invalid("initial_position_covariance", "must be symmetric positive definite");
  }
  if (max_steps <= 0) return Invalid("max_steps", "must be > 0");
  return absl::OkStatus();
}

absl::StatusOr<LocalizationModel> LocalizationModel::Create(
    const LocalizationOptions& options, std::shared_ptr<const CostToGoField> cost_to_go) {
  if (absl::Status status = options.Validate(); !status.ok()) return status;
  if (cost_to_go == nullptr) cost_to_go = SolveCostToGo(options);
  return LocalizationModel(options, std::move(cost_to_go));
}

namespace {

// The heuristic leaf value's way home (cost_to_go_field.h): the field covers
// the start's 3σ box, the goal and the obstacles, 5 m beyond.
std::tuple<FieldDisc, std::vector<FieldDisc>, double, std::vector<Eigen::Vector2d>, double>
CostToGoInputs(const LocalizationOptions& options) {
  std::vector<FieldDisc> obstacles;
  for (const Disc& obstacle : options.obstacles) obstacles.push_back({obstacle.center, obstacle.radius});
  const double start_reach = 3.0 * std::sqrt(options.initial_position_covariance.trace());
  const Eigen::Vector2d start = options.initial_position_mean;
  constexpr double kFieldMargin = 5.0;
  return {FieldDisc{options.goal.center, options.goal.radius}, std::move(obstacles),
          options.guidance_clearance,
          std::vector<Eigen::Vector2d>{start - Eigen::Vector2d::Constant(start_reach),
                                       start + Eigen::Vector2d::Constant(start_reach)},
          kFieldMargin};
}

}  // namespace

int64_t LocalizationModel::CostToGoBytes(const LocalizationOptions& options) {
  return std::apply(CostToGoField::Bytes, CostToGoInputs(options));
}

std::shared_ptr<const CostToGoField> LocalizationModel::SolveCostToGo(
    const LocalizationOptions& options) {
  return std::apply(CostToGoField::Build, CostToGoInputs(options));
}

std::string LocalizationModel::CostToGoKey(const LocalizationOptions& options) {
  const auto [goal, obstacles, clearance, must_cover, margin] = CostToGoInputs(options);
  std::string key = "localization/cost-to-go:";
  // The doubles' bytes: equal keys only for inputs equal bit for bit, which
  // give the same field (Build is deterministic).
  const auto append = [&key](double value) {
    key.append(reinterpret_cast<const char*>(&value), sizeof value);
  };
  append(goal.center.x());
  append(goal.center.y());
  append(goal.radius);
  append(clearance);
  append(margin);
  for (const Eigen::Vector2d& point : must_cover) {
    append(point.x());
    append(point.y());
  }
  // The obstacles last, counted, so that no two lists run into each other.
  append(static_cast<double>(obstacles.size()));
  for (const FieldDisc& obstacle : obstacles) {
    append(obstacle.center.x());
    append(obstacle.center.y());
    append(obstacle.radius);
  }
  return key;
}

LocalizationModel::LocalizationModel(const LocalizationOptions& options,
                                     std::shared_ptr<const CostToGoField> cost_to_go)
    : options_(options),
      control_noise_stddev_(std::sqrt(options.control_noise_variance)),
      cost_to_go_(std::move(cost_to_go)) {
  const int m = observation_dim();
  noise_covariance_ = ObservationMatrix::Zero(m, m);
  inverse_noise_variance_.resize(m);
  double log_det = 0.0;
  for (int i = 0; i < m; ++i) {
    const double variance =
        IsAngleComponent(i) ? options_.bearing_noise_variance : options_.range_noise_variance;
    noise_covariance_(i, i) = variance;
    inverse_noise_variance_(i) = 1.0 / variance;
    log_det += std::log(variance);
  }
  observation_log_normalizer_ = -0.5 * (log_det + m * kLog2Pi);
}

LocalizationModel::PiState LocalizationModel::SamplePiTransition(const PiState& pi, int action,
                                                                 Rng& rng) const {
  const double w_omega =
      options_.control_noise_mean(1) + control_noise_stddev_ * rng.Normal();
  return PiState(pi(0) + options_.dt * options_.actions[action].turn_rate * w_omega);
}

// Given θ, ξ' = ξ + dt·v·w_v·cos θ and η' = η + dt·v·w_v·sin θ are linear in
// (ξ, η) with one scalar noise w_v: b = dt·v·E[w_v]·c and Q = dt²v²·Var[w_v]·ccᵀ,
// c = (cos θ, sin θ). The predict is exact (docs/ARCHITECTURE.md, The canonical
// scenario); the floor keeps Q positive definite.
LinearGaussianTransition<2> LocalizationModel::TractableTransition(const PiState& pi,
                                                                   const PiState& /*pi_next*/,
                                                                   int action) const {
  const double step = options_.dt * options_.actions[action].speed;
  const Eigen::Vector2d direction(std::cos(pi(0)), std::sin(pi(0)));
  LinearGaussianTransition<2> transition;
  transition.F.setIdentity();
  transition.b = step * options_.control_noise_mean(0) * direction;
  transition.Q = (step * step * options_.control_noise_variance) * direction *
                     direction.transpose() +
                 options_.process_noise_floor * Eigen::Matrix2d::Identity();
  return transition;
}

ObservationVector LocalizationModel::Measure(const PiState& pi, const AlphaState& alpha) const {
  ObservationVector observation(observation_dim());
  MeasureInto(pi, alpha, observation);
  return observation;
}

absl::Status LocalizationModel::CheckObservation(const ObservationVector& observation) const {
  // The range noise is Gaussian, so near a landmark the model itself reads
  // slightly negative ranges (the simulator's world does); five noise
  // standard deviations below zero has probability < 3e-7 even at the
  // landmark, and is where a reading stops being one of this sensor's.
  const double lowest_range = -kImplausibleNoiseSigmas * std::sqrt(options_.range_noise_variance);
  for (int i = 0; i < observation.size(); ++i) {
    const int landmark = i / 2;
    if (IsAngleComponent(i)) {
      if (std::abs(observation(i)) > 2.0 * kPi) {
        return absl::InvalidArgumentError(absl::StrCat(
            "observation[", i, "]: the bearing to landmark ", landmark,
            " must be in radians within [-2π, 2π] (it is wrapped to (-π, π]), got ",
            observation(i)));
      }
    } else if (observation(i) < lowest_range) {
      return absl::InvalidArgumentError(absl::StrCat(
          "observation[", i, "]: the range to landmark ", landmark, " must be >= ", lowest_range,
          " (", kImplausibleNoiseSigmas, " range-noise standard deviations below 0), got ",
          observation(i)));
    }
  }
  return absl::OkStatus();
}

ObservationVector LocalizationModel::ObservationResidual(const ObservationVector& a,
                                                         const ObservationVector& b) const {
  ObservationVector residual = a - b;
  WrapResidualAngles(residual);
  return residual;
}

StepOutcome LocalizationModel::EvaluateStep(const PiState& pi_next, const AlphaState& alpha_next,
                                            int action) const {
  const LocalizationAction& a = options_.actions[action];
  StepOutcome outcome;
  outcome.running_reward = -(options_.state_cost(0) * alpha_next(0) * alpha_next(0) +
                             options_.state_cost(1) * alpha_next(1) * alpha_next(1) +
                             // The heading's cost is of the wrapped angle:
                             // a full turn costs nothing.
                             options_.state_cost(2) * WrapAngle(pi_next(0)) *
                                 WrapAngle(pi_next(0)) +
                             options_.action_cost(0) * a.speed * a.speed +
                             options_.action_cost(1) * a.turn_rate * a.turn_rate);
  // The obstacles are tested first: where an obstacle and the goal overlap,
  // a collision is what the robot gets.
  if (options_.InObstacle(alpha_next)) {
    outcome.terminal_event = kObstacleEvent;
  } else if (options_.goal.Contains(alpha_next)) {
    outcome.terminal_event = kGoalEvent;
  }
  outcome.terminal = outcome.terminal_event >= 0;
  outcome.reward = outcome.running_reward +
                   (outcome.terminal ? terminal_event_reward(outcome.terminal_event) : 0.0);
  return outcome;
}

// One-step greedy look-ahead with the noise at its mean: the action whose
// next pose is closest to the goal, counting each radian of heading error
// after the step as one metre. It heads for the goal and ignores the
// obstacle, which is what a cheap rollout policy should do.
int LocalizationModel::HeuristicAction(const PiState& pi, const AlphaState& alpha_mean) const {
  int best_action = 0;
  double best_score = std::numeric_limits<double>::infinity();
  for (int i = 0; i < num_actions(); ++i) {
    const LocalizationAction& a = options_.actions[i];
    const double step = options_.dt * a.speed * options_.control_noise_mean(0);
    const Eigen::Vector2d position =
        alpha_mean + step * Eigen::Vector2d(std::cos(pi(0)), std::sin(pi(0)));
    const double heading = pi(0) + options_.dt * a.turn_rate * options_.control_noise_mean(1);
    const Eigen::Vector2d to_goal = options_.goal.center - position;
    const double distance = to_goal.norm();
    const double heading_error =
        distance > options_.goal.radius
            ? std::abs(WrapAngle(std::atan2(to_goal(1), to_goal(0)) - heading))
            : 0.0;
    const double score = distance + heading_error;
    if (score < best_score) {
      best_score = score;
      best_action = i;
    }
  }
  return best_action;
}

namespace {

// The direction of `angle`.
Eigen::Vector2d Direction(double angle) { return Eigen::Vector2d(std::cos(angle), std::sin(angle)); }

}  // namespace

// The greedy one-step score of HeuristicAction with the cost-to-go field's
// way home in place of the straight line (the same way the heuristic leaf
// value reads, so that a guided rollout and the leaf value agree), and a
// collision ruled out: the field's cost at the next position plus one metre
// per radian of heading error against the way there (faded on a ridge, as
// in HeuristicValue).
int LocalizationModel::GuidedAction(const PiState& pi, const AlphaState& alpha_mean) const {
  constexpr double kCollisionPenalty = 1e6;
  int best_action = 0;
  double best_score = std::numeric_limits<double>::infinity();
  for (int i = 0; i < num_actions(); ++i) {
    const LocalizationAction& a = options_.actions[i];
    const double step = options_.dt * a.speed * options_.control_noise_mean(0);
    const Eigen::Vector2d position = alpha_mean + step * Direction(pi(0));
    const double heading = pi(0) + options_.dt * a.turn_rate * options_.control_noise_mean(1);
    const CostToGoField::Reading way = cost_to_go_->Read(position);
    const double heading_error =
        way.cost > 0.0 ? way.agreement * std::abs(WrapAngle(
                                              std::atan2(way.direction(1), way.direction(0)) - heading))
                       : 0.0;
    double score = way.cost + heading_error;
    if (options_.InObstacle(position)) score += kCollisionPenalty;
    if (score < best_score) {
      best_score = score;
      best_action = i;
    }
  }
  return best_action;
}

// Turn in place towards the way home at the fastest turn rate, then drive
// along it at the fastest forward speed with the noise at its mean, paying
// the running cost of each step, and collect the goal reward on arrival. The
// way and its length are the cost-to-go field's (cost_to_go_field.h: around
// the obstacles, a narrow gap dear), the numbers of steps real numbers, so
// that the value is continuous in the position and the heading. Optimistic:
// no noise, no re-planning, the turns cost no time when they can be made
// while driving is ignored.
double LocalizationModel::HeuristicValue(const PiState& pi, const AlphaState& alpha) const {
  double max_speed = 0.0;
  double max_turn = 0.0;
  int fastest = -1;
  int turning = -1;
  for (int i = 0; i < num_actions(); ++i) {
    const LocalizationAction& a = options_.actions[i];
    if (a.turn_rate == 0.0 && a.speed > max_speed) {
      max_speed = a.speed;
      fastest = i;
    }
    if (a.speed == 0.0 && std::abs(a.turn_rate) > max_turn) {
      max_turn = std::abs(a.turn_rate);
      turning = i;
    }
  }
  const double stride = options_.dt * max_speed * options_.control_noise_mean(0);
  if (fastest < 0 || !(stride > 0.0)) return 0.0;
  const auto action_cost = [&](int index) {
    const LocalizationAction& a = options_.actions[index];
    return options_.action_cost(0) * a.speed * a.speed +
           options_.action_cost(1) * a.turn_rate * a.turn_rate;
  };
  const auto state_cost = [&](const Eigen::Vector2d& p, double heading) {
    return options_.state_cost(0) * p(0) * p(0) + options_.state_cost(1) * p(1) * p(1) +
           options_.state_cost(2) * heading * heading;
  };
  // The way home and its cost from the field (continuous in alpha); the
  // positions along it for the state cost are taken on the straight line to
  // the goal, stride by stride (the detour's own positions are not tracked).
  const CostToGoField::Reading way = cost_to_go_->Read(alpha);
  const double path_heading = std::atan2(way.direction(1), way.direction(0));
  const double heading_error = std::abs(WrapAngle(path_heading - pi(0)));
  const double turn_per_step = options_.dt * max_turn * std::abs(options_.control_noise_mean(1));
  // The turn takes heading_error / turn_per_step steps, a real number too:
  // Σ_{t<T} γ^t = (1 − γ^T) / (1 − γ) of its running cost, then γ^T on the
  // drive. On a ridge where the way home divides the turn fades out with the
  // field's agreement (either way will do there, the turn to the nearer is
  // at most this one): the value stays continuous across the ridge.
  const double turn_steps = turning >= 0 && turn_per_step > 0.0
                                ? way.agreement * heading_error / turn_per_step
                                : 0.0;
  // The drive takes cost / stride steps (at least one), a real number: the
  // value is interpolated between the whole numbers of steps either side, so
  // that it is continuous in the position, as the field is.
  const double drive_steps = std::max(1.0, way.cost / stride);
  const int whole_steps = static_cast<int>(drive_steps);
  const double fraction = drive_steps - whole_steps;
  const int last_step = whole_steps + (fraction > 0.0 ? 1 : 0);
  constexpr int kMaxValueSteps = 500;
  const double gamma = options_.discount;
  double weight = std::pow(gamma, turn_steps);
  double value = turn_steps > 0.0
                     ? -(state_cost(alpha, pi(0)) + action_cost(turning)) *
                           (gamma < 1.0 ? (1.0 - weight) / (1.0 - gamma) : turn_steps)
                     : 0.0;
  int t = static_cast<int>(std::ceil(turn_steps));
  const Eigen::Vector2d to_goal_edge =
      (options_.goal.center - alpha) *
      std::max(0.0, 1.0 - options_.goal.radius /
                              std::max((options_.goal.center - alpha).norm(), options_.goal.radius));
  double arrived_before = 0.0;  // the value had the drive taken whole_steps
  for (int k = 1; k <= last_step && t < kMaxValueSteps; ++k, ++t) {
    const Eigen::Vector2d p = alpha + std::min(1.0, k / drive_steps) * to_goal_edge;
    value -= weight * (state_cost(p, path_heading) + action_cost(fastest));
    if (k == whole_steps) arrived_before = value + weight * options_.goal_reward;
    if (k == last_step) {
      value += weight * options_.goal_reward;
      if (last_step > whole_steps) value = (1.0 - fraction) * arrived_before + fraction * value;
    }
    weight *= options_.discount;
  }
  return value;
}

LocalizationModel::PiState LocalizationModel::SampleInitialPi(Rng& rng) const {
  return PiState(options_.initial_heading_mean + options_.initial_heading_stddev * rng.Normal());
}

LocalizationModel::State LocalizationModel::SampleInitialState(Rng& rng) const {
  const PiState pi = SampleInitialPi(rng);
  const Eigen::Matrix2d l = options_.initial_position_covariance.llt().matrixL();
  const double z0 = rng.Normal();
  const double z1 = rng.Normal();
  return Compose(pi, options_.initial_position_mean + l * Eigen::Vector2d(z0, z1));
}

LocalizationModel::State LocalizationModel::SampleTransition(const State& state, int action,
                                                             Rng& rng) const {
  const LocalizationAction& a = options_.actions[action];
  const double w_v = options_.control_noise_mean(0) + control_noise_stddev_ * rng.Normal();
  const double w_omega = options_.control_noise_mean(1) + control_noise_stddev_ * rng.Normal();
  const double theta = state(2);
  const double step = options_.dt * a.speed * w_v;
  return State(state(0) + step * std::cos(theta), state(1) + step * std::sin(theta),
               theta + options_.dt * a.turn_rate * w_omega);
}

ObservationVector LocalizationModel::SampleObservation(const State& state, Rng& rng) const {
  ObservationVector observation = Measure(PiPart(state), AlphaPart(state));
  for (int i = 0; i < observation.size(); ++i) {
    observation(i) += std::sqrt(noise_covariance_(i, i)) * rng.Normal();
    if (IsAngleComponent(i)) observation(i) = WrapAngle(observation(i));
  }
  return observation;
}

namespace {

// One landmark's weighted squared residual, (ρ − ρ̂)²/σ_ρ² + (φ − φ̂)²/σ_φ²,
// with the bearing residual wrapped once (|residual| is all that counts).
// Branch-free (BranchFreeAtan2, WrapAngleBranchFree) so that the loop over
// particles in ObservationLogLikelihoods vectorizes; the one-particle
// ObservationLogLikelihood uses the same function, so both give the same
// numbers bit for bit.
inline double LandmarkWeightedSquares(double observed_range, double observed_bearing,
                                      double landmark_x, double landmark_y,
                                      double inverse_range_variance,
                                      double inverse_bearing_variance, double x, double y,
                                      double heading) {
  const double dx = landmark_x - x;
  const double dy = landmark_y - y;
  const double range_residual = observed_range - std::sqrt(dx * dx + dy * dy);
  const double bearing_residual =
      WrapAngleBranchFree(observed_bearing - (BranchFreeAtan2(dy, dx) - heading));
  return range_residual * range_residual * inverse_range_variance +
         bearing_residual * bearing_residual * inverse_bearing_variance;
}

}  // namespace

// The SIR filter's and POMCPOW's weight: the residual formed directly, one
// wrap per bearing, instead of through Measure and ObservationResidual.
double LocalizationModel::ObservationLogLikelihood(const ObservationVector& observation,
                                                   const State& state) const {
  const int landmarks = static_cast<int>(options_.landmarks.size());
  double weighted_squares = 0.0;
  for (int j = 0; j < landmarks; ++j) {
    weighted_squares += LandmarkWeightedSquares(
        observation(2 * j), observation(2 * j + 1), options_.landmarks[j](0),
        options_.landmarks[j](1), inverse_noise_variance_(2 * j),
        inverse_noise_variance_(2 * j + 1), state(0), state(1), state(2));
  }
  return observation_log_normalizer_ - 0.5 * weighted_squares;
}

// The same for many states: blocks of particles are laid out as columns
// (x, y, heading) and each landmark's term is added over the block in one
// loop, which the compiler vectorizes (this file is built with
// -fno-math-errno so that sqrt can be; core/CMakeLists.txt). The sums run
// over the landmarks in the same order as above: identical results. Built
// twice, for AVX2 (four lanes) and for the baseline (two), the one the CPU
// has chosen at load time; both do the same IEEE operations without fused
// multiply-adds (-ffp-contract=off), so they give the same bits. Not under
// ThreadSanitizer: the resolver that picks a clone runs while the dynamic
// loader relocates the program, before TSan's runtime is up, and its
// instrumented code crashes the program before main (scripts/tsan.sh); a
// TSan build takes the baseline version, the same bits.
#if defined(__SANITIZE_THREAD__)
#define RBPLAN_LIKELIHOOD_CLONES
#else
#define RBPLAN_LIKELIHOOD_CLONES __attribute__((target_clones("avx2", "default")))
#endif
RBPLAN_LIKELIHOOD_CLONES void
LocalizationModel::ObservationLogLikelihoods(const ObservationVector& observation,
                                                  const State* states, int count,
                                                  double* log_likelihoods) const {
  constexpr int kBlock = 256;
  alignas(64) double x[kBlock];
  alignas(64) double y[kBlock];
  alignas(64) double heading[kBlock];
  alignas(64) double weighted_squares[kBlock];
  const int landmarks = static_cast<int>(options_.landmarks.size());
  for (int start = 0; start < count; start += kBlock) {
    const int size = count - start < kBlock ? count - start : kBlock;
    for (int i = 0; i < size; ++i) {
      x[i] = states[start + i](0);
      y[i] = states[start + i](1);
      heading[i] = states[start + i](2);
      weighted_squares[i] = 0.0;
    }
    for (int j = 0; j < landmarks; ++j) {
      const double observed_range = observation(2 * j);
      const double observed_bearing = observation(2 * j + 1);
      const double landmark_x = options_.landmarks[j](0);
      const double landmark_y = options_.landmarks[j](1);
      const double inverse_range_variance = inverse_noise_variance_(2 * j);
      const double inverse_bearing_variance = inverse_noise_variance_(2 * j + 1);
      for (int i = 0; i < size; ++i) {
        weighted_squares[i] += LandmarkWeightedSquares(
            observed_range, observed_bearing, landmark_x, landmark_y, inverse_range_variance,
            inverse_bearing_variance, x[i], y[i], heading[i]);
      }
    }
    for (int i = 0; i < size; ++i) {
      log_likelihoods[start + i] = observation_log_normalizer_ - 0.5 * weighted_squares[i];
    }
  }
}

double LocalizationModel::TheoreticalUpperBound(const State& start) const {
  // The forward action with no turn, or the fastest forward action otherwise.
  int forward = -1;
  for (int i = 0; i < num_actions(); ++i) {
    const LocalizationAction& a = options_.actions[i];
    if (a.speed <= 0.0) continue;
    if (forward < 0 || std::abs(a.turn_rate) < std::abs(options_.actions[forward].turn_rate) ||
        (a.turn_rate == options_.actions[forward].turn_rate &&
         a.speed > options_.actions[forward].speed)) {
      forward = i;
    }
  }
  if (forward < 0) return 0.0;
  Eigen::Vector2d position = AlphaPart(start);
  Eigen::Vector2d to_goal = options_.goal.center - position;
  const double heading = std::atan2(to_goal(1), to_goal(0));
  const Eigen::Vector2d direction(std::cos(heading), std::sin(heading));
  const LocalizationAction& a = options_.actions[forward];
  const double action_cost = options_.action_cost(0) * a.speed * a.speed +
                             options_.action_cost(1) * a.turn_rate * a.turn_rate;
  double total = 0.0;
  double weight = 1.0;
  for (int step = 0; step < options_.max_steps; ++step) {
    position += options_.dt * a.speed * options_.control_noise_mean(0) * direction;
    total -= weight * (options_.state_cost(0) * position(0) * position(0) +
                       options_.state_cost(1) * position(1) * position(1) +
                       options_.state_cost(2) * heading * heading + action_cost);
    if (options_.goal.Contains(position)) {
      total += weight * options_.goal_reward;
      break;
    }
    weight *= options_.discount;
  }
  return total;
}

}  // namespace rbplan
