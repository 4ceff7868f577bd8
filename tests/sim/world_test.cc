// The simulator's true world (world/world.h) against the core model it wraps,
// and its end-of-episode rules, with no server: the world must be the
// model's, seed for seed, and end exactly as the scenario says.
#include "world/models/localization/localization_world.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/math/rng.h"
#include "core/models/localization/localization_model.h"
#include "core/models/localization/localization_scenario.h"
#include "wire/config_conversion.h"

namespace rbplan::sim {
namespace {

// The world is documented as: start state first, then per step the
// transition and the observation, all from Rng(seed). Replaying that by hand
// must give the very same numbers.
TEST(LocalizationWorldTest, SameSeedGivesTheModelsTrajectory) {
  const LocalizationOptions scenario;
  absl::StatusOr<LocalizationModel> model = LocalizationModel::Create(scenario);
  ASSERT_TRUE(model.ok()) << model.status();
  for (uint64_t seed : {1u, 2u, 17u, 12345u}) {
    absl::StatusOr<LocalizationWorld> world = LocalizationWorld::Create(scenario, seed);
    ASSERT_TRUE(world.ok()) << world.status();
    Rng rng(seed);
    LocalizationModel::State state = model->SampleInitialState(rng);
    EXPECT_EQ(world->state(), state) << "seed " << seed;
    EXPECT_EQ(world->upper_bound(), model->TheoreticalUpperBound(state));
    // A fixed action sequence that uses every action.
    for (int k = 0; k < 12 && !world->done(); ++k) {
      const int action = k % model->num_actions();
      absl::StatusOr<WorldStep> step = world->Step(action);
      ASSERT_TRUE(step.ok()) << step.status();
      state = model->SampleTransition(state, action, rng);
      const ObservationVector observation = model->SampleObservation(state, rng);
      ASSERT_EQ(world->state(), state) << "seed " << seed << " step " << k + 1;
      ASSERT_EQ(step->observation.size(), static_cast<size_t>(observation.size()));
      for (int i = 0; i < observation.size(); ++i) {
        EXPECT_EQ(step->observation[static_cast<size_t>(i)], observation(i));
      }
      const StepOutcome outcome = model->EvaluateStep(LocalizationModel::PiPart(state),
                                                      LocalizationModel::AlphaPart(state), action);
      EXPECT_EQ(step->reward, outcome.reward);
    }
  }
}

TEST(LocalizationWorldTest, ReturnsAccumulateAsDocumented) {
  absl::StatusOr<LocalizationWorld> world = LocalizationWorld::Create(LocalizationOptions{}, 3);
  ASSERT_TRUE(world.ok());
  double discounted = 0.0, undiscounted = 0.0, weight = 1.0;
  while (!world->done()) {
    absl::StatusOr<WorldStep> step = world->Step(0);
    ASSERT_TRUE(step.ok());
    discounted += weight * step->reward;
    undiscounted += step->reward;
    weight *= 0.95;
  }
  EXPECT_DOUBLE_EQ(world->discounted_return(), discounted);
  EXPECT_DOUBLE_EQ(world->undiscounted_return(), undiscounted);
}

// A start that is known almost exactly: the first step lands within a few
// centimetres of start + (a step forward), whatever the seed.
LocalizationOptions PinnedStart() {
  LocalizationOptions scenario;
  scenario.initial_position_mean = Eigen::Vector2d(-10.0, -10.0);
  scenario.initial_position_covariance = 1e-8 * Eigen::Matrix2d::Identity();
  scenario.initial_heading_stddev = 1e-6;
  return scenario;
}

// One forward step from (−10, −10) facing π/4 moves w_v ~ N(1, 0.1) metres
// along the heading; a disc of radius 3 around the start holds every such
// step (|w_v| < 3 is 6 standard deviations).
constexpr double kReach = 3.0;

TEST(LocalizationWorldTest, EndsOnTheGoalWhenTheFirstStepReachesIt) {
  LocalizationOptions scenario = PinnedStart();
  scenario.goal = {Eigen::Vector2d(-10.0, -10.0), kReach};
  scenario.obstacles = {{Eigen::Vector2d(20.0, 20.0), 1.0}};
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    absl::StatusOr<LocalizationWorld> world = LocalizationWorld::Create(scenario, seed);
    ASSERT_TRUE(world.ok());
    absl::StatusOr<WorldStep> step = world->Step(0);
    ASSERT_TRUE(step.ok());
    EXPECT_EQ(step->outcome, EpisodeOutcome::kGoal) << "seed " << seed;
    EXPECT_EQ(world->outcome(), EpisodeOutcome::kGoal);
    EXPECT_EQ(world->steps(), 1);
    // The bonus comes on top of the step's running cost (about −2 here).
    EXPECT_GT(step->reward, scenario.goal_reward - 5.0);
    EXPECT_LT(step->reward, scenario.goal_reward);
    EXPECT_TRUE(world->done());
    // An ended episode takes no more actions.
    EXPECT_FALSE(world->Step(0).ok());
  }
}

TEST(LocalizationWorldTest, EndsOnTheObstacleWhenTheFirstStepHitsIt) {
  LocalizationOptions scenario = PinnedStart();
  scenario.obstacles = {{Eigen::Vector2d(-10.0, -10.0), kReach}};
  scenario.goal = {Eigen::Vector2d(20.0, 20.0), 1.0};
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    absl::StatusOr<LocalizationWorld> world = LocalizationWorld::Create(scenario, seed);
    ASSERT_TRUE(world.ok());
    absl::StatusOr<WorldStep> step = world->Step(0);
    ASSERT_TRUE(step.ok());
    EXPECT_EQ(step->outcome, EpisodeOutcome::kObstacle) << "seed " << seed;
    EXPECT_EQ(world->steps(), 1);
    EXPECT_GT(step->reward, scenario.obstacle_reward - 5.0);
    EXPECT_LT(step->reward, scenario.obstacle_reward);
  }
}

// Where the two discs overlap the obstacle wins, as the model's
// EvaluateStep tests it first.
TEST(LocalizationWorldTest, ObstacleWinsOverAnOverlappingGoal) {
  LocalizationOptions scenario = PinnedStart();
  scenario.obstacles = {{Eigen::Vector2d(-10.0, -10.0), kReach}};
  scenario.goal = {Eigen::Vector2d(-10.0, -10.0), kReach};
  absl::StatusOr<LocalizationWorld> world = LocalizationWorld::Create(scenario, 5);
  ASSERT_TRUE(world.ok());
  absl::StatusOr<WorldStep> step = world->Step(0);
  ASSERT_TRUE(step.ok());
  EXPECT_EQ(step->outcome, EpisodeOutcome::kObstacle);
}

// Every disc of the list counts, not only the first: the start is inside the
// second of two (the first is far away), and the goal is far too.
TEST(LocalizationWorldTest, EndsOnTheObstacleWhenTheFirstStepHitsTheSecondDisc) {
  LocalizationOptions scenario = PinnedStart();
  scenario.obstacles = {{Eigen::Vector2d(20.0, -20.0), 1.0},
                        {Eigen::Vector2d(-10.0, -10.0), kReach}};
  scenario.goal = {Eigen::Vector2d(20.0, 20.0), 1.0};
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    absl::StatusOr<LocalizationWorld> world = LocalizationWorld::Create(scenario, seed);
    ASSERT_TRUE(world.ok());
    absl::StatusOr<WorldStep> step = world->Step(0);
    ASSERT_TRUE(step.ok());
    EXPECT_EQ(step->outcome, EpisodeOutcome::kObstacle) << "seed " << seed;
    EXPECT_EQ(world->outcome(), EpisodeOutcome::kObstacle);
    EXPECT_EQ(world->steps(), 1);
    EXPECT_GT(step->reward, scenario.obstacle_reward - 5.0);
    EXPECT_LT(step->reward, scenario.obstacle_reward);
  }
}

// The second disc overlaps the goal: the obstacle still wins.
TEST(LocalizationWorldTest, SecondObstacleWinsOverAnOverlappingGoal) {
  LocalizationOptions scenario = PinnedStart();
  scenario.obstacles = {{Eigen::Vector2d(20.0, -20.0), 1.0},
                        {Eigen::Vector2d(-10.0, -10.0), kReach}};
  scenario.goal = {Eigen::Vector2d(-10.0, -10.0), kReach};
  absl::StatusOr<LocalizationWorld> world = LocalizationWorld::Create(scenario, 5);
  ASSERT_TRUE(world.ok());
  absl::StatusOr<WorldStep> step = world->Step(0);
  ASSERT_TRUE(step.ok());
  EXPECT_EQ(step->outcome, EpisodeOutcome::kObstacle);
}

// No obstacles at all: a start inside the canonical obstacle's disc is just
// a position, and only the step limit ends the episode.
TEST(LocalizationWorldTest, AnObstacleFreeMapEndsOnlyOnGoalOrStepLimit) {
  LocalizationOptions scenario = PinnedStart();
  scenario.initial_position_mean = Eigen::Vector2d(-5.0, -5.0);  // the canonical disc's centre
  scenario.obstacles.clear();
  scenario.goal = {Eigen::Vector2d(20.0, 20.0), 1.0};
  scenario.max_steps = 2;
  absl::StatusOr<LocalizationWorld> world = LocalizationWorld::Create(scenario, 9);
  ASSERT_TRUE(world.ok());
  absl::StatusOr<WorldStep> first = world->Step(2);  // turns in place
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(first->outcome, EpisodeOutcome::kRunning);
  absl::StatusOr<WorldStep> second = world->Step(2);
  ASSERT_TRUE(second.ok());
  EXPECT_EQ(second->outcome, EpisodeOutcome::kStepLimit);
}

TEST(LocalizationWorldTest, EndsAtTheStepLimit) {
  LocalizationOptions scenario = PinnedStart();
  scenario.goal = {Eigen::Vector2d(100.0, 100.0), 1.0};
  scenario.obstacles = {{Eigen::Vector2d(-100.0, 100.0), 1.0}};
  scenario.max_steps = 3;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    absl::StatusOr<LocalizationWorld> world = LocalizationWorld::Create(scenario, seed);
    ASSERT_TRUE(world.ok());
    for (int k = 1; k <= 3; ++k) {
      absl::StatusOr<WorldStep> step = world->Step(k % 2);
      ASSERT_TRUE(step.ok());
      EXPECT_EQ(step->outcome, k < 3 ? EpisodeOutcome::kRunning : EpisodeOutcome::kStepLimit)
          << "seed " << seed << " step " << k;
    }
    EXPECT_EQ(world->steps(), 3);
    EXPECT_TRUE(world->done());
    EXPECT_FALSE(world->Step(0).ok());
  }
}

// The simulator reads the world's scenario off the wire with the wire
// layer's conversion (the server's own); the proto → options conversion must
// keep the defaults and take every field that is set.
absl::StatusOr<LocalizationOptions> ScenarioFromSessionConfig(
    const rbplan::v1::SessionConfig& config) {
  absl::StatusOr<std::shared_ptr<const Scenario>> scenario =
      server::ScenarioFromProto(config, nullptr, "config");
  if (!scenario.ok()) return scenario.status();
  const LocalizationOptions* options = LocalizationOptionsOf(**scenario);
  if (options == nullptr) return absl::InternalError("not a localization scenario");
  return *options;
}

absl::StatusOr<LocalizationOptions> ScenarioFromProto(const rbplan::v1::LocalizationScenario& in) {
  rbplan::v1::SessionConfig config;
  *config.mutable_localization() = in;
  return ScenarioFromSessionConfig(config);
}

TEST(SimScenarioTest, EmptyConfigIsTheCanonicalScenario) {
  absl::StatusOr<LocalizationOptions> scenario =
      ScenarioFromSessionConfig(rbplan::v1::SessionConfig());
  ASSERT_TRUE(scenario.ok()) << scenario.status();
  const LocalizationOptions canonical;
  EXPECT_EQ(scenario->max_steps, canonical.max_steps);
  EXPECT_EQ(scenario->goal.center, canonical.goal.center);
  ASSERT_EQ(scenario->obstacles.size(), 1u);
  EXPECT_EQ(scenario->obstacles[0].center, Eigen::Vector2d(-5.0, -5.0));
  EXPECT_EQ(scenario->obstacles[0].radius, 2.0);
  EXPECT_EQ(scenario->guidance_clearance, canonical.guidance_clearance);
  EXPECT_EQ(scenario->landmarks.size(), canonical.landmarks.size());
  EXPECT_EQ(scenario->actions.size(), canonical.actions.size());
}

TEST(SimScenarioTest, SetFieldsReplaceTheDefaults) {
  rbplan::v1::SessionConfig config;
  rbplan::v1::LocalizationScenario& in = *config.mutable_localization();
  in.set_max_steps(3);
  in.mutable_goal()->mutable_center()->set_x(2.0);
  in.mutable_goal()->mutable_center()->set_y(-1.0);
  in.mutable_goal()->set_radius(0.5);
  rbplan::v1::Disc* far = in.add_obstacles();
  far->mutable_center()->set_x(30.0);
  far->mutable_center()->set_y(-20.0);
  far->set_radius(0.5);
  in.add_obstacles()->set_radius(4.0);  // centre takes the canonical obstacle's
  in.set_guidance_clearance(2.5);
  in.set_discount(0.9);
  in.mutable_initial_position_covariance()->set_xx(2.0);
  in.mutable_initial_position_covariance()->set_xy(0.5);
  in.mutable_initial_position_covariance()->set_yy(3.0);
  in.mutable_state_cost()->set_theta(0.5);
  rbplan::v1::LocalizationAction* stop = in.add_actions();
  stop->set_name("stop");
  absl::StatusOr<LocalizationOptions> scenario = ScenarioFromSessionConfig(config);
  ASSERT_TRUE(scenario.ok()) << scenario.status();
  EXPECT_EQ(scenario->max_steps, 3);
  EXPECT_EQ(scenario->goal.center, Eigen::Vector2d(2.0, -1.0));
  EXPECT_EQ(scenario->goal.radius, 0.5);
  ASSERT_EQ(scenario->obstacles.size(), 2u);
  EXPECT_EQ(scenario->obstacles[0].center, Eigen::Vector2d(30.0, -20.0));
  EXPECT_EQ(scenario->obstacles[0].radius, 0.5);
  EXPECT_EQ(scenario->obstacles[1].center, Eigen::Vector2d(-5.0, -5.0));
  EXPECT_EQ(scenario->obstacles[1].radius, 4.0);
  EXPECT_EQ(scenario->guidance_clearance, 2.5);
  EXPECT_EQ(scenario->discount, 0.9);
  EXPECT_EQ(scenario->initial_position_covariance(0, 1), 0.5);
  EXPECT_EQ(scenario->initial_position_covariance(1, 1), 3.0);
  EXPECT_EQ(scenario->state_cost(2), 0.5);
  EXPECT_EQ(scenario->state_cost(0), 0.01);
  ASSERT_EQ(scenario->actions.size(), 1u);
  EXPECT_EQ(scenario->actions[0].name, "stop");
}

// The deprecated single obstacle is still read, as a one-disc list whose
// unset fields are the canonical obstacle's.
TEST(SimScenarioTest, DeprecatedObstacleIsAOneDiscList) {
  rbplan::v1::LocalizationScenario in;
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
  in.mutable_obstacle()->set_radius(4.0);
#pragma GCC diagnostic pop
  absl::StatusOr<LocalizationOptions> scenario = ScenarioFromProto(in);
  ASSERT_TRUE(scenario.ok()) << scenario.status();
  ASSERT_EQ(scenario->obstacles.size(), 1u);
  EXPECT_EQ(scenario->obstacles[0].center, Eigen::Vector2d(-5.0, -5.0));
  EXPECT_EQ(scenario->obstacles[0].radius, 4.0);
}

TEST(SimScenarioTest, NoObstaclesIsAnEmptyList) {
  rbplan::v1::LocalizationScenario in;
  in.set_no_obstacles(true);
  absl::StatusOr<LocalizationOptions> scenario = ScenarioFromProto(in);
  ASSERT_TRUE(scenario.ok()) << scenario.status();
  EXPECT_TRUE(scenario->obstacles.empty());
}

TEST(SimScenarioTest, RefusesContradictoryOrBadObstacles) {
  auto error = [](const rbplan::v1::LocalizationScenario& in) {
    absl::StatusOr<LocalizationOptions> scenario = ScenarioFromProto(in);
    EXPECT_FALSE(scenario.ok());
    if (scenario.ok()) return std::string();
    EXPECT_EQ(scenario.status().code(), absl::StatusCode::kInvalidArgument);
    return std::string(scenario.status().message());
  };
  rbplan::v1::LocalizationScenario both;
  both.add_obstacles()->set_radius(1.0);
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
  both.mutable_obstacle()->set_radius(1.0);
#pragma GCC diagnostic pop
  EXPECT_EQ(error(both).rfind("config.localization.obstacle:", 0), 0u) << error(both);

  rbplan::v1::LocalizationScenario none_and_list;
  none_and_list.set_no_obstacles(true);
  none_and_list.add_obstacles();
  EXPECT_EQ(error(none_and_list).rfind("config.localization.no_obstacles:", 0), 0u);

  rbplan::v1::LocalizationScenario negative;
  for (int i = 0; i < 3; ++i) negative.add_obstacles()->set_radius(1.0);
  negative.mutable_obstacles(2)->set_radius(-1.0);
  EXPECT_EQ(error(negative).rfind("config.localization.obstacles[2].radius:", 0), 0u)
      << error(negative);

  rbplan::v1::LocalizationScenario nan_centre;
  for (int i = 0; i < 3; ++i) nan_centre.add_obstacles()->set_radius(1.0);
  nan_centre.mutable_obstacles(2)->mutable_center()->set_x(std::nan(""));
  EXPECT_EQ(error(nan_centre).rfind("config.localization.obstacles[2].center.x:", 0), 0u)
      << error(nan_centre);

  rbplan::v1::LocalizationScenario too_many;
  for (int i = 0; i <= LocalizationOptions::kMaxObstacles; ++i) too_many.add_obstacles();
  EXPECT_EQ(error(too_many).rfind("config.localization.obstacles:", 0), 0u) << error(too_many);
  too_many.mutable_obstacles()->RemoveLast();  // exactly the maximum is fine
  EXPECT_TRUE(ScenarioFromProto(too_many).ok());
}

TEST(SimScenarioTest, RefusesAnInvalidScenario) {
  rbplan::v1::SessionConfig config;
  config.mutable_localization()->set_max_steps(0);
  EXPECT_FALSE(ScenarioFromSessionConfig(config).ok());
  config.mutable_localization()->set_max_steps(5);
  config.mutable_localization()->mutable_goal()->mutable_center()->set_x(std::nan(""));
  EXPECT_FALSE(ScenarioFromSessionConfig(config).ok());
}

}  // namespace
}  // namespace rbplan::sim
