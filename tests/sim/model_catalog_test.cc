// The models of rbplan-sim and rbplan-load (client/model_catalog.h): the
// built-in ones, plus the plug-ins of a directory, each with its codec and
// its world, so that a plug-in's scenario read from a SessionConfig gets the
// plug-in's world; and rbplan-sim's checks of a config against them
// (sim/sim_options.h).

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "client/model_catalog.h"
#include "core/models/plugin/plugin_scenario.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "rbplan/v1/config.pb.h"
#include "sim/sim_options.h"
#include "tests/support/plugin_directory.h"
#include "wire/config_conversion.h"
#include "world/models/plugin/plugin_world.h"

namespace rbplan::client {
namespace {

using ::testing::HasSubstr;

using rbplan::testing::PluginDirectory;

v1::SessionConfig LightDarkConfig(int dimension) {
  v1::SessionConfig config;
  config.mutable_named()->set_model("light-dark");
  (*config.mutable_named()->mutable_parameters()->mutable_fields())["dimension"].set_number_value(
      dimension);
  return config;
}

TEST(ModelCatalogTest, BuiltInHasTheRepositorysModelsOnly) {
  const std::shared_ptr<const ModelCatalog> catalog = ModelCatalog::BuiltIn();
  ASSERT_NE(catalog, nullptr);
  EXPECT_NE(catalog->codecs().ForModel("localization"), nullptr);
  EXPECT_NE(catalog->codecs().ForModel("search_rescue"), nullptr);
  EXPECT_EQ(catalog->codecs().ForModel("light-dark"), nullptr);
  EXPECT_TRUE(catalog->plugins().empty());
  // An empty directory flag is the built-in catalog itself.
  absl::StatusOr<std::shared_ptr<const ModelCatalog>> none = ModelCatalog::WithPluginDirectory("");
  ASSERT_TRUE(none.ok()) << none.status();
  EXPECT_EQ(none->get(), catalog.get());
}

TEST(ModelCatalogTest, PluginScenarioGetsThePluginsWorld) {
  PluginDirectory dir;
  dir.Add(RBPLAN_LIGHT_DARK_PATH, "liblight_dark.so");
  absl::StatusOr<std::shared_ptr<const ModelCatalog>> catalog =
      ModelCatalog::WithPluginDirectory(dir.path());
  ASSERT_TRUE(catalog.ok()) << catalog.status();
  const ModelCatalog& models = **catalog;
  // The built-in models are still there.
  EXPECT_NE(models.codecs().ForModel("localization"), nullptr);
  ASSERT_NE(models.codecs().ForModel("light-dark"), nullptr);
  ASSERT_NE(models.plugins().Find("light-dark"), nullptr);

  absl::StatusOr<std::shared_ptr<const Scenario>> scenario =
      server::ScenarioFromProto(LightDarkConfig(3), &models.codecs(), "config");
  ASSERT_TRUE(scenario.ok()) << scenario.status();
  const PluginScenario* plugin = PluginScenarioOf(**scenario);
  ASSERT_NE(plugin, nullptr);
  EXPECT_EQ(plugin->model().shape().analytic_dim, 2);  // the parameter reached the model

  absl::StatusOr<std::unique_ptr<sim::TrueWorld>> world = models.worlds().Create(**scenario, 9);
  ASSERT_TRUE(world.ok()) << world.status();
  EXPECT_EQ((*world)->true_state().size(), 3u);
  EXPECT_TRUE(std::isnan((*world)->upper_bound()));
  // The factory hands the seed through: the same world as made by hand.
  absl::StatusOr<std::unique_ptr<sim::PluginWorld>> by_hand =
      sim::PluginWorld::Create(plugin->shared_model(), 9);
  ASSERT_TRUE(by_hand.ok()) << by_hand.status();
  EXPECT_EQ((*world)->true_state(), (*by_hand)->true_state());

  // A built-in model's world still comes from its own factory.
  absl::StatusOr<std::shared_ptr<const Scenario>> localization =
      server::ScenarioFromProto(v1::SessionConfig(), &models.codecs(), "config");
  ASSERT_TRUE(localization.ok()) << localization.status();
  EXPECT_TRUE(models.worlds().Create(**localization, 9).ok());
}

TEST(ModelCatalogTest, APluginThatDoesNotLoadIsRefused) {
  absl::StatusOr<std::shared_ptr<const ModelCatalog>> missing =
      ModelCatalog::WithPluginDirectory("/no/such/dir");
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kFailedPrecondition) << missing.status();
  EXPECT_THAT(std::string(missing.status().message()), HasSubstr("/no/such/dir"));

  PluginDirectory dir;
  dir.Add(RBPLAN_LIGHT_DARK_PATH, "liblight_dark.so");
  dir.Add(RBPLAN_FIXTURE_PATH_WRONG_ABI, "libwrong.so");
  absl::StatusOr<std::shared_ptr<const ModelCatalog>> broken =
      ModelCatalog::WithPluginDirectory(dir.path());
  EXPECT_EQ(broken.status().code(), absl::StatusCode::kFailedPrecondition) << broken.status();
  EXPECT_THAT(std::string(broken.status().message()), HasSubstr("libwrong.so"));
}

TEST(ModelCatalogTest, SimRefusesAModelItCannotMakeAWorldFor) {
  // Without the plug-ins rbplan-sim could create light-dark sessions but
  // never their worlds: refused at once, pointing at the flag.
  const absl::Status unknown =
      sim::CheckModelKnown(LightDarkConfig(3), *ModelCatalog::BuiltIn());
  EXPECT_EQ(unknown.code(), absl::StatusCode::kInvalidArgument) << unknown;
  EXPECT_THAT(std::string(unknown.message()), HasSubstr("\"light-dark\""));
  EXPECT_THAT(std::string(unknown.message()), HasSubstr("--model-plugin-dir"));
  EXPECT_TRUE(sim::CheckModelKnown(v1::SessionConfig(), *ModelCatalog::BuiltIn()).ok());

  PluginDirectory dir;
  dir.Add(RBPLAN_LIGHT_DARK_PATH, "liblight_dark.so");
  absl::StatusOr<std::shared_ptr<const ModelCatalog>> catalog =
      ModelCatalog::WithPluginDirectory(dir.path());
  ASSERT_TRUE(catalog.ok()) << catalog.status();
  EXPECT_TRUE(sim::CheckModelKnown(LightDarkConfig(3), **catalog).ok());
  // A plug-in world maps no landmarks: no victims' columns, no --landmark_csv.
  absl::StatusOr<bool> maps = sim::RunMapsLandmarks(LightDarkConfig(3), **catalog);
  ASSERT_TRUE(maps.ok()) << maps.status();
  EXPECT_FALSE(*maps);
}

}  // namespace
}  // namespace rbplan::client
