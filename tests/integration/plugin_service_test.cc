// A model plug-in over the wire (issue 27, items 2 and 3; docs/MODELS.md):
// rbplan-server --model-plugin-dir loads the light-dark example at start and
// logs it; ListModels describes it as a plug-in with its schema;
// CreateSession names it with parameters the plug-in's schema checks
// (refusals name the field); its observations are the flat values the
// plug-in checks; beliefs, plans and Session.config follow; a session of it
// survives a restart on a durable store; and a directory whose plug-in may
// be changed by others stops the start, saying so.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "tests/integration/service_test_util.h"
#include "tests/support/plugin_directory.h"
#include "tests/support/server_process.h"

namespace rbplan::testing {
namespace {

using ::testing::HasSubstr;

constexpr int kPlusX1 = 1;

v1::SessionConfig LightDark(int dimension, uint64_t seed = 5) {
  v1::SessionConfig config;
  config.set_seed(seed);
  config.mutable_filter()->set_particles(50);
  config.mutable_planner()->set_max_iterations(100);
  v1::NamedScenario* named = config.mutable_named();
  named->set_model("light-dark");
  (*named->mutable_parameters()->mutable_fields())["dimension"].set_number_value(dimension);
  return config;
}

class PluginServiceTest : public ::testing::Test {
 protected:
  void SetUp() override { directory_.Add(RBPLAN_LIGHT_DARK_PATH, "liblight_dark.so"); }

  absl::StatusOr<std::unique_ptr<ServerProcess>> StartServer(
      const std::vector<std::string>& more = {}) {
    std::vector<std::string> flags = {"--metrics-port=-1",
                                      "--model-plugin-dir=" + directory_.path()};
    flags.insert(flags.end(), more.begin(), more.end());
    return ServerProcess::Start(flags);
  }

  PluginDirectory directory_;
};

TEST_F(PluginServiceTest, TheServerLogsListsAndServesThePlugin) {
  absl::StatusOr<std::unique_ptr<ServerProcess>> server = StartServer();
  ASSERT_TRUE(server.ok()) << server.status();
  EXPECT_THAT((*server)->stderr_text(),
              HasSubstr("model plug-in \"light-dark\" version 1.0.0 from "));
  PlanningClient client((*server)->Channel());

  grpc::ClientContext context;
  SetTimeout(&context, kCallTimeout);
  v1::ListModelsResponse models;
  ASSERT_TRUE(client.stub().ListModels(&context, v1::ListModelsRequest(), &models).ok());
  const v1::ModelDescription* light_dark = nullptr;
  for (const v1::ModelDescription& model : models.models()) {
    if (model.name() == "light-dark") light_dark = &model;
    if (model.name() == "localization") {
      EXPECT_EQ(model.source(), "built-in");
    }
  }
  ASSERT_NE(light_dark, nullptr);
  EXPECT_EQ(light_dark->source(), "plug-in");
  EXPECT_EQ(light_dark->version(), "1.0.0");
  EXPECT_EQ(light_dark->scenario_field(), "named");
  // The default dimension, 4: x1 sampled, three analytic.
  EXPECT_EQ(light_dark->sampled_state_dim(), 1);
  EXPECT_EQ(light_dark->analytic_state_dim(), 3);
  EXPECT_EQ(light_dark->observation_dim(), 4);
  ASSERT_EQ(light_dark->action_names_size(), 9);
  EXPECT_EQ(light_dark->action_names(0), "declare");
  ASSERT_GT(light_dark->parameters_size(), 0);
  EXPECT_EQ(light_dark->parameters(0).name(), "dimension");
  EXPECT_EQ(light_dark->parameters(0).minimum(), 2);
  EXPECT_EQ(light_dark->parameters(0).maximum(), 12);
  EXPECT_TRUE(light_dark->parameters(0).integer());

  // A session: its config in force replays every parameter.
  v1::Session session;
  ASSERT_TRUE(client.Create(LightDark(3), &session).ok());
  EXPECT_EQ(session.observation_dim(), 3);
  EXPECT_EQ(session.actions_size(), 7);
  ASSERT_TRUE(session.config().has_named());
  const auto& in_force = session.config().named().parameters().fields();
  EXPECT_EQ(in_force.at("dimension").number_value(), 3);
  EXPECT_EQ(in_force.at("light").number_value(), 5);  // the default
  EXPECT_EQ(static_cast<int>(in_force.size()), light_dark->parameters_size());

  // An update with the plug-in's observation, a plan, the belief.
  v1::UpdateBeliefResponse updated;
  ASSERT_TRUE(client.Update(session.name(), kPlusX1, {3.0, 2.1, 1.9}, 0, &updated).ok());
  v1::PlanResponse plan;
  ASSERT_TRUE(client.PlanIterations(session.name(), 100, &plan).ok());
  EXPECT_GE(plan.action(), 0);
  EXPECT_LT(plan.action(), 7);
  const v1::Belief belief = client.MustBelief(session.name());
  ASSERT_EQ(belief.particles_size(), 50);
  EXPECT_EQ(belief.particles(0).sampled_size(), 1);
  EXPECT_EQ(belief.particles(0).mean_size(), 2);
  EXPECT_EQ(belief.particles(0).covariance_size(), 4);

  // The same config again gives the same plan: the plug-in draws from the
  // session's seeded streams only.
  v1::Session twin;
  ASSERT_TRUE(client.Create(LightDark(3), &twin).ok());
  ASSERT_TRUE(client.Update(twin.name(), kPlusX1, {3.0, 2.1, 1.9}, 0, &updated).ok());
  v1::PlanResponse twin_plan;
  ASSERT_TRUE(client.PlanIterations(twin.name(), 100, &twin_plan).ok());
  EXPECT_EQ(twin_plan.action(), plan.action());
  EXPECT_EQ(twin_plan.statistics().q(), plan.statistics().q());
  EXPECT_EQ((*server)->Stop(), 0);
}

TEST_F(PluginServiceTest, BadParametersAndObservationsAreRefusedNamingTheField) {
  absl::StatusOr<std::unique_ptr<ServerProcess>> server = StartServer();
  ASSERT_TRUE(server.ok()) << server.status();
  PlanningClient client((*server)->Channel());
  v1::Session session;

  grpc::Status refused = client.Create(LightDark(13), &session);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(refused.error_message(),
              HasSubstr("session_config.named.parameters.dimension"));
  v1::SessionConfig unknown = LightDark(3);
  (*unknown.mutable_named()->mutable_parameters()->mutable_fields())["colour"].set_number_value(1);
  refused = client.Create(unknown, &session);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(refused.error_message(), HasSubstr("session_config.named.parameters.colour"));
  v1::SessionConfig text = LightDark(3);
  (*text.mutable_named()->mutable_parameters()->mutable_fields())["light"].set_string_value("x");
  refused = client.Create(text, &session);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(refused.error_message(), HasSubstr("session_config.named.parameters.light"));

  ASSERT_TRUE(client.Create(LightDark(2), &session).ok());
  v1::UpdateBeliefResponse updated;
  refused = client.Update(session.name(), kPlusX1, {3.0}, 0, &updated);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(refused.error_message(), HasSubstr("expected 2 values"));
  refused = client.Update(session.name(), kPlusX1, {3.0, std::nan("")}, 0, &updated);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(refused.error_message(), HasSubstr("observation[1]"));
  // Nothing changed: the session is still at step 0.
  v1::Session after;
  ASSERT_TRUE(client.Get(session.name(), &after).ok());
  EXPECT_EQ(after.step(), 0);
  EXPECT_EQ((*server)->Stop(), 0);
}

TEST_F(PluginServiceTest, APluginSessionSurvivesARestartOnADurableStore) {
  ScopedTempDirectory store{"rbplan-plugin-store"};
  const std::string spec = "--store=sqlite:" + (store.path() / "sessions.db").string();
  std::string name;
  v1::PlanResponse before;
  {
    absl::StatusOr<std::unique_ptr<ServerProcess>> server = StartServer({spec});
    ASSERT_TRUE(server.ok()) << server.status();
    PlanningClient client((*server)->Channel());
    v1::Session session;
    ASSERT_TRUE(client.Create(LightDark(5), &session).ok());
    name = session.name();
    v1::UpdateBeliefResponse updated;
    ASSERT_TRUE(client.Update(name, kPlusX1, {3.0, 2.1, 1.9, 2.2, 2.0}, 0, &updated).ok());
    ASSERT_TRUE(client.PlanIterations(name, 100, &before).ok());
    EXPECT_EQ((*server)->Stop(), 0);
  }
  absl::StatusOr<std::unique_ptr<ServerProcess>> server = StartServer({spec});
  ASSERT_TRUE(server.ok()) << server.status();
  PlanningClient client((*server)->Channel());
  v1::Session session;
  ASSERT_TRUE(client.Get(name, &session).ok());
  EXPECT_EQ(session.step(), 1);
  EXPECT_EQ(session.config().named().model(), "light-dark");
  v1::PlanResponse after;
  ASSERT_TRUE(client.PlanIterations(name, 100, &after).ok());
  EXPECT_EQ(after.action(), before.action());
  EXPECT_EQ(after.statistics().q(), before.statistics().q());
  EXPECT_EQ((*server)->Stop(), 0);

  // A server without the plug-in starts, and says which model the stored
  // session needs.
  absl::StatusOr<std::unique_ptr<ServerProcess>> without =
      ServerProcess::Start({"--metrics-port=-1", spec});
  ASSERT_TRUE(without.ok()) << without.status();
  PlanningClient other((*without)->Channel());
  const grpc::Status missing = other.Get(name, &session);
  EXPECT_EQ(missing.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(missing.error_message(), HasSubstr("light-dark"));
  EXPECT_EQ((*without)->Stop(), 0);
}

TEST_F(PluginServiceTest, APluginOthersCanChangeStopsTheStartSayingSo) {
  directory_.Add(RBPLAN_LIGHT_DARK_PATH, "liblight_dark.so", 0775);
  absl::StatusOr<std::unique_ptr<ServerProcess>> server = StartServer();
  ASSERT_FALSE(server.ok());
  EXPECT_THAT(std::string(server.status().message()), HasSubstr("liblight_dark.so"));
}

}  // namespace
}  // namespace rbplan::testing
