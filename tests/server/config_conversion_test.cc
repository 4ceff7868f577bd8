#include "wire/config_conversion.h"

#include <gmock/gmock.h>
#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "core/models/localization/localization_scenario.h"
#include "server/admission/session_limits.h"

namespace rbplan::server {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;

SessionLimits TestLimits() {
  SessionLimits limits;
  limits.max_particles = 20000;
  limits.workers = 2;
  limits.max_budget = absl::Seconds(10);
  return limits;
}

// The localization options a config resolved to.
const LocalizationOptions& Localization(const AgentConfig& agent) {
  return *LocalizationOptionsOf(agent);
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
  EXPECT_EQ(Localization(settings->agent).actions.size(), 6u);
  EXPECT_EQ(Localization(settings->agent).landmarks.size(), 4u);
  EXPECT_EQ(Localization(settings->agent).discount, 0.95);
  EXPECT_EQ(settings->agent.seed, 77u);
  // The budget rule: no iteration cap, and the server's --default-budget.
  EXPECT_EQ(settings->iteration_cap, 0);
  EXPECT_EQ(settings->default_budget, SessionLimits().default_budget);
  EXPECT_EQ(settings->default_budget, absl::Milliseconds(100));
}

TEST(ConfigConversionTest, DefaultBudgetIsTheServerDefaultAtMostItsMaximum) {
  SessionLimits limits = TestLimits();
  limits.default_budget = absl::Milliseconds(300);
  limits.max_budget = absl::Milliseconds(40);
  absl::StatusOr<SessionSettings> settings =
      SessionSettingsFromProto(v1::SessionConfig(), limits, 1);
  ASSERT_TRUE(settings.ok()) << settings.status();
  EXPECT_EQ(settings->default_budget, absl::Milliseconds(40));
  limits.max_budget = absl::Seconds(1);
  settings = SessionSettingsFromProto(v1::SessionConfig(), limits, 1);
  ASSERT_TRUE(settings.ok()) << settings.status();
  EXPECT_EQ(settings->default_budget, absl::Milliseconds(300));
}

TEST(ConfigConversionTest, IterationCapZeroIsNoneAndAPositiveCapIsKept) {
  v1::SessionConfig none;
  none.mutable_planner()->set_max_iterations(0);
  absl::StatusOr<SessionSettings> uncapped = Convert(none);
  ASSERT_TRUE(uncapped.ok()) << uncapped.status();
  EXPECT_EQ(uncapped->iteration_cap, 0);
  EXPECT_EQ(SessionSettingsToProto(*uncapped).planner().max_iterations(), 0);

  v1::SessionConfig capped;
  capped.mutable_planner()->set_max_iterations(75);
  absl::StatusOr<SessionSettings> settings = Convert(capped);
  ASSERT_TRUE(settings.ok()) << settings.status();
  EXPECT_EQ(settings->iteration_cap, 75);
  EXPECT_EQ(settings->agent.planner.max_iterations, 75);
  EXPECT_EQ(SessionSettingsToProto(*settings).planner().max_iterations(), 75);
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
  EXPECT_EQ(Localization(agent).dt, 0.5);
  EXPECT_EQ(Localization(agent).max_steps, 20);
  EXPECT_EQ(Localization(agent).goal.radius, 2.5);
  EXPECT_EQ(Localization(agent).goal.center, Eigen::Vector2d(0, 0));
  EXPECT_EQ(Localization(agent).state_cost, Eigen::Vector3d(0.01, 0.01, 0.3));
  EXPECT_EQ(Localization(agent).control_noise_mean, Eigen::Vector2d(1.0, 0.9));
  ASSERT_EQ(Localization(agent).actions.size(), 1u);
  EXPECT_EQ(Localization(agent).actions[0].name, "creep");
  EXPECT_EQ(Localization(agent).actions[0].speed, 0.25);
  ASSERT_EQ(Localization(agent).landmarks.size(), 1u);
  EXPECT_EQ(Localization(agent).landmarks[0], Eigen::Vector2d(3, 4));
  EXPECT_EQ(agent.rbpf.num_particles, 321);
  EXPECT_EQ(agent.rbpf.resample_threshold, 0.25);
  EXPECT_EQ(agent.rbpf.resampling, ResamplingScheme::kResidual);
  EXPECT_EQ(agent.rbpf.ukf.kappa, 2.0);
  EXPECT_EQ(agent.rbpf.ukf.alpha, UkfOptions().alpha);
  EXPECT_EQ(agent.planner.max_iterations, 123);
  EXPECT_EQ(agent.planner.exploration_constant, 7.5);
  EXPECT_EQ(agent.planner.simulate_quadrature.kind, QuadratureKind::kGaussHermite);
  EXPECT_EQ(agent.planner.simulate_quadrature.order, 4);
  // Unset: the default rule (being tuned, so read from the core).
  EXPECT_EQ(agent.planner.rollout_quadrature.ToString(),
            PlannerOptions().rollout_quadrature.ToString());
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

TEST(ConfigConversionTest, UkfRelinearizationFieldsReachTheFilterAndComeBack) {
  absl::StatusOr<SessionSettings> defaults = Convert(v1::SessionConfig());
  ASSERT_TRUE(defaults.ok()) << defaults.status();
  const v1::UkfConfig resolved_defaults = SessionSettingsToProto(*defaults).filter().ukf();
  EXPECT_EQ(resolved_defaults.max_relinearizations(), UkfOptions().max_relinearizations);
  EXPECT_EQ(resolved_defaults.relinearization_trigger(), UkfOptions().relinearization_trigger);
  EXPECT_EQ(resolved_defaults.relinearization_tolerance(),
            UkfOptions().relinearization_tolerance);

  v1::SessionConfig config;
  v1::UkfConfig* ukf = config.mutable_filter()->mutable_ukf();
  ukf->set_max_relinearizations(0);
  ukf->set_relinearization_trigger(0.25);
  ukf->set_relinearization_tolerance(0.01);
  absl::StatusOr<SessionSettings> settings = Convert(config);
  ASSERT_TRUE(settings.ok()) << settings.status();
  EXPECT_EQ(settings->agent.rbpf.ukf.max_relinearizations, 0);
  EXPECT_EQ(settings->agent.rbpf.ukf.relinearization_trigger, 0.25);
  EXPECT_EQ(settings->agent.rbpf.ukf.relinearization_tolerance, 0.01);
  const v1::UkfConfig resolved = SessionSettingsToProto(*settings).filter().ukf();
  ASSERT_TRUE(resolved.has_max_relinearizations());
  EXPECT_EQ(resolved.max_relinearizations(), 0);
  EXPECT_EQ(resolved.relinearization_trigger(), 0.25);
  EXPECT_EQ(resolved.relinearization_tolerance(), 0.01);

  v1::SessionConfig negative;
  negative.mutable_filter()->mutable_ukf()->set_max_relinearizations(-1);
  EXPECT_THAT(ErrorFor(negative), StartsWith("session_config.filter.ukf.max_relinearizations:"));
  v1::SessionConfig trigger;
  trigger.mutable_filter()->mutable_ukf()->set_relinearization_trigger(std::nan(""));
  EXPECT_THAT(ErrorFor(trigger), StartsWith("session_config.filter.ukf.relinearization_trigger:"));
  v1::SessionConfig tolerance;
  tolerance.mutable_filter()->mutable_ukf()->set_relinearization_tolerance(0.0);
  EXPECT_THAT(ErrorFor(tolerance),
              StartsWith("session_config.filter.ukf.relinearization_tolerance:"));
}

TEST(ConfigConversionTest, ParticlesOverTheServerCapNameTheFieldAndTheFlag) {
  v1::SessionConfig config;
  config.mutable_filter()->set_particles(50000);
  EXPECT_EQ(ErrorFor(config),
            "session_config.filter.particles: must be <= 20000 (server --max-particles), got "
            "50000");
  // Too few: the range stated is this server's, not the core's [1, 1000000].
  for (const int particles : {0, -3}) {
    v1::SessionConfig few;
    few.mutable_filter()->set_particles(particles);
    EXPECT_EQ(ErrorFor(few),
              absl::StrCat("session_config.filter.particles: must be in [1, 20000] (server "
                           "--max-particles), got ",
                           particles));
  }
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
  iterations.mutable_planner()->set_max_iterations(-3);
  EXPECT_THAT(ErrorFor(iterations),
              StartsWith("session_config.planner.max_iterations: must be >= 0 (0: no cap)"));
  iterations.mutable_planner()->set_max_iterations(PlannerOptions::kMaxIterations + 1);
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

  // One past the last value of each planner enum: a newer client's value
  // this server does not know is refused, not read as the default.
  v1::SessionConfig policy;
  policy.mutable_planner()->set_rollout_policy(static_cast<v1::RolloutPolicy>(4));
  EXPECT_EQ(ErrorFor(policy),
            "session_config.planner.rollout_policy: unknown RolloutPolicy value 4");

  v1::SessionConfig leaf;
  leaf.mutable_planner()->set_leaf_value(static_cast<v1::LeafValue>(4));
  EXPECT_EQ(ErrorFor(leaf), "session_config.planner.leaf_value: unknown LeafValue value 4");

  v1::SessionConfig negative_leaf;
  negative_leaf.mutable_planner()->set_leaf_value(static_cast<v1::LeafValue>(-1));
  EXPECT_EQ(ErrorFor(negative_leaf),
            "session_config.planner.leaf_value: unknown LeafValue value -1");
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
  ASSERT_EQ(Localization(settings->agent).obstacles.size(), 1u);
  EXPECT_EQ(Localization(settings->agent).obstacles[0].center, Eigen::Vector2d(-5, -5));
  EXPECT_EQ(Localization(settings->agent).obstacles[0].radius, 2.0);
  EXPECT_EQ(Localization(settings->agent).guidance_clearance, 1.0);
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
  const std::vector<Disc>& obstacles = Localization(settings->agent).obstacles;
  ASSERT_EQ(obstacles.size(), 4u);
  EXPECT_EQ(obstacles[0].center, Eigen::Vector2d(-5, -5));
  EXPECT_EQ(obstacles[0].radius, 2.0);
  EXPECT_EQ(obstacles[1].center, Eigen::Vector2d(3.5, -7.25));
  EXPECT_EQ(obstacles[1].radius, 0.5);
  EXPECT_EQ(obstacles[2].center, Eigen::Vector2d(8, 1));
  EXPECT_EQ(obstacles[2].radius, 2.0);
  EXPECT_EQ(obstacles[3].center, Eigen::Vector2d(-5, -5));
  EXPECT_EQ(obstacles[3].radius, 0.0);
  EXPECT_EQ(Localization(settings->agent).guidance_clearance, 0.25);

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
  ASSERT_EQ(Localization(again->agent).obstacles.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(Localization(again->agent).obstacles[i].center, obstacles[i].center);
    EXPECT_EQ(Localization(again->agent).obstacles[i].radius, obstacles[i].radius);
  }
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(SessionSettingsToProto(*again),
                                                                 resolved));
}

TEST(ConfigConversionTest, DeprecatedObstacleAloneIsAOneDiscList) {
  v1::SessionConfig config;
  MutableDeprecatedObstacle(config.mutable_localization())->set_radius(4.0);  // centre: default
  absl::StatusOr<SessionSettings> settings = Convert(config);
  ASSERT_TRUE(settings.ok()) << settings.status();
  ASSERT_EQ(Localization(settings->agent).obstacles.size(), 1u);
  EXPECT_EQ(Localization(settings->agent).obstacles[0].center, Eigen::Vector2d(-5, -5));
  EXPECT_EQ(Localization(settings->agent).obstacles[0].radius, 4.0);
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
  ASSERT_EQ(Localization(moved_settings->agent).obstacles.size(), 1u);
  EXPECT_EQ(Localization(moved_settings->agent).obstacles[0].center, Eigen::Vector2d(1, 2));
  EXPECT_EQ(Localization(moved_settings->agent).obstacles[0].radius, 0.5);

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
  EXPECT_TRUE(Localization(settings->agent).obstacles.empty());
  const v1::SessionConfig resolved = SessionSettingsToProto(*settings);
  EXPECT_TRUE(resolved.localization().no_obstacles());
  EXPECT_EQ(resolved.localization().obstacles_size(), 0);
  EXPECT_FALSE(HasDeprecatedObstacle(resolved.localization()));
  // Read back, it is still obstacle-free (not the canonical obstacle).
  absl::StatusOr<SessionSettings> again = Convert(resolved);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_TRUE(Localization(again->agent).obstacles.empty());

  // An obstacle list cleared in the core (not from the wire) says so too.
  SessionSettings core_side = *Convert(v1::SessionConfig());
  LocalizationOptions cleared = Localization(core_side.agent);
  cleared.obstacles.clear();
  core_side.agent.scenario = MakeLocalizationScenario(cleared);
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
  EXPECT_EQ(Localization(settings->agent).obstacles.size(), 64u);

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
  EXPECT_EQ(Localization(settings->agent).guidance_clearance, 0.0);

  v1::SessionConfig negative;
  negative.mutable_localization()->set_guidance_clearance(-1.0);
  EXPECT_THAT(ErrorFor(negative), StartsWith("session_config.localization.guidance_clearance:"));

  v1::SessionConfig nan;
  nan.mutable_localization()->set_guidance_clearance(std::nan(""));
  EXPECT_THAT(ErrorFor(nan), StartsWith("session_config.localization.guidance_clearance:"));
}

// ---- planner: leaf value, rollout policy, survival, presets ---------------

// What the resolved config must say for each core value. Written out here
// rather than taken from config_to_proto.cc, so that a wrong mapping there
// fails.
v1::RolloutPolicy ExpectedWirePolicy(RolloutPolicyKind kind) {
  switch (kind) {
    case RolloutPolicyKind::kRandom:
      return v1::ROLLOUT_POLICY_RANDOM;
    case RolloutPolicyKind::kHeuristic:
      return v1::ROLLOUT_POLICY_HEURISTIC;
    case RolloutPolicyKind::kGuided:
      return v1::ROLLOUT_POLICY_GUIDED;
  }
  ADD_FAILURE() << "unknown RolloutPolicyKind " << static_cast<int>(kind);
  return v1::ROLLOUT_POLICY_UNSPECIFIED;
}

v1::LeafValue ExpectedWireLeafValue(LeafValueKind kind) {
  switch (kind) {
    case LeafValueKind::kRollout:
      return v1::LEAF_VALUE_ROLLOUT;
    case LeafValueKind::kZero:
      return v1::LEAF_VALUE_ZERO;
    case LeafValueKind::kHeuristic:
      return v1::LEAF_VALUE_HEURISTIC;
  }
  ADD_FAILURE() << "unknown LeafValueKind " << static_cast<int>(kind);
  return v1::LEAF_VALUE_UNSPECIFIED;
}

// Every field of PlannerOptions that a preset sets (all but the algorithm).
void ExpectSamePlannerKnobs(const PlannerOptions& actual, const PlannerOptions& expected) {
  EXPECT_EQ(actual.max_iterations, expected.max_iterations);
  EXPECT_EQ(actual.max_depth, expected.max_depth);
  EXPECT_EQ(actual.exploration_constant, expected.exploration_constant);
  EXPECT_EQ(actual.action_widening_k, expected.action_widening_k);
  EXPECT_EQ(actual.action_widening_alpha, expected.action_widening_alpha);
  EXPECT_EQ(actual.observation_widening_k, expected.observation_widening_k);
  EXPECT_EQ(actual.observation_widening_alpha, expected.observation_widening_alpha);
  EXPECT_EQ(actual.discount_epsilon, expected.discount_epsilon);
  EXPECT_EQ(actual.simulate_quadrature.ToString(), expected.simulate_quadrature.ToString());
  EXPECT_EQ(actual.rollout_quadrature.ToString(), expected.rollout_quadrature.ToString());
  EXPECT_EQ(actual.rollout_policy, expected.rollout_policy);
  EXPECT_EQ(actual.leaf_value, expected.leaf_value);
  EXPECT_EQ(actual.condition_on_survival, expected.condition_on_survival);
  EXPECT_EQ(actual.max_rollout_depth, expected.max_rollout_depth);
  EXPECT_EQ(actual.observation_key_resolution, expected.observation_key_resolution);
  EXPECT_EQ(actual.threads, expected.threads);
}

bool SamePlannerKnobs(const PlannerOptions& a, const PlannerOptions& b) {
  return a.max_iterations == b.max_iterations && a.max_depth == b.max_depth &&
         a.exploration_constant == b.exploration_constant &&
         a.action_widening_k == b.action_widening_k &&
         a.action_widening_alpha == b.action_widening_alpha &&
         a.observation_widening_k == b.observation_widening_k &&
         a.observation_widening_alpha == b.observation_widening_alpha &&
         a.discount_epsilon == b.discount_epsilon &&
         a.simulate_quadrature.ToString() == b.simulate_quadrature.ToString() &&
         a.rollout_quadrature.ToString() == b.rollout_quadrature.ToString() &&
         a.rollout_policy == b.rollout_policy && a.leaf_value == b.leaf_value &&
         a.condition_on_survival == b.condition_on_survival &&
         a.max_rollout_depth == b.max_rollout_depth &&
         a.observation_key_resolution == b.observation_key_resolution && a.threads == b.threads;
}

PlannerOptions PaperPreset() {
  absl::StatusOr<PlannerOptions> paper = PlannerPreset("paper");
  EXPECT_TRUE(paper.ok()) << paper.status();
  return paper.ok() ? *paper : PlannerOptions();
}

// Resolved → settings → resolved again is the identity.
void ExpectResolvedReadsBack(const v1::SessionConfig& resolved) {
  absl::StatusOr<SessionSettings> again = Convert(resolved);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_TRUE(
      google::protobuf::util::MessageDifferencer::Equals(SessionSettingsToProto(*again), resolved))
      << SessionSettingsToProto(*again).planner().DebugString() << "\nvs\n"
      << resolved.planner().DebugString();
}

TEST(PlannerConfigConversionTest, EmptyPlannerResolvesToTheCoreDefaultsSpelledOut) {
  absl::StatusOr<SessionSettings> settings = Convert(v1::SessionConfig());
  ASSERT_TRUE(settings.ok()) << settings.status();
  const PlannerOptions defaults;
  ExpectSamePlannerKnobs(settings->agent.planner, defaults);
  const v1::PlannerConfig resolved = SessionSettingsToProto(*settings).planner();
  EXPECT_EQ(resolved.rollout_policy(), ExpectedWirePolicy(defaults.rollout_policy));
  EXPECT_EQ(resolved.leaf_value(), ExpectedWireLeafValue(defaults.leaf_value));
  ASSERT_TRUE(resolved.has_condition_on_survival());
  EXPECT_EQ(resolved.condition_on_survival(), defaults.condition_on_survival);
  EXPECT_EQ(resolved.preset(), "");
  EXPECT_EQ(resolved.max_iterations(), 0);  // the defaults set no cap
  EXPECT_EQ(resolved.exploration_constant(), defaults.exploration_constant);
}

TEST(PlannerConfigConversionTest, EveryRolloutPolicyRoundTripsWireToCoreToWire) {
  const std::pair<v1::RolloutPolicy, RolloutPolicyKind> cases[] = {
      {v1::ROLLOUT_POLICY_RANDOM, RolloutPolicyKind::kRandom},
      {v1::ROLLOUT_POLICY_HEURISTIC, RolloutPolicyKind::kHeuristic},
      {v1::ROLLOUT_POLICY_GUIDED, RolloutPolicyKind::kGuided},
  };
  for (const auto& [wire, core] : cases) {
    SCOPED_TRACE(v1::RolloutPolicy_Name(wire));
    v1::SessionConfig config;
    config.mutable_planner()->set_rollout_policy(wire);
    absl::StatusOr<SessionSettings> settings = Convert(config);
    ASSERT_TRUE(settings.ok()) << settings.status();
    EXPECT_EQ(settings->agent.planner.rollout_policy, core);
    const v1::SessionConfig resolved = SessionSettingsToProto(*settings);
    EXPECT_EQ(resolved.planner().rollout_policy(), wire);
    ExpectResolvedReadsBack(resolved);
  }
}

TEST(PlannerConfigConversionTest, EveryQuadratureKindRoundTripsWireToCoreToWire) {
  struct Case {
    v1::QuadratureKind wire;
    QuadratureKind core;
    int order;
  };
  const Case cases[] = {
      {v1::QUADRATURE_KIND_MEAN, QuadratureKind::kMean, 1},
      {v1::QUADRATURE_KIND_MONTE_CARLO, QuadratureKind::kMonteCarlo, 16},
      {v1::QUADRATURE_KIND_GAUSS_HERMITE, QuadratureKind::kGaussHermite, 4},
      {v1::QUADRATURE_KIND_SMOLYAK, QuadratureKind::kSmolyak, 2},
      {v1::QUADRATURE_KIND_CUBATURE, QuadratureKind::kCubature, 1},
      {v1::QUADRATURE_KIND_AUTO, QuadratureKind::kAuto, 5},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(v1::QuadratureKind_Name(c.wire));
    v1::SessionConfig config;
    config.mutable_planner()->mutable_simulate_quadrature()->set_kind(c.wire);
    config.mutable_planner()->mutable_simulate_quadrature()->set_order(c.order);
    absl::StatusOr<SessionSettings> settings = Convert(config);
    ASSERT_TRUE(settings.ok()) << settings.status();
    EXPECT_EQ(settings->agent.planner.simulate_quadrature.kind, c.core);
    const v1::SessionConfig resolved = SessionSettingsToProto(*settings);
    EXPECT_EQ(resolved.planner().simulate_quadrature().kind(), c.wire);
    ExpectResolvedReadsBack(resolved);
  }
  // The default of both rules is auto, spelled out.
  const v1::SessionConfig defaults = SessionSettingsToProto(*Convert(v1::SessionConfig()));
  EXPECT_EQ(defaults.planner().simulate_quadrature().kind(), v1::QUADRATURE_KIND_AUTO);
  EXPECT_EQ(defaults.planner().simulate_quadrature().order(), 3);
  EXPECT_EQ(defaults.planner().rollout_quadrature().kind(), v1::QUADRATURE_KIND_AUTO);
  EXPECT_EQ(defaults.planner().rollout_quadrature().order(), 2);
}

TEST(PlannerConfigConversionTest, EveryLeafValueRoundTripsWireToCoreToWire) {
  const std::pair<v1::LeafValue, LeafValueKind> cases[] = {
      {v1::LEAF_VALUE_ROLLOUT, LeafValueKind::kRollout},
      {v1::LEAF_VALUE_ZERO, LeafValueKind::kZero},
      {v1::LEAF_VALUE_HEURISTIC, LeafValueKind::kHeuristic},
  };
  for (const auto& [wire, core] : cases) {
    SCOPED_TRACE(v1::LeafValue_Name(wire));
    v1::SessionConfig config;
    config.mutable_planner()->set_leaf_value(wire);
    absl::StatusOr<SessionSettings> settings = Convert(config);
    ASSERT_TRUE(settings.ok()) << settings.status();
    EXPECT_EQ(settings->agent.planner.leaf_value, core);
    const v1::SessionConfig resolved = SessionSettingsToProto(*settings);
    EXPECT_EQ(resolved.planner().leaf_value(), wire);
    ExpectResolvedReadsBack(resolved);
  }
}

TEST(PlannerConfigConversionTest, ConditionOnSurvivalRoundTripsBothWays) {
  for (const bool value : {false, true}) {
    SCOPED_TRACE(value);
    v1::SessionConfig config;
    config.mutable_planner()->set_condition_on_survival(value);
    absl::StatusOr<SessionSettings> settings = Convert(config);
    ASSERT_TRUE(settings.ok()) << settings.status();
    EXPECT_EQ(settings->agent.planner.condition_on_survival, value);
    const v1::SessionConfig resolved = SessionSettingsToProto(*settings);
    ASSERT_TRUE(resolved.planner().has_condition_on_survival());
    EXPECT_EQ(resolved.planner().condition_on_survival(), value);
    ExpectResolvedReadsBack(resolved);
  }
}

TEST(PlannerConfigConversionTest, PaperPresetGivesThePapersConfiguration) {
  const PlannerOptions paper = PaperPreset();
  // Otherwise this test could not tell a preset applied from one ignored.
  ASSERT_FALSE(SamePlannerKnobs(paper, PlannerOptions()))
      << "the paper preset equals the defaults; this test needs them to differ";
  v1::SessionConfig config;
  config.mutable_planner()->set_preset("paper");
  absl::StatusOr<SessionSettings> settings = Convert(config);
  ASSERT_TRUE(settings.ok()) << settings.status();
  ExpectSamePlannerKnobs(settings->agent.planner, paper);
  // The algorithm is not the preset's: unset, it follows the filter.
  EXPECT_EQ(settings->agent.planner.algorithm, PlannerAlgorithm::kRbPomcpow);
  v1::SessionConfig sirpf = config;
  sirpf.mutable_filter()->set_kind(v1::FILTER_KIND_SIRPF);
  absl::StatusOr<SessionSettings> sirpf_settings = Convert(sirpf);
  ASSERT_TRUE(sirpf_settings.ok()) << sirpf_settings.status();
  EXPECT_EQ(sirpf_settings->agent.planner.algorithm, PlannerAlgorithm::kPomcpow);
  ExpectSamePlannerKnobs(sirpf_settings->agent.planner, paper);

  // The resolved config spells the values out and names no preset, and it
  // reads back to the same settings.
  const v1::SessionConfig resolved = SessionSettingsToProto(*settings);
  const v1::PlannerConfig& wire = resolved.planner();
  EXPECT_EQ(wire.preset(), "");
  EXPECT_EQ(wire.max_iterations(), paper.max_iterations);
  EXPECT_EQ(wire.exploration_constant(), paper.exploration_constant);
  EXPECT_EQ(wire.action_widening_k(), paper.action_widening_k);
  EXPECT_EQ(wire.action_widening_alpha(), paper.action_widening_alpha);
  EXPECT_EQ(wire.observation_widening_k(), paper.observation_widening_k);
  EXPECT_EQ(wire.observation_widening_alpha(), paper.observation_widening_alpha);
  EXPECT_EQ(wire.rollout_policy(), ExpectedWirePolicy(paper.rollout_policy));
  EXPECT_EQ(wire.leaf_value(), ExpectedWireLeafValue(paper.leaf_value));
  ASSERT_TRUE(wire.has_condition_on_survival());
  EXPECT_EQ(wire.condition_on_survival(), paper.condition_on_survival);
  EXPECT_EQ(wire.simulate_quadrature().order(), paper.simulate_quadrature.order);
  EXPECT_EQ(wire.rollout_quadrature().order(), paper.rollout_quadrature.order);
  ExpectResolvedReadsBack(resolved);
  absl::StatusOr<SessionSettings> again = Convert(resolved);
  ASSERT_TRUE(again.ok()) << again.status();
  ExpectSamePlannerKnobs(again->agent.planner, paper);
}

TEST(PlannerConfigConversionTest, SetFieldsOverrideThePreset) {
  const PlannerOptions paper = PaperPreset();
  v1::SessionConfig config;
  v1::PlannerConfig* planner = config.mutable_planner();
  planner->set_preset("paper");
  planner->set_max_iterations(paper.max_iterations + 7);
  planner->set_exploration_constant(paper.exploration_constant + 2.5);
  planner->set_leaf_value(v1::LEAF_VALUE_ZERO);
  planner->set_rollout_policy(v1::ROLLOUT_POLICY_GUIDED);
  planner->set_condition_on_survival(!paper.condition_on_survival);
  // Only the order: the kind stays the preset's.
  planner->mutable_simulate_quadrature()->set_order(2);
  absl::StatusOr<SessionSettings> settings = Convert(config);
  ASSERT_TRUE(settings.ok()) << settings.status();

  PlannerOptions expected = paper;
  expected.max_iterations = paper.max_iterations + 7;
  expected.exploration_constant = paper.exploration_constant + 2.5;
  expected.leaf_value = LeafValueKind::kZero;
  expected.rollout_policy = RolloutPolicyKind::kGuided;
  expected.condition_on_survival = !paper.condition_on_survival;
  expected.simulate_quadrature.order = 2;
  ExpectSamePlannerKnobs(settings->agent.planner, expected);
  EXPECT_EQ(settings->agent.planner.simulate_quadrature.kind, paper.simulate_quadrature.kind);

  const v1::SessionConfig resolved = SessionSettingsToProto(*settings);
  EXPECT_EQ(resolved.planner().preset(), "");
  EXPECT_EQ(resolved.planner().leaf_value(), v1::LEAF_VALUE_ZERO);
  EXPECT_EQ(resolved.planner().rollout_policy(), v1::ROLLOUT_POLICY_GUIDED);
  EXPECT_EQ(resolved.planner().condition_on_survival(), !paper.condition_on_survival);
  ExpectResolvedReadsBack(resolved);
}

TEST(PlannerConfigConversionTest, DefaultPresetIsTheSameAsNone) {
  absl::StatusOr<SessionSettings> none = Convert(v1::SessionConfig());
  ASSERT_TRUE(none.ok()) << none.status();
  v1::SessionConfig named;
  named.mutable_planner()->set_preset("default");
  absl::StatusOr<SessionSettings> settings = Convert(named);
  ASSERT_TRUE(settings.ok()) << settings.status();
  ExpectSamePlannerKnobs(settings->agent.planner, none->agent.planner);
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(SessionSettingsToProto(*settings),
                                                                 SessionSettingsToProto(*none)));
}

TEST(PlannerConfigConversionTest, UnknownPresetNamesTheFieldAndTheName) {
  v1::SessionConfig config;
  config.mutable_planner()->set_preset("fastest");
  const std::string error = ErrorFor(config);
  EXPECT_THAT(error, StartsWith("session_config.planner.preset: "));
  EXPECT_THAT(error, HasSubstr("\"fastest\""));
  // Once, not "planner.preset: planner.preset: ...".
  EXPECT_THAT(error, Not(HasSubstr("preset: planner.preset")));

  // Inside a Run stream the caller's prefix leads the path.
  absl::StatusOr<SessionSettings> settings =
      SessionSettingsFromProto(config, TestLimits(), 1, "start.create.session_config");
  ASSERT_FALSE(settings.ok());
  EXPECT_THAT(std::string(settings.status().message()),
              StartsWith("start.create.session_config.planner.preset: "));
}

TEST(PlannerConfigConversionTest, PresetValuesAreStillRangeChecked) {
  // A field set over the preset goes through the core's checks like any other.
  v1::SessionConfig config;
  config.mutable_planner()->set_preset("paper");
  config.mutable_planner()->set_action_widening_alpha(1.5);
  EXPECT_THAT(ErrorFor(config), StartsWith("session_config.planner.action_widening_alpha:"));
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
