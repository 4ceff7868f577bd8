// A search-and-rescue session over the wire (docs/SEARCH_AND_RESCUE.md, The
// wire): the scenario chooses the model, Session.config shows the values in
// force, structured observations are taken and the flat form too, refusals
// name the field and change nothing, the belief reports the mapped
// landmarks, and a localization client's messages mean what they meant.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/models/search_rescue/search_rescue_model.h"
#include "tests/integration/service_test_util.h"
#include "tests/support/server_process.h"

namespace rbplan::testing {
namespace {

constexpr int kForward = SearchRescueModel::kForward;
constexpr int kScan = SearchRescueModel::kScan;

class SearchRescueServiceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { server_.Start({"--metrics-port=-1"}); }
  static void TearDownTestSuite() { server_.Stop(); }
  void SetUp() override {
    ASSERT_NE(server_.get(), nullptr);
    client_ = std::make_unique<PlanningClient>(server_->Channel());
  }

  // Two rooms; the first 1 m ahead of the start.
  static v1::SessionConfig TwoRooms(uint64_t seed) {
    v1::SessionConfig config;
    config.set_seed(seed);
    config.mutable_filter()->set_particles(32);
    config.mutable_planner()->set_max_iterations(50);
    v1::SearchRescueScenario* scenario = config.mutable_search_rescue();
    v1::SearchRescueLandmark* first = scenario->add_landmarks();
    first->mutable_mean()->set_x(1.0);
    first->mutable_mean()->set_y(0.0);
    first->set_victim_probability(0.6);
    v1::SearchRescueLandmark* second = scenario->add_landmarks();
    second->mutable_mean()->set_x(5.0);
    second->mutable_mean()->set_y(-2.0);
    v1::SymmetricMatrix2* covariance = second->mutable_covariance();
    covariance->set_xx(0.5);
    covariance->set_xy(0.0);
    covariance->set_yy(0.5);
    return config;
  }

  static v1::UpdateBeliefRequest Update(const std::string& name, int action, int64_t step) {
    v1::UpdateBeliefRequest request;
    request.set_name(name);
    request.set_action(action);
    request.set_expected_step(step);
    return request;
  }

  static SuiteServer server_;
  std::unique_ptr<PlanningClient> client_;
};

SuiteServer SearchRescueServiceTest::server_;

TEST_F(SearchRescueServiceTest, TheScenarioChoosesTheModelAndTheConfigShowsItInForce) {
  v1::Session session;
  ASSERT_TRUE(client_->Create(TwoRooms(1), &session).ok());
  EXPECT_EQ(session.observation_dim(), 6);
  ASSERT_EQ(session.actions_size(), 5);
  EXPECT_EQ(session.actions(kScan).name(), "scan");
  ASSERT_TRUE(session.config().has_search_rescue());
  const v1::SearchRescueScenario& in_force = session.config().search_rescue();
  ASSERT_EQ(in_force.landmarks_size(), 2);
  EXPECT_EQ(in_force.landmarks(0).covariance().xx(), 1.0);  // the default prior
  EXPECT_EQ(in_force.landmarks(1).victim_probability(), 0.5);
  EXPECT_EQ(in_force.scan_radius(), 2.0);
  EXPECT_EQ(in_force.proposal(), "measurement");
  // The config in force creates the same session again.
  v1::Session again;
  ASSERT_TRUE(client_->Create(session.config(), &again).ok());
  EXPECT_EQ(again.config().SerializeAsString(), session.config().SerializeAsString());
}

TEST_F(SearchRescueServiceTest, StructuredAndFlatObservationsUpdateTheBeliefAlike) {
  const std::string structured = client_->MustCreate(TwoRooms(2));
  const std::string flat = client_->MustCreate(TwoRooms(2));
  v1::UpdateBeliefRequest request = Update(structured, kScan, 0);
  v1::LandmarkObservation* observation = request.mutable_landmark_observation();
  v1::LandmarkObservation::Reading* reading = observation->add_readings();
  reading->set_landmark(0);
  reading->set_range(1.1);
  reading->set_bearing(0.05);
  v1::LandmarkObservation::Detection* detection = observation->add_detections();
  detection->set_landmark(0);
  detection->set_detected(true);
  v1::UpdateBeliefResponse by_structure;
  grpc::Status status = client_->Update(request, &by_structure);
  ASSERT_TRUE(status.ok()) << status.error_message();

  const double nan = std::numeric_limits<double>::quiet_NaN();
  v1::UpdateBeliefResponse by_values;
  status = client_->Update(flat, kScan, {1.1, 0.05, 1.0, nan, nan, nan}, 0, &by_values);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(by_structure.belief().SerializeAsString(), by_values.belief().SerializeAsString());

  const v1::BeliefSummary& belief = by_structure.belief();
  ASSERT_EQ(belief.landmarks_size(), 2);
  EXPECT_TRUE(belief.landmarks(0).visited());
  EXPECT_FALSE(belief.landmarks(1).visited());
  EXPECT_GT(belief.landmarks(0).victim_probability(), 0.6);  // a detection
  // Never scanned: every particle's 0.5, merged over weights that sum to 1.
  EXPECT_DOUBLE_EQ(belief.landmarks(1).victim_probability(), 0.5);
  EXPECT_LT(belief.landmarks(0).covariance(0), 1.0);  // the reading shrank it
  EXPECT_EQ(belief.mean_size(), 9);

  // A plan and the particles.
  v1::PlanResponse plan;
  ASSERT_TRUE(client_->PlanIterations(structured, 100, &plan).ok());
  EXPECT_GE(plan.action(), 0);
  EXPECT_LT(plan.action(), 5);
  const v1::Belief particles = client_->MustBelief(structured);
  ASSERT_EQ(particles.particles_size(), 32);
  EXPECT_EQ(particles.particles(0).sampled_size(), 3);
  EXPECT_EQ(particles.particles(0).mean_size(), 6);
  EXPECT_EQ(particles.particles(0).covariance_size(), 8);
}

TEST_F(SearchRescueServiceTest, ImplausibleObservationsAreRefusedNamingTheFieldAndChangeNothing) {
  const std::string name = client_->MustCreate(TwoRooms(3));
  const auto refused = [&](v1::UpdateBeliefRequest request, const std::string& field) {
    v1::UpdateBeliefResponse response;
    const grpc::Status status = client_->Update(request, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << field;
    EXPECT_NE(status.error_message().find(field), std::string::npos) << status.error_message();
  };
  const auto reading = [](v1::UpdateBeliefRequest* request, int landmark, double range,
                          double bearing) {
    v1::LandmarkObservation::Reading* r = request->mutable_landmark_observation()->add_readings();
    r->set_landmark(landmark);
    r->set_range(range);
    r->set_bearing(bearing);
  };
  v1::UpdateBeliefRequest unknown = Update(name, kForward, 0);
  reading(&unknown, 2, 1.0, 0.0);
  refused(unknown, "landmark_observation.readings[0].landmark");
  v1::UpdateBeliefRequest twice = Update(name, kForward, 0);
  reading(&twice, 1, 4.0, 0.0);
  reading(&twice, 1, 4.1, 0.0);
  refused(twice, "landmark_observation.readings[1].landmark");
  v1::UpdateBeliefRequest infinite = Update(name, kForward, 0);
  reading(&infinite, 0, std::numeric_limits<double>::infinity(), 0.0);
  refused(infinite, "landmark_observation.readings[0].range");
  v1::UpdateBeliefRequest bit_after_move = Update(name, kForward, 0);
  reading(&bit_after_move, 0, 1.0, 0.0);
  v1::LandmarkObservation::Detection* detection =
      bit_after_move.mutable_landmark_observation()->add_detections();
  detection->set_landmark(0);
  detection->set_detected(true);
  refused(bit_after_move, "landmark_observation.detections[0]");
  v1::UpdateBeliefRequest both = Update(name, kForward, 0);
  reading(&both, 0, 1.0, 0.0);
  for (int k = 0; k < 6; ++k) both.add_observation(0.0);
  refused(both, "landmark_observation");

  v1::Session session;
  ASSERT_TRUE(client_->Get(name, &session).ok());
  EXPECT_EQ(session.step(), 0);

  // A localization session refuses a structured observation.
  const std::string localization = client_->MustCreate(SmallConfig(4));
  v1::UpdateBeliefRequest wrong_model = Update(localization, 0, 0);
  reading(&wrong_model, 0, 1.0, 0.0);
  refused(wrong_model, "landmark_observation");
}

TEST_F(SearchRescueServiceTest, ARetryOfAnUpdateWithAbsentReadingsIsAnsweredAgain) {
  // The flat form carries NaN for what was not read: a retry with the same
  // bytes is the same update (compared bit for bit), not a new one.
  const std::string name = client_->MustCreate(TwoRooms(5));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> observation = {0.9, -0.02, nan, nan, nan, nan};
  v1::UpdateBeliefResponse first;
  ASSERT_TRUE(client_->Update(name, kForward, observation, 0, &first).ok());
  v1::UpdateBeliefResponse retry;
  const grpc::Status status = client_->Update(name, kForward, observation, 0, &retry);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_TRUE(retry.replayed());
  EXPECT_EQ(retry.step(), 1);
}

}  // namespace
}  // namespace rbplan::testing
