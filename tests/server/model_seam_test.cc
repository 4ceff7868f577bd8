// A second model through the model seam, end to end in the server's rooms:
// the test-only beacon model (tests/support/beacon_model) is served beside
// the built-in ones by registering its wire codec; a session of it is
// created, updated with its true world's observations, planned, summarized,
// stored and read back from a durable store, and none of the localization
// model's files know it. Its belief is checked against the closed form: with
// no control noise every particle stands at the same x, so the RBPF's
// analytic part is the one-dimensional Kalman filter of the beacon.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/quadrature/rule_cache.h"
#include "server/session_manager.h"
#include "server/store/in_memory_session_store.h"
#include "server/store/session_snapshot_codec.h"
#include "server/store/session_store_factory.h"
#include "tests/server/manager_test_util.h"
#include "tests/support/beacon_model/beacon_scenario.h"
#include "wire/model_descriptions.h"

namespace rbplan::server {
namespace {

using testing::Await;

v1::SessionConfig BeaconConfig(double beacon_mean, double beacon_variance, double noise) {
  v1::SessionConfig config;
  v1::NamedScenario* named = config.mutable_named();
  named->set_model("beacon");
  auto& fields = *named->mutable_parameters()->mutable_fields();
  fields["beacon_mean"].set_number_value(beacon_mean);
  fields["beacon_variance"].set_number_value(beacon_variance);
  fields["offset_noise_variance"].set_number_value(noise);
  config.mutable_filter()->set_particles(32);
  config.set_seed(7);
  return config;
}

class ModelSeamTest : public ::testing::Test {
 protected:
  void SetUp() override {
    limits_.workers = 1;
    limits_.session_idle_ttl = absl::ZeroDuration();
    limits_.models = &codecs_;
  }

  void StartManager(std::shared_ptr<SessionStore> store) {
    manager_ = std::make_unique<SessionManager>(limits_, std::move(store),
                                                SessionManager::DefaultAgentFactory(), nullptr);
  }

  absl::StatusOr<v1::Session> Create(const v1::SessionConfig& config) {
    v1::CreateSessionRequest request;
    *request.mutable_session_config() = config;
    return Await<v1::Session>(
        [&](Reply<v1::Session> reply) { manager_->CreateSession(request, {}, reply); });
  }

  absl::StatusOr<v1::UpdateBeliefResponse> Update(const std::string& name, int64_t step, int action,
                                                  double observation) {
    v1::UpdateBeliefRequest request;
    request.set_name(name);
    request.set_expected_step(step);
    request.set_action(action);
    request.add_observation(observation);
    return Await<v1::UpdateBeliefResponse>(
        [&](Reply<v1::UpdateBeliefResponse> reply) { manager_->UpdateBelief(request, {}, reply); });
  }

  absl::StatusOr<v1::PlanResponse> Plan(const std::string& name) {
    v1::PlanRequest request;
    request.set_name(name);
    request.set_max_iterations(200);
    return Await<v1::PlanResponse>(
        [&](Reply<v1::PlanResponse> reply) { manager_->Plan(request, {}, reply); });
  }

  const ScenarioCodecs codecs_ = rbplan::testing::CodecsWithBeacon();
  const sim::WorldFactories worlds_ = rbplan::testing::WorldsWithBeacon();
  SessionLimits limits_;
  std::unique_ptr<SessionManager> manager_;
};

// ListModels' answer for a registry with a named model: the beacon is listed
// under "named", and the config of its default scenario (the model's name
// alone) opens a session with the listed actions and observation size.
TEST_F(ModelSeamTest, DescribeModelsListsANamedModelByItsDefaultScenario) {
  absl::StatusOr<v1::ListModelsResponse> listed = DescribeModels(codecs_, "9.8.7");
  ASSERT_TRUE(listed.ok()) << listed.status();
  std::vector<std::string> names;
  for (const v1::ModelDescription& model : listed->models()) names.push_back(model.name());
  // CodecsWithBeacon: the beacon beside the localization model.
  ASSERT_EQ(names, (std::vector<std::string>{"beacon", "localization"}));
  const v1::ModelDescription& beacon = listed->models(0);
  EXPECT_EQ(beacon.scenario_field(), "named");
  EXPECT_EQ(beacon.version(), "9.8.7");
  EXPECT_EQ(beacon.source(), "built-in");
  EXPECT_EQ(beacon.description(), codecs_.ForModel("beacon")->description());
  // State (x, b): the position sampled, the beacon carried as a Gaussian.
  EXPECT_EQ(beacon.sampled_state_dim(), 1);
  EXPECT_EQ(beacon.analytic_state_dim(), 1);
  EXPECT_EQ(beacon.observation_dim(), 1);
  EXPECT_EQ(std::vector<std::string>(beacon.action_names().begin(), beacon.action_names().end()),
            (std::vector<std::string>{"left", "stay", "right"}));

  StartManager(std::make_shared<InMemorySessionStore>());
  v1::SessionConfig config;
  config.mutable_named()->set_model(beacon.name());
  config.mutable_filter()->set_particles(16);
  absl::StatusOr<v1::Session> session = Create(config);
  ASSERT_TRUE(session.ok()) << session.status();
  EXPECT_EQ(session->observation_dim(), beacon.observation_dim());
  ASSERT_EQ(session->actions_size(), beacon.action_names_size());
  for (int i = 0; i < session->actions_size(); ++i) {
    EXPECT_EQ(session->actions(i).name(), beacon.action_names(i));
  }
}

TEST_F(ModelSeamTest, ABeaconSessionIsCreatedUpdatedPlannedAndSummarized) {
  StartManager(std::make_shared<InMemorySessionStore>());
  const double prior_mean = 3.0, prior_variance = 2.0, r = 0.25;
  absl::StatusOr<v1::Session> session = Create(BeaconConfig(prior_mean, prior_variance, r));
  ASSERT_TRUE(session.ok()) << session.status();
  // The resource says what the model is: its actions and observation size
  // come from the agent, its config back from the beacon's codec.
  ASSERT_EQ(session->actions_size(), 3);
  EXPECT_EQ(session->actions(2).name(), "right");
  EXPECT_EQ(session->observation_dim(), 1);
  ASSERT_TRUE(session->config().has_named());
  EXPECT_EQ(session->config().named().model(), "beacon");
  EXPECT_EQ(session->config().named().parameters().fields().at("beacon_mean").number_value(),
            prior_mean);

  // The true world of the same scenario, through the world layer's factory.
  absl::StatusOr<std::shared_ptr<const Scenario>> scenario =
      ScenarioFromProto(session->config(), &codecs_);
  ASSERT_TRUE(scenario.ok()) << scenario.status();
  absl::StatusOr<std::unique_ptr<sim::TrueWorld>> world = worlds_.Create(**scenario, 11);
  ASSERT_TRUE(world.ok()) << world.status();

  // The closed form: x is known exactly (no control noise), b ~ N(m, P),
  // z = b − x + v: m ← m + K (z − (m − x)), P ← (1 − K) P, K = P / (P + r).
  double m = prior_mean, p = prior_variance;
  int64_t step = 0;
  for (int k = 0; k < 4 && !(*world)->done(); ++k) {
    absl::StatusOr<v1::PlanResponse> plan = Plan(session->name());
    ASSERT_TRUE(plan.ok()) << plan.status();
    EXPECT_GE(plan->action(), 0);
    EXPECT_LT(plan->action(), 3);
    EXPECT_EQ(plan->statistics().iterations(), 200);
    // The world moves by the planned action; the step is reported with it.
    absl::StatusOr<sim::WorldStep> truth = (*world)->Step(plan->action());
    ASSERT_TRUE(truth.ok()) << truth.status();
    const double x = (*world)->true_state()[0];
    const double z = truth->observation[0];
    absl::StatusOr<v1::UpdateBeliefResponse> updated =
        Update(session->name(), step, plan->action(), z);
    ASSERT_TRUE(updated.ok()) << updated.status();
    step = updated->step();
    const double gain = p / (p + r);
    m += gain * (z - (m - x));
    p *= 1.0 - gain;
    // The summary, state order (x, b): x exactly, b the Kalman posterior.
    const v1::BeliefSummary& belief = updated->belief();
    ASSERT_EQ(belief.mean_size(), 2);
    EXPECT_NEAR(belief.mean(0), x, 1e-9);
    EXPECT_NEAR(belief.mean(1), m, 1e-9 * (1.0 + std::abs(m)));
    ASSERT_EQ(belief.covariance_size(), 4);
    EXPECT_NEAR(belief.covariance(3), p, 1e-9 * p) << "step " << k;
    EXPECT_NEAR(belief.covariance(0), 0.0, 1e-12);
  }
  EXPECT_GT(step, 0);

  // The belief's particles: every one at x with the same Gaussian over b.
  v1::GetBeliefRequest request;
  request.set_name(session->name() + "/belief");
  absl::StatusOr<v1::Belief> belief =
      Await<v1::Belief>([&](Reply<v1::Belief> reply) { manager_->GetBelief(request, {}, reply); });
  ASSERT_TRUE(belief.ok()) << belief.status();
  ASSERT_EQ(belief->particles_size(), 32);
  for (const v1::Particle& particle : belief->particles()) {
    ASSERT_EQ(particle.mean_size(), 1);
    EXPECT_NEAR(particle.mean(0), m, 1e-9 * (1.0 + std::abs(m)));
    EXPECT_NEAR(particle.covariance(0), p, 1e-9 * p);
  }
}

TEST_F(ModelSeamTest, TheBeaconsOwnChecksAndUnknownModelsAreRefusedNamingTheField) {
  StartManager(std::make_shared<InMemorySessionStore>());
  absl::StatusOr<v1::Session> bad = Create(BeaconConfig(3.0, -1.0, 0.25));
  ASSERT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(bad.status().message().rfind("session_config.named.parameters.beacon_variance:", 0), 0u)
      << bad.status();

  v1::SessionConfig unknown_parameter = BeaconConfig(3.0, 1.0, 0.25);
  (*unknown_parameter.mutable_named()->mutable_parameters()->mutable_fields())["speed"]
      .set_number_value(1.0);
  absl::StatusOr<v1::Session> refused = Create(unknown_parameter);
  ASSERT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(refused.status().message().rfind("session_config.named.parameters.speed:", 0), 0u)
      << refused.status();

  v1::SessionConfig unserved;
  unserved.mutable_named()->set_model("submarine");
  absl::StatusOr<v1::Session> none = Create(unserved);
  ASSERT_EQ(none.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(none.status().message().rfind("session_config.named.model:", 0), 0u) << none.status();
  EXPECT_NE(none.status().message().find("beacon, localization"), std::string::npos)
      << none.status();

  // A server that does not serve the beacon refuses it the same way.
  limits_.models = nullptr;
  StartManager(std::make_shared<InMemorySessionStore>());
  EXPECT_EQ(Create(BeaconConfig(3.0, 1.0, 0.25)).status().code(),
            absl::StatusCode::kInvalidArgument);
}

// The store's codec decodes a stored beacon session with the served models:
// a durable store read whole by a new manager resumes it bit for bit.
TEST_F(ModelSeamTest, ABeaconSessionSurvivesADurableStore) {
  const std::string path =
      (std::filesystem::path(::testing::TempDir()) / "model_seam_test.sqlite").string();
  std::filesystem::remove(path);
  StoreOptions options;
  options.store = "sqlite:" + path;
  auto open = [&] {
    absl::StatusOr<std::shared_ptr<SessionStore>> store =
        OpenSessionStore(options, limits_, limits_.session_idle_ttl,
                         DefaultAgentRestorer(std::make_shared<QuadratureRuleCache>()));
    EXPECT_TRUE(store.ok()) << store.status();
    return store.ok() ? *store : nullptr;
  };
  StartManager(open());
  absl::StatusOr<v1::Session> session = Create(BeaconConfig(2.0, 1.0, 0.5));
  ASSERT_TRUE(session.ok()) << session.status();
  ASSERT_TRUE(Update(session->name(), 0, 2, 1.25).ok());
  absl::StatusOr<v1::PlanResponse> before = Plan(session->name());
  ASSERT_TRUE(before.ok()) << before.status();

  manager_.reset();
  StartManager(open());
  v1::GetSessionRequest get;
  get.set_name(session->name());
  absl::StatusOr<v1::Session> read = manager_->GetSession(get);
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(read->config().named().model(), "beacon");
  EXPECT_EQ(read->step(), 1);
  absl::StatusOr<v1::PlanResponse> after = Plan(session->name());
  ASSERT_TRUE(after.ok()) << after.status();
  EXPECT_EQ(after->action(), before->action());
  EXPECT_EQ(after->statistics().q(), before->statistics().q());
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace rbplan::server
