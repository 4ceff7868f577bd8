// The C++ client library on a model plug-in (issue 27, item 3). Run by
// with_server.py --model-plugin=<the light-dark example>, which serves it and
// exports its address as RBPLAN_SERVER (the same launcher as the Python,
// Node and CLI plug-in tests). Through client/rbplan_client.h only:
// ListModels lists light-dark as a plug-in with its schema; NamedModelConfig
// opens a session of it; UpdateBelief with its flat observation, Plan,
// GetBelief; a Run stream of two steps; and refusals naming the field.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "client/rbplan_client.h"

namespace rbplan::client {
namespace {

using ::testing::HasSubstr;

constexpr int kDimension = 3;
constexpr int kActions = 2 * kDimension + 1;
constexpr int kPlusX1 = 1;
constexpr int kParticles = 50;
const std::vector<double> kObservation = {3.0, 2.1, 1.9};

rbplan::v1::SessionConfig LightDark(double dimension) {
  rbplan::v1::SessionConfig config = NamedModelConfig("light-dark", {{"dimension", dimension}});
  SessionSettings settings;
  settings.particles = kParticles;
  settings.iterations = 50;
  settings.seed = 5;
  EXPECT_TRUE(ApplySessionSettings(settings, &config).ok());
  return config;
}

class ClientPluginTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* address = std::getenv("RBPLAN_SERVER");
    ASSERT_NE(address, nullptr) << "run me through with_server.py (RBPLAN_SERVER unset)";
    ClientOptions options;
    options.target = address;
    options.default_deadline = absl::Seconds(20);
    absl::StatusOr<std::unique_ptr<PlanningClient>> client = PlanningClient::Connect(options);
    ASSERT_TRUE(client.ok()) << client.status();
    client_ = *std::move(client);
    ASSERT_TRUE(client_->WaitForReady(absl::Seconds(10)).ok());
  }

  std::unique_ptr<PlanningClient> client_;
};

TEST_F(ClientPluginTest, NamedModelConfigSetsOnlyTheNamedScenario) {
  const rbplan::v1::SessionConfig config = NamedModelConfig("light-dark", {{"dimension", 3}});
  EXPECT_EQ(config.scenario_case(), rbplan::v1::SessionConfig::kNamed);
  EXPECT_EQ(config.named().model(), "light-dark");
  EXPECT_EQ(config.named().parameters().fields().at("dimension").number_value(), 3);
  EXPECT_FALSE(config.has_filter());
  EXPECT_FALSE(config.has_planner());
  EXPECT_TRUE(NamedModelConfig("light-dark").named().parameters().fields().empty());
}

TEST_F(ClientPluginTest, ListModelsListsThePluginWithItsSchema) {
  absl::StatusOr<rbplan::v1::ListModelsResponse> models = client_->ListModels();
  ASSERT_TRUE(models.ok()) << models.status();
  const rbplan::v1::ModelDescription* light_dark = nullptr;
  for (const rbplan::v1::ModelDescription& model : models->models()) {
    if (model.name() == "light-dark") light_dark = &model;
    if (model.name() == "localization") {
      EXPECT_EQ(model.source(), "built-in");
    }
  }
  ASSERT_NE(light_dark, nullptr);
  EXPECT_EQ(light_dark->source(), "plug-in");
  EXPECT_EQ(light_dark->version(), "1.0.0");
  EXPECT_EQ(light_dark->scenario_field(), "named");
  ASSERT_GT(light_dark->action_names_size(), 0);
  EXPECT_EQ(light_dark->action_names(0), "declare");
  ASSERT_GT(light_dark->parameters_size(), 0);
  EXPECT_EQ(light_dark->parameters(0).name(), "dimension");
  EXPECT_EQ(light_dark->parameters(0).minimum(), 2);
  EXPECT_EQ(light_dark->parameters(0).maximum(), 12);
  EXPECT_TRUE(light_dark->parameters(0).integer());
}

TEST_F(ClientPluginTest, CreateUpdatePlanAndBelief) {
  absl::StatusOr<rbplan::v1::Session> session = client_->CreateSession(LightDark(kDimension));
  ASSERT_TRUE(session.ok()) << session.status();
  EXPECT_EQ(session->observation_dim(), kDimension);
  ASSERT_EQ(session->actions_size(), kActions);
  EXPECT_EQ(session->actions(kPlusX1).name(), "+x1");
  ASSERT_TRUE(session->config().has_named());
  EXPECT_EQ(session->config().named().model(), "light-dark");
  const auto& in_force = session->config().named().parameters().fields();
  EXPECT_EQ(in_force.at("dimension").number_value(), kDimension);
  EXPECT_EQ(in_force.count("light"), 1u);

  absl::StatusOr<rbplan::v1::UpdateBeliefResponse> update =
      client_->UpdateBelief(session->name(), kPlusX1, kObservation, session->step());
  ASSERT_TRUE(update.ok()) << update.status();
  EXPECT_EQ(update->step(), 1);
  PlanOptions plan_options;
  plan_options.max_iterations = 50;
  absl::StatusOr<rbplan::v1::PlanResponse> plan = client_->Plan(session->name(), plan_options);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_GE(plan->action(), 0);
  EXPECT_LT(plan->action(), kActions);
  EXPECT_EQ(plan->action_name(), session->actions(plan->action()).name());
  absl::StatusOr<rbplan::v1::Belief> belief = client_->GetBelief(session->name());
  ASSERT_TRUE(belief.ok()) << belief.status();
  ASSERT_EQ(belief->particles_size(), kParticles);
  for (const rbplan::v1::Particle& particle : belief->particles()) {
    EXPECT_EQ(particle.sampled_size(), 1);
    EXPECT_EQ(particle.mean_size(), kDimension - 1);
    EXPECT_EQ(particle.covariance_size(), (kDimension - 1) * (kDimension - 1));
  }
  EXPECT_TRUE(client_->DeleteSession(session->name()).ok());
}

TEST_F(ClientPluginTest, ARunStreamOfTwoSteps) {
  rbplan::v1::RunStart start;
  *start.mutable_create()->mutable_session_config() = LightDark(kDimension);
  start.set_max_iterations(30);
  start.set_delete_on_close(true);
  absl::StatusOr<std::unique_ptr<RunStream>> stream = client_->StartRun(start);
  ASSERT_TRUE(stream.ok()) << stream.status();
  EXPECT_EQ((*stream)->session().observation_dim(), kDimension);
  EXPECT_EQ((*stream)->session().config().named().model(), "light-dark");
  int32_t action = (*stream)->first_plan().action();
  RunStepOptions options;
  options.max_iterations = 30;
  for (int step = 1; step <= 2; ++step) {
    absl::StatusOr<rbplan::v1::RunResponse> response =
        (*stream)->Step(action, kObservation, options);
    ASSERT_TRUE(response.ok()) << "step " << step << ": " << response.status();
    EXPECT_EQ(response->update().step(), step);
    EXPECT_EQ(response->update().belief().particles(), kParticles);
    action = response->plan().action();
    EXPECT_GE(action, 0);
    EXPECT_LT(action, kActions);
  }
  EXPECT_EQ((*stream)->step(), 2);
  EXPECT_TRUE((*stream)->Finish().ok());
}

TEST_F(ClientPluginTest, BadParametersAndObservationsAreRefusedNamingTheField) {
  absl::StatusOr<rbplan::v1::Session> refused = client_->CreateSession(LightDark(13));
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(refused.status().message()),
              HasSubstr("session_config.named.parameters.dimension"));

  absl::StatusOr<rbplan::v1::Session> session = client_->CreateSession(LightDark(2));
  ASSERT_TRUE(session.ok()) << session.status();
  const std::vector<double> short_observation = {3.0};
  absl::StatusOr<rbplan::v1::UpdateBeliefResponse> update =
      client_->UpdateBelief(session->name(), kPlusX1, short_observation, 0);
  ASSERT_FALSE(update.ok());
  EXPECT_EQ(update.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(update.status().message()), HasSubstr("expected 2 values"));
  absl::StatusOr<rbplan::v1::Session> after = client_->GetSession(session->name());
  ASSERT_TRUE(after.ok()) << after.status();
  EXPECT_EQ(after->step(), 0);
  EXPECT_TRUE(client_->DeleteSession(session->name()).ok());
}

}  // namespace
}  // namespace rbplan::client
