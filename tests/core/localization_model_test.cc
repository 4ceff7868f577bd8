#include "core/models/localization/localization_model.h"

#include <cmath>
#include <vector>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "core/math/angles.h"
#include "core/math/rng.h"

namespace rbplan {
namespace {

LocalizationModel CanonicalModel() {
  auto model = LocalizationModel::Create(LocalizationOptions());
  EXPECT_TRUE(model.ok()) << model.status();
  return *std::move(model);
}

TEST(LocalizationModelTest, CanonicalScenarioNumbers) {
  const LocalizationModel model = CanonicalModel();
  EXPECT_EQ(model.num_actions(), 6);
  EXPECT_EQ(model.observation_dim(), 8);
  EXPECT_DOUBLE_EQ(model.discount(), 0.95);
  EXPECT_DOUBLE_EQ(model.action(2).turn_rate, kPi / 4);
  EXPECT_DOUBLE_EQ(model.action(5).turn_rate, -kPi / 8);
  EXPECT_DOUBLE_EQ(model.observation_noise_covariance()(0, 0), 0.25);
  EXPECT_DOUBLE_EQ(model.observation_noise_covariance()(1, 1), 0.01);
}

TEST(LocalizationModelTest, MeasureIsRangeAndRelativeBearing) {
  const LocalizationModel model = CanonicalModel();
  // From (−10, −10) facing π/4: the landmark (−10, 0) is 10 m straight "up",
  // at bearing π/2 − π/4 = π/4; (0, −10) is 10 m to the right, at −π/4.
  const ObservationVector z =
      model.Measure(LocalizationModel::PiState(kPi / 4), Eigen::Vector2d(-10.0, -10.0));
  ASSERT_EQ(z.size(), 8);
  EXPECT_NEAR(z(0), 10.0, 1e-12);
  EXPECT_NEAR(z(1), kPi / 4, 1e-12);
  EXPECT_NEAR(z(2), 10.0, 1e-12);
  EXPECT_NEAR(z(3), -kPi / 4, 1e-12);
  EXPECT_NEAR(z(4), std::hypot(15.0, 15.0), 1e-12);
  EXPECT_NEAR(z(5), 0.0, 1e-12);
  EXPECT_NEAR(z(6), std::hypot(5.0, 15.0), 1e-12);
  EXPECT_NEAR(z(7), std::atan2(15.0, 5.0) - kPi / 4, 1e-12);
}

TEST(LocalizationModelTest, BearingsStayWrapped) {
  const LocalizationModel model = CanonicalModel();
  Rng rng(3);
  for (int i = 0; i < 200; ++i) {
    const LocalizationModel::State s(rng.Normal(0, 10), rng.Normal(0, 10), rng.Normal(0, 20));
    const ObservationVector z = model.SampleObservation(s, rng);
    for (int j = 1; j < z.size(); j += 2) {
      EXPECT_GT(z(j), -kPi);
      EXPECT_LE(z(j), kPi);
    }
  }
}

// The Kalman predict's b and Q must be the exact mean and covariance of the
// sampled position step given the heading: check against Monte Carlo.
TEST(LocalizationModelTest, TractableTransitionMatchesSampledPositionStep) {
  const LocalizationModel model = CanonicalModel();
  const LocalizationModel::State start(1.0, 2.0, 0.7);
  const int action = 4;  // forward-left: the heading changes, position uses the old one
  const auto transition = model.TractableTransition(LocalizationModel::PiPart(start),
                                                    LocalizationModel::PiPart(start), action);
  Rng rng(11);
  const int n = 200000;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  Eigen::Matrix2d sum_sq = Eigen::Matrix2d::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d step =
        LocalizationModel::AlphaPart(model.SampleTransition(start, action, rng)) -
        LocalizationModel::AlphaPart(start);
    sum += step;
    sum_sq += step * step.transpose();
  }
  const Eigen::Vector2d mean = sum / n;
  const Eigen::Matrix2d covariance = sum_sq / n - mean * mean.transpose();
  // Standard error of the mean: sqrt(0.1 / n) ≈ 7e-4; allow 5 of them.
  EXPECT_NEAR(mean(0), transition.b(0), 4e-3);
  EXPECT_NEAR(mean(1), transition.b(1), 4e-3);
  const Eigen::Matrix2d expected_q =
      transition.Q - model.options().process_noise_floor * Eigen::Matrix2d::Identity();
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(covariance(i, j), expected_q(i, j), 3e-3);
  }
  EXPECT_EQ(transition.F, Eigen::Matrix2d::Identity());
  // Closed form: b = dt v E[w_v] c, with c = (cos θ, sin θ) of the old heading.
  EXPECT_NEAR(transition.b(0), std::cos(0.7), 1e-12);
  EXPECT_NEAR(transition.b(1), std::sin(0.7), 1e-12);
}

TEST(LocalizationModelTest, ObservationLogLikelihoodIsTheGaussianDensity) {
  const LocalizationModel model = CanonicalModel();
  const LocalizationModel::State s(-3.0, 1.0, 0.4);
  Rng rng(5);
  const ObservationVector z = model.SampleObservation(s, rng);
  const ObservationVector h =
      model.Measure(LocalizationModel::PiPart(s), LocalizationModel::AlphaPart(s));
  double expected = 0.0;
  for (int i = 0; i < 8; ++i) {
    const double variance = i % 2 == 0 ? 0.25 : 0.01;
    double residual = z(i) - h(i);
    if (i % 2 == 1) residual = std::atan2(std::sin(residual), std::cos(residual));
    expected += -0.5 * (residual * residual / variance + std::log(2 * M_PI * variance));
  }
  EXPECT_NEAR(model.ObservationLogLikelihood(z, s), expected, 1e-10);
}

// The batched likelihood (the SIR filter's) is the one-state function bit
// for bit, for block-sized and ragged counts, headings far from (-π, π],
// and states at a landmark; whatever clone of it (AVX2 or baseline) this CPU
// runs.
TEST(LocalizationModelTest, BatchedLikelihoodsAreTheOneStateOnesBitForBit) {
  const LocalizationModel model = CanonicalModel();
  Rng rng(6);
  const ObservationVector z =
      model.SampleObservation(LocalizationModel::State(-5.0, -4.0, 0.9), rng);
  for (int count : {0, 1, 3, 255, 256, 257, 1000}) {
    std::vector<LocalizationModel::State> states(count);
    for (int i = 0; i < count; ++i) {
      states[i] = LocalizationModel::State(rng.Normal(-5.0, 6.0), rng.Normal(-4.0, 6.0),
                                           rng.Normal(0.0, i % 3 == 0 ? 40.0 : 2.0));
    }
    if (count > 2) states[2].head<2>() = model.options().landmarks[1];
    std::vector<double> batched(count, 0.0);
    model.ObservationLogLikelihoods(z, states.data(), count, batched.data());
    for (int i = 0; i < count; ++i) {
      const double single = model.ObservationLogLikelihood(z, states[i]);
      ASSERT_TRUE(std::isfinite(single)) << i;
      ASSERT_EQ(batched[i], single) << "count " << count << ", state " << i;
    }
  }
}

TEST(LocalizationModelTest, GoalAndObstacleEndTheEpisode) {
  const LocalizationModel model = CanonicalModel();
  const LocalizationModel::PiState heading(0.0);
  const StepOutcome goal = model.EvaluateStep(heading, Eigen::Vector2d(0.5, 0.5), 0);
  EXPECT_TRUE(goal.terminal);
  EXPECT_NEAR(goal.reward, 100.0 - (0.01 * 0.25 + 0.01 * 0.25 + 0.01), 1e-12);
  const StepOutcome crash = model.EvaluateStep(heading, Eigen::Vector2d(-5.5, -4.0), 2);
  EXPECT_TRUE(crash.terminal);
  EXPECT_NEAR(crash.reward,
              -100.0 - (0.01 * 30.25 + 0.01 * 16.0 + 0.01 * (kPi / 4) * (kPi / 4)), 1e-12);
  const StepOutcome running = model.EvaluateStep(heading, Eigen::Vector2d(-10, -10), 1);
  EXPECT_FALSE(running.terminal);
  EXPECT_NEAR(running.reward, -(0.01 * 100 + 0.01 * 100 + 0.01), 1e-12);
}

TEST(LocalizationModelTest, StepOutcomeSeparatesTheRunningRewardFromTheTerminalEvent) {
  const LocalizationModel model = CanonicalModel();
  const LocalizationModel::PiState heading(0.0);
  const StepOutcome goal = model.EvaluateStep(heading, Eigen::Vector2d(0.5, 0.5), 0);
  EXPECT_EQ(goal.terminal_event, LocalizationModel::kGoalEvent);
  EXPECT_NEAR(goal.running_reward, -(0.01 * 0.25 + 0.01 * 0.25 + 0.01), 1e-12);
  EXPECT_DOUBLE_EQ(goal.reward, goal.running_reward + 100.0);
  const StepOutcome crash = model.EvaluateStep(heading, Eigen::Vector2d(-5.5, -4.0), 2);
  EXPECT_EQ(crash.terminal_event, LocalizationModel::kObstacleEvent);
  EXPECT_DOUBLE_EQ(crash.reward, crash.running_reward - 100.0);
  const StepOutcome running = model.EvaluateStep(heading, Eigen::Vector2d(-10, -10), 1);
  EXPECT_EQ(running.terminal_event, -1);
  EXPECT_DOUBLE_EQ(running.reward, running.running_reward);
  EXPECT_EQ(model.num_terminal_events(), 2);
  EXPECT_EQ(model.terminal_event_reward(LocalizationModel::kGoalEvent), 100.0);
  EXPECT_EQ(model.terminal_event_reward(LocalizationModel::kObstacleEvent), -100.0);
}

TEST(LocalizationModelTest, SeveralObstaclesEachEndTheEpisode) {
  LocalizationOptions options;
  options.obstacles = {Disc{Eigen::Vector2d(-5.0, -5.0), 1.0}, Disc{Eigen::Vector2d(3.0, -2.0), 0.5}};
  const LocalizationModel model = *LocalizationModel::Create(options);
  const LocalizationModel::PiState heading(0.0);
  EXPECT_EQ(model.EvaluateStep(heading, Eigen::Vector2d(3.2, -2.1), 0).terminal_event,
            LocalizationModel::kObstacleEvent);
  EXPECT_EQ(model.EvaluateStep(heading, Eigen::Vector2d(-5.5, -5.5), 0).terminal_event,
            LocalizationModel::kObstacleEvent);
  EXPECT_FALSE(model.EvaluateStep(heading, Eigen::Vector2d(-3.0, -2.0), 0).terminal);
}

TEST(LocalizationModelTest, GuidedActionGoesAroundABlockingObstacleAndStraightOtherwise) {
  const LocalizationModel model = CanonicalModel();
  // From the canonical start, facing the goal, the obstacle (centre on the
  // line) is in the way: the guided action turns off the line (either
  // forward-turn or a turn in place), where the goal-seeking one drives on.
  const Eigen::Vector2d start(-10.0, -10.0);
  const LocalizationModel::PiState facing(kPi / 4);
  const int guided = model.GuidedAction(facing, Eigen::Vector2d(-7.2, -7.2));
  EXPECT_NE(model.action(guided).turn_rate, 0.0);
  EXPECT_EQ(model.action(model.HeuristicAction(facing, Eigen::Vector2d(-7.2, -7.2))).turn_rate,
            0.0);
  // Beside the obstacle, with the goal in clear view and faced, straight on.
  const Eigen::Vector2d clear(-2.0, -6.0);
  const LocalizationModel::PiState at_goal(std::atan2(6.0, 2.0));
  const int onward = model.GuidedAction(at_goal, clear);
  EXPECT_EQ(model.action(onward).turn_rate, 0.0);
  EXPECT_GT(model.action(onward).speed, 0.0);
  // With no obstacle the guided action is the goal-seeking heuristic's.
  LocalizationOptions open;
  open.obstacles.clear();
  const LocalizationModel open_model = *LocalizationModel::Create(open);
  for (const double theta : {0.0, 0.7, 2.0, -2.5}) {
    const LocalizationModel::PiState pi(theta);
    EXPECT_EQ(open_model.GuidedAction(pi, start), open_model.HeuristicAction(pi, start));
  }
}

TEST(LocalizationModelTest, HeuristicValueIsTheDiscountedReturnOfDrivingStraightIn) {
  // No obstacle, facing the goal from (−5, 0): the value drives 1 m a step
  // along the ξ axis and reaches the goal disc (radius 1) at ξ = −1 after 4
  // steps. Closed form from the canonical scenario's reward (docs/ARCHITECTURE.md,
  // The canonical scenario): each step costs
  // 0.01 ξ² + 0.01 (the forward action), the 4th step also pays +100.
  LocalizationOptions open;
  open.obstacles.clear();
  const LocalizationModel model = *LocalizationModel::Create(open);
  double expected = 0.0, weight = 1.0;
  for (int k = 1; k <= 4; ++k) {
    const double xi = -5.0 + k;
    expected -= weight * (0.01 * xi * xi + 0.01);
    if (k == 4) expected += weight * 100.0;
    weight *= 0.95;
  }
  EXPECT_NEAR(model.HeuristicValue(LocalizationModel::PiState(0.0), Eigen::Vector2d(-5.0, 0.0)),
              expected, 1e-9);
  // Facing away costs turning steps first (π at π/4 a step: 4 turns), so
  // the value is lower; an obstacle in the way lowers it too.
  EXPECT_LT(model.HeuristicValue(LocalizationModel::PiState(kPi), Eigen::Vector2d(-5.0, 0.0)),
            expected - 1.0);
  const LocalizationModel canonical = CanonicalModel();
  EXPECT_LT(canonical.HeuristicValue(LocalizationModel::PiState(kPi / 4), Eigen::Vector2d(-8, -8)),
            model.HeuristicValue(LocalizationModel::PiState(kPi / 4), Eigen::Vector2d(-8, -8)));
}

TEST(LocalizationModelTest, HeuristicActionHeadsForTheGoal) {
  const LocalizationModel model = CanonicalModel();
  // Facing the goal: drive forward.
  EXPECT_EQ(model.action(model.HeuristicAction(LocalizationModel::PiState(kPi / 4),
                                               Eigen::Vector2d(-10, -10)))
                .name,
            "forward");
  // Facing away from the goal: do not drive forward.
  const int away = model.HeuristicAction(LocalizationModel::PiState(-3 * kPi / 4),
                                         Eigen::Vector2d(-10, -10));
  EXPECT_LE(model.action(away).speed, 0.0 + 1e-12);
}

TEST(LocalizationModelTest, UpperBoundFromTheCanonicalStart) {
  const LocalizationModel model = CanonicalModel();
  // Straight along the diagonal from (−10, −10) at 1 m a step: after k steps
  // the distance to the origin is 10√2 − k; the goal disc (1 m) is entered at
  // k = 14. Independent closed form of the discounted return.
  const double d0 = 10.0 * std::sqrt(2.0);
  double expected = 0.0;
  for (int k = 1; k <= 14; ++k) {
    const double d = d0 - k;
    expected += std::pow(0.95, k - 1) * (-(0.01 * d * d) - 0.01);
  }
  expected += std::pow(0.95, 13) * 100.0;
  EXPECT_NEAR(model.TheoreticalUpperBound(LocalizationModel::State(-10, -10, 0.0)), expected,
              1e-9);
}

TEST(LocalizationModelTest, ValidateNamesTheField) {
  LocalizationOptions options;
  options.range_noise_variance = -1.0;
  absl::Status status = options.Validate();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("range_noise_variance"), std::string::npos);

  options = LocalizationOptions();
  options.landmarks.assign(17, Eigen::Vector2d::Zero());
  EXPECT_NE(options.Validate().message().find("landmarks"), std::string::npos);

  options = LocalizationOptions();
  options.initial_position_covariance << 1.0, 2.0, 2.0, 1.0;
  EXPECT_NE(options.Validate().message().find("initial_position_covariance"),
            std::string::npos);

  options = LocalizationOptions();
  options.discount = 1.5;
  EXPECT_FALSE(LocalizationModel::Create(options).ok());
  options = LocalizationOptions();
  options.dt = NAN;
  EXPECT_FALSE(options.Validate().ok());
  EXPECT_TRUE(LocalizationOptions().Validate().ok());
}

TEST(LocalizationModelTest, ObservationsTheSensorsCannotGiveAreRefusedByIndex) {
  const LocalizationModel model = CanonicalModel();
  Rng rng(3);
  const ObservationVector good = model.SampleObservation(model.SampleInitialState(rng), rng);
  EXPECT_TRUE(model.CheckObservation(good).ok());

  // σ_ρ = 0.5 m: ranges down to −2.5 m are readings of the Gaussian sensor
  // near a landmark; below, not.
  ObservationVector bad = good;
  bad(4) = -2.51;
  absl::Status status = model.CheckObservation(bad);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(status.message().rfind("observation[4]: the range to landmark 2 must be >= -2.5", 0),
            0u)
      << status.message();

  bad = good;
  bad(3) = 2.0 * kPi + 1e-6;
  status = model.CheckObservation(bad);
  EXPECT_EQ(status.message().rfind("observation[3]: the bearing to landmark 1", 0), 0u)
      << status.message();

  // Both bearing conventions, and a slightly negative range, are possible
  // readings.
  ObservationVector edge = good;
  edge(0) = -2.49;
  edge(1) = 2.0 * kPi - 0.01;
  edge(3) = -2.0 * kPi;
  EXPECT_TRUE(model.CheckObservation(edge).ok());
}

// The heading's state cost is of the wrapped angle: turning a full circle
// costs nothing (before, −ψ θ² grew with the unwrapped θ).
TEST(LocalizationModelTest, HeadingCostIsOfTheWrappedHeading) {
  LocalizationOptions options;
  options.state_cost(2) = 0.5;
  const LocalizationModel model = *LocalizationModel::Create(options);
  const Eigen::Vector2d position(-10, -10);
  const double theta = 0.3;
  const double reward = model.EvaluateStep(LocalizationModel::PiState(theta), position, 0)
                            .running_reward;
  for (const double turns : {1.0, -1.0, 3.0}) {
    EXPECT_NEAR(model
                    .EvaluateStep(LocalizationModel::PiState(theta + 2 * kPi * turns), position, 0)
                    .running_reward,
                reward, 1e-9)
        << turns;
  }
  // And it is −ψ θ² for a θ inside (−π, π]: the cost did not vanish.
  const double without = model.EvaluateStep(LocalizationModel::PiState(0.0), position, 0)
                             .running_reward;
  EXPECT_NEAR(without - reward, 0.5 * theta * theta, 1e-12);
}

TEST(LocalizationModelTest, AZeroNoiseFloorIsAllowedAndANegativeOneIsNot) {
  LocalizationOptions options;
  options.process_noise_floor = 0.0;
  EXPECT_TRUE(options.Validate().ok());
  const LocalizationModel model = *LocalizationModel::Create(options);
  // v = 0: no position noise at all; v > 0: the rank-one control noise alone.
  const LocalizationModel::PiState heading(0.4);
  EXPECT_EQ(model.TractableTransition(heading, heading, 2).Q.norm(), 0.0);
  const Eigen::Matrix2d q = model.TractableTransition(heading, heading, 0).Q;
  EXPECT_GT(q.trace(), 0.0);
  EXPECT_NEAR(q.determinant(), 0.0, 1e-15);
  options.process_noise_floor = -1e-12;
  EXPECT_NE(options.Validate().message().find("process_noise_floor: must be a finite number >= 0"),
            std::string::npos)
      << options.Validate().message();
}

}  // namespace
}  // namespace rbplan
