// The search-and-rescue model on the wire (wire/models/search_rescue): the
// scenario both ways with every field, unset fields at the defaults, bad
// fields named under session_config.search_rescue, and observations
// resolved against the session's agent (structured or flat, refusals named
// in the client's terms).

#include "wire/models/search_rescue/search_rescue_codec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/models/search_rescue/search_rescue_scenario.h"
#include "core/quadrature/rule_cache.h"
#include "server/admission/session_limits.h"
#include "wire/config_conversion.h"
#include "wire/request_validation.h"

namespace rbplan::server {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

absl::StatusOr<SessionSettings> Convert(const v1::SessionConfig& config) {
  SessionLimits limits;
  limits.max_particles = 20000;
  limits.workers = 2;
  limits.max_budget = absl::Seconds(10);
  return SessionSettingsFromProto(config, limits, /*seed_if_unset=*/5);
}

TEST(SearchRescueCodecTest, AnEmptyScenarioIsTheDefaultsAndEveryFieldRoundTrips) {
  v1::SessionConfig config;
  config.mutable_search_rescue();
  absl::StatusOr<SessionSettings> settings = Convert(config);
  ASSERT_TRUE(settings.ok()) << settings.status();
  const SearchRescueScenario* scenario = SearchRescueScenarioOf(*settings->agent.scenario);
  ASSERT_NE(scenario, nullptr);
  EXPECT_EQ(scenario->options().landmarks.size(), SearchRescueOptions().landmarks.size());
  EXPECT_EQ(scenario->options().scan_radius, SearchRescueOptions().scan_radius);

  // Every field set to a value other than its default comes back as given.
  v1::SearchRescueScenario in;
  v1::SearchRescueLandmark* landmark = in.add_landmarks();
  landmark->mutable_mean()->set_x(3.0);
  landmark->mutable_mean()->set_y(-1.0);
  landmark->mutable_covariance()->set_xx(0.4);
  landmark->mutable_covariance()->set_xy(0.1);
  landmark->mutable_covariance()->set_yy(0.3);
  landmark->set_victim_probability(0.25);
  in.set_dt(0.5);
  in.set_speed(0.8);
  in.set_turn_rate(0.5);
  in.set_speed_noise_stddev(0.05);
  in.set_turn_rate_noise_stddev(0.02);
  in.set_process_noise_floor(1e-7);
  in.set_sensing_range(5.0);
  in.set_range_noise_stddev(0.3);
  in.set_bearing_noise_stddev(0.04);
  in.set_scan_radius(1.5);
  in.mutable_detection()->set_victim_intercept(1.5);
  in.mutable_detection()->set_victim_slope(-0.4);
  in.mutable_detection()->set_empty_intercept(-2.0);
  in.mutable_detection()->set_empty_slope(-0.1);
  in.set_victim_reward(50.0);
  in.set_step_cost(0.5);
  in.set_motion_cost(0.2);
  in.set_shaping_weight(0.05);
  in.set_discount(0.9);
  in.set_max_steps(60);
  in.set_initial_x(1.0);
  in.set_initial_y(2.0);
  in.set_initial_heading(0.3);
  in.set_initial_x_variance(0.02);
  in.set_initial_y_variance(0.03);
  in.set_initial_heading_variance(0.001);
  in.set_proposal("motion");
  in.set_landmark_filter("ukf");
  *config.mutable_search_rescue() = in;
  settings = Convert(config);
  ASSERT_TRUE(settings.ok()) << settings.status();
  const v1::SearchRescueScenario out =
      SearchRescueToProto(*SearchRescueScenarioOf(*settings->agent.scenario));
  EXPECT_EQ(out.SerializeAsString(), in.SerializeAsString());
}

TEST(SearchRescueCodecTest, BadFieldsAreNamedUnderTheScenario) {
  const auto error = [](const v1::SearchRescueScenario& scenario) {
    v1::SessionConfig config;
    *config.mutable_search_rescue() = scenario;
    absl::StatusOr<SessionSettings> settings = Convert(config);
    EXPECT_FALSE(settings.ok());
    EXPECT_EQ(settings.status().code(), absl::StatusCode::kInvalidArgument);
    return std::string(settings.status().message());
  };
  v1::SearchRescueScenario s;
  s.add_landmarks();  // no mean
  EXPECT_NE(error(s).find("session_config.search_rescue.landmarks[0].mean"), std::string::npos)
      << error(s);
  s.Clear();
  s.set_proposal("fastslam3");
  EXPECT_NE(error(s).find("session_config.search_rescue.proposal"), std::string::npos);
  s.Clear();
  s.set_scan_radius(9.0);  // beyond the sensing range
  EXPECT_NE(error(s).find("scan_radius"), std::string::npos) << error(s);
  s.Clear();
  for (int i = 0; i < 17; ++i) {
    v1::SearchRescueLandmark* l = s.add_landmarks();
    l->mutable_mean()->set_x(i);
  }
  EXPECT_NE(error(s).find("session_config.search_rescue.landmarks"), std::string::npos);
  // A planner that does not fit the belief: POMCP plans over full states,
  // and the default filter is FastSLAM's.
  v1::SessionConfig config;
  config.mutable_search_rescue();
  config.mutable_planner()->set_algorithm(v1::PLANNER_ALGORITHM_POMCP);
  absl::StatusOr<SessionSettings> settings = Convert(config);
  ASSERT_FALSE(settings.ok());
  EXPECT_NE(settings.status().message().find("session_config.planner.algorithm"),
            std::string::npos)
      << settings.status();
}

class ResolveObservationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    AgentConfig config;
    config.scenario = MakeSearchRescueScenario();  // four rooms
    config.rbpf.num_particles = 8;
    agent_ = *PlanningAgent::Create(config, std::make_shared<QuadratureRuleCache>());
    AgentConfig localization;
    localization.rbpf.num_particles = 8;
    localization_ = *PlanningAgent::Create(localization, std::make_shared<QuadratureRuleCache>());
  }

  static UpdateInput Structured(int action, SearchRescueObservation observation) {
    UpdateInput input;
    input.action = action;
    input.landmark_observation = std::move(observation);
    return input;
  }

  std::unique_ptr<PlanningAgent> agent_;
  std::unique_ptr<PlanningAgent> localization_;
};

TEST_F(ResolveObservationTest, AStructuredObservationBecomesTheFlatForm) {
  UpdateInput input = Structured(SearchRescueModel::kScan, {{{2, 1.5, 0.1}, {0, 5.0, -0.2}},
                                                            {{2, true}}});
  ASSERT_TRUE(ResolveUpdateAgainstAgent(&input, *agent_, "").ok());
  ASSERT_EQ(input.observation.size(), 12u);
  EXPECT_EQ(input.observation[0], 5.0);
  EXPECT_EQ(input.observation[6], 1.5);
  EXPECT_EQ(input.observation[8], 1.0);
  EXPECT_TRUE(std::isnan(input.observation[2]));
  EXPECT_TRUE(std::isnan(input.observation[3]));
  EXPECT_TRUE(agent_->UpdateBelief(input.action, input.observation).ok());
}

TEST_F(ResolveObservationTest, RefusalsNameTheClientsField) {
  const auto refused = [&](UpdateInput input, const std::string& field,
                           const PlanningAgent& agent, const std::string& prefix) {
    const absl::Status status = ResolveUpdateAgainstAgent(&input, agent, prefix);
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << field;
    EXPECT_NE(status.message().find(field), std::string::npos) << status;
  };
  // In the client's order: readings[1] is the second reading sent.
  refused(Structured(SearchRescueModel::kForward, {{{0, 5.0, 0.0}, {9, 1.0, 0.0}}, {}}),
          "landmark_observation.readings[1].landmark", *agent_, "");
  refused(Structured(SearchRescueModel::kForward, {{{1, 1.0, 0.0}}, {{1, false}}}),
          "step.landmark_observation.detections[0]", *agent_, "step.");
  UpdateInput values;
  values.action = SearchRescueModel::kForward;
  values.observation = {1.0, 0.1};
  refused(values, "observation: expected 12 values", *agent_, "");  // the flat form
  values.observation = {1.0, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
  refused(values, "observation[1]", *agent_, "");  // a range without its bearing
  refused(Structured(0, {{{0, 1.0, 0.0}}, {}}), "landmark_observation", *localization_, "");
  UpdateInput nan_for_localization;
  nan_for_localization.observation = {1.0, kNaN, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0};
  refused(nan_for_localization, "observation[1]: must be finite", *localization_, "");
}

}  // namespace
}  // namespace rbplan::server
