// The belief's contract over the wire (docs/API.md): the heading is reported
// wrapped with circular moments across ±π; implausible observations are
// refused and change nothing; an update whose weights collapse says so;
// empty lists mean the documented defaults and a non-empty list replaces the
// whole default; a zero process-noise floor is a working session.

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "core/math/angles.h"
#include "core/models/localization/localization_model.h"
#include "tests/integration/service_test_util.h"
#include "tests/integration/test_world.h"
#include "tests/support/server_process.h"

namespace rbplan::testing {
namespace {

using google::protobuf::util::MessageDifferencer;

class BeliefContractTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { server_.Start({"--metrics-port=-1"}); }
  static void TearDownTestSuite() { server_.Stop(); }
  void SetUp() override {
    ASSERT_NE(server_.get(), nullptr);
    client_ = std::make_unique<PlanningClient>(server_->Channel());
  }

  static SuiteServer server_;
  std::unique_ptr<PlanningClient> client_;
};

SuiteServer BeliefContractTest::server_;

constexpr int kLeft = 2;  // (0, π/4) in the default action set

// The case: three left turns from π − 0.05 used to report θ = 5.449
// (the filter's unwrapped heading, linearly averaged).
TEST_F(BeliefContractTest, HeadingAcrossPiIsWrappedWithACircularMean) {
  LocalizationOptions options;
  options.initial_heading_mean = kPi - 0.05;
  options.initial_heading_stddev = 0.05;
  options.control_noise_variance = 0.001;
  v1::SessionConfig config;
  config.set_seed(4);
  config.mutable_filter()->set_particles(400);
  v1::LocalizationScenario* scenario = config.mutable_localization();
  scenario->set_initial_heading_mean(options.initial_heading_mean);
  scenario->set_initial_heading_stddev(options.initial_heading_stddev);
  scenario->set_control_noise_variance(options.control_noise_variance);
  const std::string name = client_->MustCreate(config);

  TestWorld world(31, options);
  v1::UpdateBeliefResponse updated;
  for (int step = 0; step < 3; ++step) {
    const grpc::Status status = client_->Update(name, kLeft, world.Step(kLeft), step, &updated);
    ASSERT_TRUE(status.ok()) << status.error_message();
  }
  ASSERT_GT(world.state()(2), kPi);  // past π, unwrapped

  const v1::BeliefSummary& summary = updated.belief();
  ASSERT_EQ(summary.mean_size(), 3);
  const double heading = summary.mean(2);
  EXPECT_GT(heading, -kPi);
  EXPECT_LE(heading, kPi);
  EXPECT_NEAR(heading, WrapAngle(world.state()(2)), 0.15);
  EXPECT_LT(summary.covariance(8), 0.05);  // θθ: a concentrated belief
  ASSERT_EQ(summary.angles_size(), 1);
  EXPECT_EQ(summary.angles(0).component(), 2);
  EXPECT_EQ(summary.angles(0).circular_mean(), heading);
  EXPECT_GT(summary.angles(0).mean_resultant_length(), 0.97);
  EXPECT_NEAR(summary.angles(0).circular_stddev(), std::sqrt(summary.covariance(8)),
              0.1 * std::sqrt(summary.covariance(8)));

  // The particles: wrapped, and their own circular mean is the summary's.
  const v1::Belief belief = client_->MustBelief(name);
  double c = 0.0;
  double s = 0.0;
  for (const v1::Particle& particle : belief.particles()) {
    ASSERT_EQ(particle.sampled_size(), 1);
    EXPECT_GT(particle.sampled(0), -kPi);
    EXPECT_LE(particle.sampled(0), kPi);
    c += particle.weight() * std::cos(particle.sampled(0));
    s += particle.weight() * std::sin(particle.sampled(0));
  }
  EXPECT_NEAR(std::atan2(s, c), heading, 1e-9);
}

TEST_F(BeliefContractTest, ImpossibleObservationsAreRefusedAndChangeNothing) {
  const std::string name = client_->MustCreate(SmallConfig(5));
  v1::Session before;
  ASSERT_TRUE(client_->Get(name, &before).ok());
  const v1::Belief belief_before = client_->MustBelief(name);
  TestWorld world(6);
  const std::vector<double> good = world.Step(0);

  struct Case {
    int index;
    double value;
    std::string message_start;
  };
  for (const Case& c : std::vector<Case>{
           {2, -3.0, "observation[2]: the range to landmark 1 must be >= -2.5"},
           {5, 100.0, "observation[5]: the bearing to landmark 2 must be in radians"},
           {1, -7.0, "observation[1]: the bearing to landmark 0 must be in radians"}}) {
    std::vector<double> bad = good;
    bad[c.index] = c.value;
    v1::UpdateBeliefResponse response;
    const grpc::Status status = client_->Update(name, 0, bad, 0, &response);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << c.message_start;
    EXPECT_EQ(status.error_message().rfind(c.message_start, 0), 0u) << status.error_message();
  }
  v1::Session after;
  ASSERT_TRUE(client_->Get(name, &after).ok());
  EXPECT_EQ(after.step(), 0);
  EXPECT_TRUE(MessageDifferencer::Equals(client_->MustBelief(name), belief_before));

  // A bearing in the [0, 2π) convention is the same observation as its
  // wrapped value: accepted, and the same update.
  std::vector<double> shifted = good;
  for (size_t i = 1; i < shifted.size(); i += 2) {
    if (shifted[i] < 0) shifted[i] += 2 * kPi;
  }
  const std::string twin = client_->MustCreate(SmallConfig(5));
  v1::UpdateBeliefResponse wrapped;
  v1::UpdateBeliefResponse unwrapped;
  ASSERT_TRUE(client_->Update(name, 0, good, 0, &wrapped).ok());
  ASSERT_TRUE(client_->Update(twin, 0, shifted, 0, &unwrapped).ok());
  EXPECT_NEAR(unwrapped.log_marginal_likelihood(), wrapped.log_marginal_likelihood(), 1e-9);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(unwrapped.belief().mean(i), wrapped.belief().mean(i), 1e-9);
  }
}

// Ranges of 100 m to every landmark are possible readings but nowhere near
// what the belief expects: the update is answered, and says its weights
// collapsed. An ordinary observation does not.
TEST_F(BeliefContractTest, AnUpdateWhoseWeightsCollapseSaysSo) {
  const std::string name = client_->MustCreate(SmallConfig(7));
  TestWorld world(8);
  v1::UpdateBeliefResponse ordinary;
  ASSERT_TRUE(client_->Update(name, 0, world.Step(0), 0, &ordinary).ok());
  EXPECT_FALSE(ordinary.ess_collapsed());
  EXPECT_GE(ordinary.normalized_ess() * 64, 2.0);

  std::vector<double> far = world.Step(0);
  for (size_t i = 0; i < far.size(); i += 2) far[i] = 100.0;
  v1::UpdateBeliefResponse collapsed;
  const grpc::Status status = client_->Update(name, 0, far, 1, &collapsed);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_TRUE(collapsed.ess_collapsed());
  EXPECT_TRUE(collapsed.recovered() || collapsed.normalized_ess() * 64 < 2.0)
      << collapsed.normalized_ess();
}

TEST_F(BeliefContractTest, EmptyListsAreTheDefaultsAndAGivenListReplacesThemWhole) {
  v1::SessionConfig defaults;
  defaults.set_seed(9);
  v1::Session session;
  ASSERT_TRUE(client_->Create(defaults, &session).ok());
  EXPECT_EQ(session.actions_size(), 6);
  EXPECT_EQ(session.config().localization().actions_size(), 6);
  EXPECT_EQ(session.config().localization().landmarks_size(), 4);
  EXPECT_EQ(session.observation_dim(), 8);

  v1::SessionConfig custom;
  custom.set_seed(9);
  v1::LocalizationAction* creep = custom.mutable_localization()->add_actions();
  creep->set_name("creep");
  creep->set_speed(0.5);
  v1::Point* landmark = custom.mutable_localization()->add_landmarks();
  landmark->set_x(3);
  landmark->set_y(-4);
  ASSERT_TRUE(client_->Create(custom, &session).ok());
  ASSERT_EQ(session.actions_size(), 1);  // not merged with the six defaults
  EXPECT_EQ(session.actions(0).name(), "creep");
  ASSERT_EQ(session.config().localization().actions_size(), 1);
  EXPECT_EQ(session.config().localization().actions(0).speed(), 0.5);
  ASSERT_EQ(session.config().localization().landmarks_size(), 1);
  EXPECT_EQ(session.config().localization().landmarks(0).y(), -4);
  EXPECT_EQ(session.observation_dim(), 2);

  v1::SessionConfig too_many;
  for (int i = 0; i < LocalizationOptions::kMaxActions + 1; ++i) {
    too_many.mutable_localization()->add_actions()->set_speed(1.0);
  }
  const grpc::Status refused = client_->Create(too_many, &session);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(refused.error_message().rfind("session_config.localization.actions: at most 256", 0),
            0u)
      << refused.error_message();
}

TEST_F(BeliefContractTest, AZeroProcessNoiseFloorIsAWorkingSession) {
  v1::SessionConfig config = SmallConfig(10);
  config.mutable_localization()->set_process_noise_floor(0.0);
  v1::Session session;
  const grpc::Status created = client_->Create(config, &session);
  ASSERT_TRUE(created.ok()) << created.error_message();
  EXPECT_EQ(session.config().localization().process_noise_floor(), 0.0);
  TestWorld world(11);
  constexpr int kTurnInPlace = 2;  // v = 0: no position noise at all
  for (int step = 0; step < 6; ++step) {
    v1::UpdateBeliefResponse updated;
    const int action = step % 2 == 0 ? kTurnInPlace : 0;
    ASSERT_TRUE(client_->Update(session.name(), action, world.Step(action), step, &updated).ok());
    const auto& cov = updated.belief().covariance();
    // ξξ, ηη > 0 and a positive determinant: still positive definite.
    EXPECT_GT(cov[0], 0.0);
    EXPECT_GT(cov[4], 0.0);
    EXPECT_GT(cov[0] * cov[4] - cov[1] * cov[3], 0.0);
  }
  v1::PlanResponse planned;
  EXPECT_TRUE(client_->PlanIterations(session.name(), 20, &planned).ok());

  config.mutable_localization()->set_process_noise_floor(-1e-9);
  const grpc::Status negative = client_->Create(config, &session);
  EXPECT_EQ(negative.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(negative.error_message().find("process_noise_floor"), std::string::npos)
      << negative.error_message();
}

}  // namespace
}  // namespace rbplan::testing
