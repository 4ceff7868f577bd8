#include "server/config_conversion.h"

#include <gmock/gmock.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace rbplan::server {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

SessionLimits TestLimits() {
  SessionLimits limits;
  limits.max_particles = 20000;
  limits.workers = 2;
  limits.max_budget = absl::Seconds(10);
  return limits;
}

absl::StatusOr<SessionSettings> Convert(const v1::SessionConfig& config) {
  return SessionSettingsFromProto(config, TestLimits(), /*seed_if_unset=*/77);
}

// The message of the error for `config`, which must be INVALID_ARGUMENT.
std::string ErrorFor(const v1::SessionConfig& config) {
  absl::StatusOr<SessionSettings> settings = Convert(config);
  EXPECT_FALSE(settings.ok());
  if (settings.ok()) return "";
  EXPECT_EQ(settings.status().code(), absl::StatusCode::kInvalidArgument);
  return std::string(settings.status().message());
}

TEST(ConfigConversionTest, EmptyConfigIsTheCanonicalScenarioWithCoreDefaults) {
  absl::StatusOr<SessionSettings> settings = Convert(v1::SessionConfig());
  ASSERT_TRUE(settings.ok()) << settings.status();
  const AgentConfig defaults;
  EXPECT_EQ(settings->agent.filter, FilterKind::kRbpf);
  EXPECT_EQ(settings->agent.rbpf.num_particles, defaults.rbpf.num_particles);
  EXPECT_EQ(settings->agent.planner.algorithm, PlannerAlgorithm::kRbPomcpow);
  EXPECT_EQ(settings->agent.planner.max_iterations, defaults.planner.max_iterations);
  EXPECT_EQ(settings->agent.scenario.actions.size(), 6u);
  EXPECT_EQ(settings->agent.scenario.landmarks.size(), 4u);
  EXPECT_EQ(settings->agent.scenario.discount, 0.95);
  EXPECT_EQ(settings->agent.seed, 77u);
  EXPECT_EQ(settings->default_budget, absl::Seconds(10));  // the server's maximum
}

TEST(ConfigConversionTest, SirpfDefaultsToPomcpowAndItsOwnParticleCount) {
  v1::SessionConfig config;
  config.mutable_filter()->set_kind(v1::FILTER_KIND_SIRPF);
  absl::StatusOr<SessionSettings> settings = Convert(config);
  ASSERT_TRUE(settings.ok()) << settings.status();
  EXPECT_EQ(settings->agent.filter, FilterKind::kSirpf);
  EXPECT_EQ(settings->agent.sirpf.num_particles, SirpfOptions().num_particles);
  EXPECT_EQ(settings->agent.planner.algorithm, PlannerAlgorithm::kPomcpow);
}

TEST(ConfigConversionTest, SetFieldsReachTheAgentConfig) {
  v1::SessionConfig config;
  config.set_seed(5);
  v1::LocalizationScenario* scenario = config.mutable_localization();
  scenario->set_dt(0.5);
  scenario->set_max_steps(20);
  scenario->mutable_goal()->set_radius(2.5);  // centre keeps its default
  scenario->mutable_state_cost()->set_theta(0.3);
  scenario->set_control_noise_turn_rate_mean(0.9);
  v1::LocalizationAction* action = scenario->add_actions();
  action->set_name("creep");
  action->set_speed(0.25);
  v1::Point* landmark = scenario->add_landmarks();
  landmark->set_x(3);
  landmark->set_y(4);
  v1::FilterConfig* filter = config.mutable_filter();
  filter->set_particles(321);
  filter->set_ess_threshold(0.25);
  filter->set_resampling(v1::RESAMPLING_SCHEME_RESIDUAL);
  filter->mutable_ukf()->set_kappa(2.0);
  v1::PlannerConfig* planner = config.mutable_planner();
  planner->set_max_iterations(123);
  planner->mutable_default_budget()->set_nanos(20000000);
  planner->set_exploration_constant(7.5);
  planner->mutable_simulate_quadrature()->set_kind(v1::QUADRATURE_KIND_GAUSS_HERMITE);
  planner->mutable_simulate_quadrature()->set_order(4);
  planner->set_rollout_policy(v1::ROLLOUT_POLICY_RANDOM);
  planner->set_threads(2);

  absl::StatusOr<SessionSettings> settings = Convert(config);
  ASSERT_TRUE(settings.ok()) << settings.status();
  const AgentConfig& agent = settings->agent;
  EXPECT_EQ(agent.seed, 5u);
  EXPECT_EQ(agent.scenario.dt, 0.5);
  EXPECT_EQ(agent.scenario.max_steps, 20);
  EXPECT_EQ(agent.scenario.goal.radius, 2.5);
  EXPECT_EQ(agent.scenario.goal.center, Eigen::Vector2d(0, 0));
  EXPECT_EQ(agent.scenario.state_cost, Eigen::Vector3d(0.01, 0.01, 0.3));
  EXPECT_EQ(agent.scenario.control_noise_mean, Eigen::Vector2d(1.0, 0.9));
  ASSERT_EQ(agent.scenario.actions.size(), 1u);
  EXPECT_EQ(agent.scenario.actions[0].name, "creep");
  EXPECT_EQ(agent.scenario.actions[0].speed, 0.25);
  ASSERT_EQ(agent.scenario.landmarks.size(), 1u);
  EXPECT_EQ(agent.scenario.landmarks[0], Eigen::Vector2d(3, 4));
  EXPECT_EQ(agent.rbpf.num_particles, 321);
  EXPECT_EQ(agent.rbpf.resample_threshold, 0.25);
  EXPECT_EQ(agent.rbpf.resampling, ResamplingScheme::kResidual);
  EXPECT_EQ(agent.rbpf.ukf.kappa, 2.0);
  EXPECT_EQ(agent.rbpf.ukf.alpha, UkfOptions().alpha);
  EXPECT_EQ(agent.planner.max_iterations, 123);
  EXPECT_EQ(agent.planner.exploration_constant, 7.5);
  EXPECT_EQ(agent.planner.simulate_quadrature.kind, QuadratureKind::kGaussHermite);
  EXPECT_EQ(agent.planner.simulate_quadrature.order, 4);
  EXPECT_EQ(agent.planner.rollout_quadrature.kind, QuadratureKind::kMean);
  EXPECT_EQ(agent.planner.rollout_policy, RolloutPolicyKind::kRandom);
  EXPECT_EQ(agent.planner.threads, 2);
  EXPECT_EQ(settings->default_budget, absl::Milliseconds(20));
}

TEST(ConfigConversionTest, ResolvedConfigConvertsBackToTheSameSettings) {
  v1::SessionConfig config;
  config.mutable_filter()->set_particles(50);
  config.mutable_planner()->set_max_depth(7);
  absl::StatusOr<SessionSettings> first = Convert(config);
  ASSERT_TRUE(first.ok()) << first.status();
  const v1::SessionConfig resolved = SessionSettingsToProto(*first);
  EXPECT_TRUE(resolved.has_seed());
  EXPECT_EQ(resolved.filter().kind(), v1::FILTER_KIND_RBPF);
  EXPECT_EQ(resolved.localization().actions_size(), 6);
  absl::StatusOr<SessionSettings> second = Convert(resolved);
  ASSERT_TRUE(second.ok()) << second.status();
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(SessionSettingsToProto(*second),
                                                                 resolved));
}

TEST(ConfigConversionTest, ParticlesOverTheServerCapNameTheFieldAndTheFlag) {
  v1::SessionConfig config;
  config.mutable_filter()->set_particles(50000);
  EXPECT_EQ(ErrorFor(config),
            "session_config.filter.particles: must be <= 20000 (server --max-particles), got "
            "50000");
}

TEST(ConfigConversionTest, CoreRangeErrorsAreRewrittenToProtoPaths) {
  v1::SessionConfig zero_particles;
  zero_particles.mutable_filter()->set_particles(0);
  EXPECT_THAT(ErrorFor(zero_particles), StartsWith("session_config.filter.particles:"));

  v1::SessionConfig threshold;
  threshold.mutable_filter()->set_ess_threshold(1.5);
  EXPECT_THAT(ErrorFor(threshold), StartsWith("session_config.filter.ess_threshold:"));

  v1::SessionConfig ukf;
  ukf.mutable_filter()->mutable_ukf()->set_alpha(-1);
  EXPECT_THAT(ErrorFor(ukf), StartsWith("session_config.filter.ukf.alpha:"));

  v1::SessionConfig dt;
  dt.mutable_localization()->set_dt(std::nan(""));
  EXPECT_THAT(ErrorFor(dt), StartsWith("session_config.localization.dt:"));

  v1::SessionConfig discount;
  discount.mutable_localization()->set_discount(1.5);
  EXPECT_THAT(ErrorFor(discount), StartsWith("session_config.localization.discount:"));

  v1::SessionConfig covariance;
  covariance.mutable_localization()->mutable_initial_position_covariance()->set_xx(-1);
  EXPECT_THAT(ErrorFor(covariance),
              StartsWith("session_config.localization.initial_position_covariance:"));

  v1::SessionConfig iterations;
  iterations.mutable_planner()->set_max_iterations(0);
  EXPECT_THAT(ErrorFor(iterations), StartsWith("session_config.planner.max_iterations:"));

  v1::SessionConfig widening;
  widening.mutable_planner()->set_observation_widening_alpha(2);
  EXPECT_THAT(ErrorFor(widening), StartsWith("session_config.planner.observation_widening_alpha:"));

  v1::SessionConfig quadrature;
  quadrature.mutable_planner()->mutable_simulate_quadrature()->set_kind(
      v1::QUADRATURE_KIND_SMOLYAK);
  quadrature.mutable_planner()->mutable_simulate_quadrature()->set_order(0);
  EXPECT_THAT(ErrorFor(quadrature), StartsWith("session_config.planner.simulate_quadrature:"));
}

TEST(ConfigConversionTest, ServerSideFieldsAreChecked) {
  v1::SessionConfig threads;
  threads.mutable_planner()->set_threads(3);
  EXPECT_EQ(ErrorFor(threads),
            "session_config.planner.threads: must be <= 2 (server --workers), got 3");

  v1::SessionConfig budget;
  budget.mutable_planner()->mutable_default_budget()->set_seconds(-1);
  EXPECT_THAT(ErrorFor(budget), StartsWith("session_config.planner.default_budget: must be > 0"));

  v1::SessionConfig zero_budget;
  zero_budget.mutable_planner()->mutable_default_budget();
  EXPECT_THAT(ErrorFor(zero_budget), StartsWith("session_config.planner.default_budget:"));

  v1::SessionConfig malformed;
  malformed.mutable_planner()->mutable_default_budget()->set_seconds(1);
  malformed.mutable_planner()->mutable_default_budget()->set_nanos(-5);
  EXPECT_THAT(ErrorFor(malformed), HasSubstr("not a valid Duration"));
}

TEST(ConfigConversionTest, UnknownEnumValuesAreRefused) {
  v1::SessionConfig kind;
  kind.mutable_filter()->set_kind(static_cast<v1::FilterKind>(42));
  EXPECT_EQ(ErrorFor(kind), "session_config.filter.kind: unknown FilterKind value 42");

  v1::SessionConfig algorithm;
  algorithm.mutable_planner()->set_algorithm(static_cast<v1::PlannerAlgorithm>(9));
  EXPECT_THAT(ErrorFor(algorithm), StartsWith("session_config.planner.algorithm: unknown"));

  v1::SessionConfig resampling;
  resampling.mutable_filter()->set_resampling(static_cast<v1::ResamplingScheme>(-3));
  EXPECT_THAT(ErrorFor(resampling), StartsWith("session_config.filter.resampling: unknown"));
}

TEST(ConfigConversionTest, FieldsOfTheOtherFilterAreRefused) {
  v1::SessionConfig ukf_on_sirpf;
  ukf_on_sirpf.mutable_filter()->set_kind(v1::FILTER_KIND_SIRPF);
  ukf_on_sirpf.mutable_filter()->mutable_ukf()->set_alpha(0.5);
  EXPECT_THAT(ErrorFor(ukf_on_sirpf), StartsWith("session_config.filter.ukf: only used by"));

  v1::SessionConfig bandwidth_on_rbpf;
  bandwidth_on_rbpf.mutable_filter()->set_regularization_bandwidth(0.2);
  EXPECT_THAT(ErrorFor(bandwidth_on_rbpf),
              StartsWith("session_config.filter.regularization_bandwidth: only used by"));
}

TEST(ConfigConversionTest, RaoBlackwellizedPlannerNeedsAnRbpf) {
  v1::SessionConfig config;
  config.mutable_filter()->set_kind(v1::FILTER_KIND_SIRPF);
  config.mutable_planner()->set_algorithm(v1::PLANNER_ALGORITHM_RB_POMCPOW);
  EXPECT_THAT(ErrorFor(config), StartsWith("session_config.planner.algorithm:"));
}

TEST(ConfigConversionTest, NonFinitePointsNameTheirCoordinate) {
  v1::SessionConfig config;
  v1::Point* landmark = config.mutable_localization()->add_landmarks();
  landmark->set_x(1);
  landmark->set_y(std::numeric_limits<double>::infinity());
  EXPECT_THAT(ErrorFor(config), StartsWith("session_config.localization.landmarks[0].y:"));

  v1::SessionConfig noise;
  noise.mutable_localization()->set_control_noise_speed_mean(std::nan(""));
  EXPECT_THAT(ErrorFor(noise), StartsWith("session_config.localization.control_noise_speed_mean:"));
}

// ---- obstacles ------------------------------------------------------------

v1::Disc MakeDisc(double x, double y, double radius) {
  v1::Disc disc;
  disc.mutable_center()->set_x(x);
  disc.mutable_center()->set_y(y);
  disc.set_radius(radius);
  return disc;
}

// The deprecated single-obstacle field, set without the deprecation warning
// (-Werror) in every test that needs it.
v1::Disc* MutableDeprecatedObstacle(v1::LocalizationScenario* scenario) {
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
  return scenario->mutable_obstacle();
#pragma GCC diagnostic pop
}

bool HasDeprecatedObstacle(const v1::LocalizationScenario& scenario) {
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
  return scenario.has_obstacle();
#pragma GCC diagnostic pop
}

TEST(ConfigConversionTest, EmptyScenarioHasTheCanonicalObstacleAndSaysSoOnTheWire) {
  absl::StatusOr<SessionSettings> settings = Convert(v1::SessionConfig());
  ASSERT_TRUE(settings.ok()) << settings.status();
  ASSERT_EQ(settings->agent.scenario.obstacles.size(), 1u);
  EXPECT_EQ(settings->agent.scenario.obstacles[0].center, Eigen::Vector2d(-5, -5));
  EXPECT_EQ(settings->agent.scenario.obstacles[0].radius, 2.0);
  EXPECT_EQ(settings->agent.scenario.guidance_clearance, 1.0);
  const v1::LocalizationScenario resolved = SessionSettingsToProto(*settings).localization();
  ASSERT_EQ(resolved.obstacles_size(), 1);
  EXPECT_EQ(resolved.obstacles(0).center().x(), -5.0);
  EXPECT_EQ(resolved.obstacles(0).center().y(), -5.0);
  EXPECT_EQ(resolved.obstacles(0).radius(), 2.0);
  EXPECT_FALSE(resolved.no_obstacles());
  EXPECT_FALSE(HasDeprecatedObstacle(resolved));
  ASSERT_TRUE(resolved.has_guidance_clearance());
  EXPECT_EQ(resolved.guidance_clearance(), 1.0);
}

TEST(ConfigConversionTest, SeveralObstaclesRoundTripWireToCoreToWire) {
  v1::SessionConfig config;
  v1::LocalizationScenario* scenario = config.mutable_localization();
  *scenario->add_obstacles() = MakeDisc(-5, -5, 2);
  *scenario->add_obstacles() = MakeDisc(3.5, -7.25, 0.5);
  scenario->add_obstacles()->mutable_center()->set_x(8);  // radius: the canonical 2
  scenario->mutable_obstacles(2)->mutable_center()->set_y(1);
  scenario->add_obstacles()->set_radius(0.0);  // centre: the canonical (−5, −5)
  scenario->set_guidance_clearance(0.25);

  absl::StatusOr<SessionSettings> settings = Convert(config);
  ASSERT_TRUE(settings.ok()) << settings.status();
  const std::vector<Disc>& obstacles = settings->agent.scenario.obstacles;
  ASSERT_EQ(obstacles.size(), 4u);
  EXPECT_EQ(obstacles[0].center, Eigen::Vector2d(-5, -5));
  EXPECT_EQ(obstacles[0].radius, 2.0);
  EXPECT_EQ(obstacles[1].center, Eigen::Vector2d(3.5, -7.25));
  EXPECT_EQ(obstacles[1].radius, 0.5);
  EXPECT_EQ(obstacles[2].center, Eigen::Vector2d(8, 1));
  EXPECT_EQ(obstacles[2].radius, 2.0);
  EXPECT_EQ(obstacles[3].center, Eigen::Vector2d(-5, -5));
  EXPECT_EQ(obstacles[3].radius, 0.0);
  EXPECT_EQ(settings->agent.scenario.guidance_clearance, 0.25);

  // Back to the wire: every disc in full, in order, in the list only.
  const v1::SessionConfig resolved = SessionSettingsToProto(*settings);
  const v1::LocalizationScenario& wire = resolved.localization();
  EXPECT_FALSE(HasDeprecatedObstacle(wire));
  EXPECT_FALSE(wire.no_obstacles());
  EXPECT_EQ(wire.guidance_clearance(), 0.25);
  const double expected[4][3] = {{-5, -5, 2}, {3.5, -7.25, 0.5}, {8, 1, 2}, {-5, -5, 0}};
  ASSERT_EQ(wire.obstacles_size(), 4);
  for (int i = 0; i < 4; ++i) {
    SCOPED_TRACE(i);
    ASSERT_TRUE(wire.obstacles(i).has_center());
    ASSERT_TRUE(wire.obstacles(i).has_radius());
    EXPECT_EQ(wire.obstacles(i).center().x(), expected[i][0]);
    EXPECT_EQ(wire.obstacles(i).center().y(), expected[i][1]);
    EXPECT_EQ(wire.obstacles(i).radius(), expected[i][2]);
  }
  // And the resolved config reads back to the same discs.
  absl::StatusOr<SessionSettings> again = Convert(resolved);
  ASSERT_TRUE(again.ok()) << again.status();
  ASSERT_EQ(again->agent.scenario.obstacles.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(again->agent.scenario.obstacles[i].center, obstacles[i].center);
    EXPECT_EQ(again->agent.scenario.obstacles[i].radius, obstacles[i].radius);
  }
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(SessionSettingsToProto(*again),
                                                                 resolved));
}

TEST(ConfigConversionTest, DeprecatedObstacleAloneIsAOneDiscList) {
  v1::SessionConfig config;
  MutableDeprecatedObstacle(config.mutable_localization())->set_radius(4.0);  // centre: default
  absl::StatusOr<SessionSettings> settings = Convert(config);
  ASSERT_TRUE(settings.ok()) << settings.status();
  ASSERT_EQ(settings->agent.scenario.obstacles.size(), 1u);
  EXPECT_EQ(settings->agent.scenario.obstacles[0].center, Eigen::Vector2d(-5, -5));
  EXPECT_EQ(settings->agent.scenario.obstacles[0].radius, 4.0);
  // The resolved config uses the list, never the deprecated field.
  const v1::LocalizationScenario resolved = SessionSettingsToProto(*settings).localization();
  EXPECT_FALSE(HasDeprecatedObstacle(resolved));
  ASSERT_EQ(resolved.obstacles_size(), 1);
  EXPECT_EQ(resolved.obstacles(0).radius(), 4.0);
  EXPECT_EQ(resolved.obstacles(0).center().x(), -5.0);

  v1::SessionConfig moved;
  *MutableDeprecatedObstacle(moved.mutable_localization()) = MakeDisc(1, 2, 0.5);
  absl::StatusOr<SessionSettings> moved_settings = Convert(moved);
  ASSERT_TRUE(moved_settings.ok()) << moved_settings.status();
  ASSERT_EQ(moved_settings->agent.scenario.obstacles.size(), 1u);
  EXPECT_EQ(moved_settings->agent.scenario.obstacles[0].center, Eigen::Vector2d(1, 2));
  EXPECT_EQ(moved_settings->agent.scenario.obstacles[0].radius, 0.5);

  v1::SessionConfig bad;
  MutableDeprecatedObstacle(bad.mutable_localization())->set_radius(-1.0);
  EXPECT_THAT(ErrorFor(bad), StartsWith("session_config.localization.obstacle.radius:"));
}

TEST(ConfigConversionTest, DeprecatedObstacleAndObstaclesTogetherAreRefused) {
  v1::SessionConfig config;
  MutableDeprecatedObstacle(config.mutable_localization())->set_radius(1.0);
  *config.mutable_localization()->add_obstacles() = MakeDisc(0, 5, 1);
  const std::string error = ErrorFor(config);
  EXPECT_THAT(error, StartsWith("session_config.localization.obstacle:"));
  EXPECT_THAT(error, HasSubstr("obstacles"));
}

TEST(ConfigConversionTest, NoObstaclesIsAnObstacleFreeMap) {
  v1::SessionConfig config;
  config.mutable_localization()->set_no_obstacles(true);
  absl::StatusOr<SessionSettings> settings = Convert(config);
  ASSERT_TRUE(settings.ok()) << settings.status();
  EXPECT_TRUE(settings->agent.scenario.obstacles.empty());
  const v1::SessionConfig resolved = SessionSettingsToProto(*settings);
  EXPECT_TRUE(resolved.localization().no_obstacles());
  EXPECT_EQ(resolved.localization().obstacles_size(), 0);
  EXPECT_FALSE(HasDeprecatedObstacle(resolved.localization()));
  // Read back, it is still obstacle-free (not the canonical obstacle).
  absl::StatusOr<SessionSettings> again = Convert(resolved);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_TRUE(again->agent.scenario.obstacles.empty());

  // An obstacle list cleared in the core (not from the wire) says so too.
  SessionSettings core_side = *Convert(v1::SessionConfig());
  core_side.agent.scenario.obstacles.clear();
  EXPECT_TRUE(SessionSettingsToProto(core_side).localization().no_obstacles());
}

TEST(ConfigConversionTest, NoObstaclesWithObstaclesIsRefused) {
  v1::SessionConfig with_list;
  with_list.mutable_localization()->set_no_obstacles(true);
  *with_list.mutable_localization()->add_obstacles() = MakeDisc(0, 5, 1);
  EXPECT_THAT(ErrorFor(with_list), StartsWith("session_config.localization.no_obstacles:"));

  v1::SessionConfig with_deprecated;
  with_deprecated.mutable_localization()->set_no_obstacles(true);
  MutableDeprecatedObstacle(with_deprecated.mutable_localization())->set_radius(1.0);
  EXPECT_THAT(ErrorFor(with_deprecated), StartsWith("session_config.localization.no_obstacles:"));
}

TEST(ConfigConversionTest, BadObstacleNamesItsIndex) {
  auto three_good = [] {
    v1::SessionConfig config;
    for (int i = 0; i < 3; ++i) {
      *config.mutable_localization()->add_obstacles() = MakeDisc(4.0 * i, 6, 1);
    }
    return config;
  };
  ASSERT_TRUE(Convert(three_good()).ok());

  v1::SessionConfig negative = three_good();
  negative.mutable_localization()->mutable_obstacles(2)->set_radius(-0.5);
  EXPECT_THAT(ErrorFor(negative), StartsWith("session_config.localization.obstacles[2].radius:"));

  v1::SessionConfig infinite = three_good();
  infinite.mutable_localization()->mutable_obstacles(2)->set_radius(
      std::numeric_limits<double>::infinity());
  EXPECT_THAT(ErrorFor(infinite), StartsWith("session_config.localization.obstacles[2].radius:"));

  v1::SessionConfig nan_radius = three_good();
  nan_radius.mutable_localization()->mutable_obstacles(2)->set_radius(std::nan(""));
  EXPECT_THAT(ErrorFor(nan_radius), StartsWith("session_config.localization.obstacles[2].radius:"));

  v1::SessionConfig nan_centre = three_good();
  nan_centre.mutable_localization()->mutable_obstacles(2)->mutable_center()->set_y(std::nan(""));
  EXPECT_THAT(ErrorFor(nan_centre),
              StartsWith("session_config.localization.obstacles[2].center.y:"));
}

TEST(ConfigConversionTest, AtMost64Obstacles) {
  v1::SessionConfig config;
  for (int i = 0; i < 64; ++i) {
    *config.mutable_localization()->add_obstacles() = MakeDisc(10.0 + i, 20, 0.25);
  }
  absl::StatusOr<SessionSettings> settings = Convert(config);
  ASSERT_TRUE(settings.ok()) << settings.status();
  EXPECT_EQ(settings->agent.scenario.obstacles.size(), 64u);

  *config.mutable_localization()->add_obstacles() = MakeDisc(0, 20, 0.25);
  const std::string error = ErrorFor(config);
  EXPECT_THAT(error, StartsWith("session_config.localization.obstacles:"));
  EXPECT_THAT(error, HasSubstr("64"));
  EXPECT_THAT(error, HasSubstr("65"));
}

TEST(ConfigConversionTest, GuidanceClearanceIsReadAndRangeChecked) {
  v1::SessionConfig zero;
  zero.mutable_localization()->set_guidance_clearance(0.0);
  absl::StatusOr<SessionSettings> settings = Convert(zero);
  ASSERT_TRUE(settings.ok()) << settings.status();
  EXPECT_EQ(settings->agent.scenario.guidance_clearance, 0.0);

  v1::SessionConfig negative;
  negative.mutable_localization()->set_guidance_clearance(-1.0);
  EXPECT_THAT(ErrorFor(negative), StartsWith("session_config.localization.guidance_clearance:"));

  v1::SessionConfig nan;
  nan.mutable_localization()->set_guidance_clearance(std::nan(""));
  EXPECT_THAT(ErrorFor(nan), StartsWith("session_config.localization.guidance_clearance:"));
}

TEST(ConfigConversionTest, FieldPathPrefixIsTheCallersChoice) {
  v1::SessionConfig config;
  config.mutable_filter()->set_particles(-1);
  absl::StatusOr<SessionSettings> settings =
      SessionSettingsFromProto(config, TestLimits(), 1, "start.create.session_config");
  ASSERT_FALSE(settings.ok());
  EXPECT_THAT(std::string(settings.status().message()),
              StartsWith("start.create.session_config.filter."));
}

}  // namespace
}  // namespace rbplan::server
