// Model plug-ins end to end on real shared libraries (tests/plugins): what
// the loader takes and refuses (ABI version, entry point, table, the files'
// owners and modes, links out of the directory, names taken), parameter
// values checked against the family's schema, and the contract checker's
// verdict on the example light-dark plug-in and on fixtures that each break
// one rule. The light-dark numbers are checked against its closed forms.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "core/plugin/model_contract.h"
#include "plugins/model_plugin_library.h"
#include "tests/support/plugin_directory.h"

namespace rbplan::plugins {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

using rbplan::testing::PluginDirectory;

std::string Message(const absl::Status& status) { return std::string(status.message()); }

TEST(ModelPluginLoaderTest, LoadsTheExampleAndDescribesItsFamily) {
  PluginDirectory dir;
  absl::StatusOr<std::shared_ptr<const PluginModelFamily>> family =
      LoadModelPlugin(dir.Add(RBPLAN_LIGHT_DARK_PATH, "liblight_dark.so"));
  ASSERT_TRUE(family.ok()) << family.status();
  EXPECT_EQ((*family)->name(), "light-dark");
  EXPECT_EQ((*family)->version(), "1.0.0");
  EXPECT_TRUE((*family)->has_rollout_policy());
  EXPECT_TRUE((*family)->has_leaf_value());
  EXPECT_TRUE((*family)->has_full_state_views());
  ASSERT_FALSE((*family)->parameters().empty());
  EXPECT_EQ((*family)->parameters()[0].name, "dimension");
  EXPECT_TRUE((*family)->parameters()[0].integer);
}

TEST(ModelPluginLoaderTest, RefusesAnotherAbiVersionNamingBoth) {
  PluginDirectory dir;
  const absl::Status status =
      LoadModelPlugin(dir.Add(RBPLAN_FIXTURE_PATH_WRONG_ABI, "a.so")).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(Message(status),
              HasSubstr(absl::StrCat("built for model ABI version ", RBPLAN_MODEL_ABI_VERSION + 98,
                                     "; this rbplan speaks version ", RBPLAN_MODEL_ABI_VERSION)));
}

// The fields added at the end of version 1's table: a table that stops
// before them (table_size) loads without them, whatever bytes follow it;
// the three full-state views come together or not at all.
TEST(ModelPluginLoaderTest, ReadsTheFieldsAddedToVersionOneOnlyWhenTheTableHasThem) {
  PluginDirectory dir;
  absl::StatusOr<std::shared_ptr<const PluginModelFamily>> old_table =
      LoadModelPlugin(dir.Add(RBPLAN_FIXTURE_PATH_V1_TABLE, "v1.so"));
  ASSERT_TRUE(old_table.ok()) << old_table.status();
  EXPECT_FALSE((*old_table)->has_full_state_views());
  absl::StatusOr<std::shared_ptr<const PluginModelFamily>> views =
      LoadModelPlugin(dir.Add(RBPLAN_FIXTURE_PATH_VIEWS, "views.so"));
  ASSERT_TRUE(views.ok()) << views.status();
  EXPECT_TRUE((*views)->has_full_state_views());
  absl::StatusOr<std::shared_ptr<const PluginModelFamily>> line =
      LoadModelPlugin(dir.Add(RBPLAN_FIXTURE_PATH_LINE, "line.so"));
  ASSERT_TRUE(line.ok()) << line.status();
  EXPECT_FALSE((*line)->has_full_state_views());
  const absl::Status short_table =
      LoadModelPlugin(dir.Add(RBPLAN_FIXTURE_PATH_SHORT_TABLE, "short.so")).status();
  EXPECT_EQ(short_table.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(Message(short_table),
              HasSubstr(absl::StrCat("its table has ", offsetof(rbplan_model_plugin, leaf_value),
                                     " bytes, version 1's has at least ",
                                     offsetof(rbplan_model_plugin, sample_transition))));
  const absl::Status partial =
      LoadModelPlugin(dir.Add(RBPLAN_FIXTURE_PATH_PARTIAL_VIEWS, "partial.so")).status();
  EXPECT_EQ(partial.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(Message(partial), HasSubstr("its table has sample_transition but no "
                                          "sample_observation (the full-state views come all "
                                          "three or none)"));
}

TEST(ModelPluginLoaderTest, RefusesWhatIsNoPluginOrAnIncompleteOne) {
  PluginDirectory dir;
  EXPECT_THAT(Message(LoadModelPlugin(dir.Add(RBPLAN_FIXTURE_PATH_NO_ENTRY, "b.so")).status()),
              HasSubstr("exports no rbplan_get_model_plugin()"));
  EXPECT_THAT(
      Message(LoadModelPlugin(dir.Add(RBPLAN_FIXTURE_PATH_MISSING_FUNCTION, "c.so")).status()),
      HasSubstr("its table has no measure"));
  EXPECT_THAT(
      Message(LoadModelPlugin(dir.Add(RBPLAN_FIXTURE_PATH_BAD_DEFAULT, "d.so")).status()),
      HasSubstr("parameter noise: its default 50 is not a number in its bounds [0.01, 10]"));
  // Not a shared library at all.
  const std::string text = (fs::path(dir.path()) / "e.so").string();
  {
    std::FILE* f = std::fopen(text.c_str(), "w");
    std::fputs("not ELF", f);
    std::fclose(f);
  }
  chmod(text.c_str(), 0644);
  EXPECT_THAT(Message(LoadModelPlugin(text).status()), HasSubstr("cannot be loaded"));
  EXPECT_THAT(Message(LoadModelPlugin(dir.path() + "/missing.so").status()),
              HasSubstr("No such file"));
}

TEST(ModelPluginLoaderTest, RefusesFilesOthersCanChangeAndSaysSo) {
  PluginDirectory dir;
  const std::string writable = dir.Add(RBPLAN_FIXTURE_PATH_LINE, "line.so", 0775);
  const absl::Status status = LoadModelPlugin(writable).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(Message(status), HasSubstr("is writable by its group or others (mode 775)"));
  chmod(writable.c_str(), 0755);
  EXPECT_TRUE(LoadModelPlugin(writable).ok());
  // The directory too: whoever can write it can swap the file.
  chmod(dir.path().c_str(), 0777);
  EXPECT_THAT(Message(LoadModelPlugin(writable).status()),
              HasSubstr("its directory " + fs::canonical(dir.path()).string() +
                        " is writable by its group or others (mode 777)"));
  chmod(dir.path().c_str(), 0755);
  if (geteuid() == 0) {
    // Root may hand the file to another user: owned by neither root nor us.
    ASSERT_EQ(chown(writable.c_str(), 4242, 4242), 0);
    EXPECT_THAT(Message(LoadModelPlugin(writable).status()), HasSubstr("is owned by uid 4242"));
  }
}

TEST(ModelPluginDirectoryTest, LoadsEveryPluginOnceByName) {
  PluginDirectory dir;
  const std::string light = dir.Add(RBPLAN_LIGHT_DARK_PATH, "liblight_dark.so");
  dir.Add(RBPLAN_FIXTURE_PATH_LINE, "libline.so");
  // A link inside the directory to a plug-in in it: loaded once.
  fs::create_symlink(light, fs::path(dir.path()) / "liblight_dark.so.1.so");
  absl::StatusOr<ModelPluginSet> set = ModelPluginSet::LoadDirectory(dir.path(), {"localization"});
  ASSERT_TRUE(set.ok()) << set.status();
  ASSERT_EQ(set->families().size(), 2u);
  EXPECT_EQ(set->families()[0]->name(), "light-dark");
  EXPECT_EQ(set->families()[1]->name(), "line");
  EXPECT_NE(set->Find("line"), nullptr);
  EXPECT_EQ(set->Find("localization"), nullptr);
}

TEST(ModelPluginDirectoryTest, RefusesLinksOutNamesTakenAndBuiltInNames) {
  {
    PluginDirectory dir, elsewhere;
    const std::string outside = elsewhere.Add(RBPLAN_FIXTURE_PATH_LINE, "line.so");
    fs::create_symlink(outside, fs::path(dir.path()) / "line.so");
    EXPECT_THAT(Message(ModelPluginSet::LoadDirectory(dir.path(), {}).status()),
                HasSubstr("is a link to " + fs::canonical(outside).string() + ", outside"));
  }
  {
    PluginDirectory dir;
    dir.Add(RBPLAN_FIXTURE_PATH_LINE, "a.so");
    dir.Add(RBPLAN_FIXTURE_PATH_LINE, "b.so");
    EXPECT_THAT(Message(ModelPluginSet::LoadDirectory(dir.path(), {}).status()),
                HasSubstr("its model name line is taken by " + dir.path() + "/a.so"));
  }
  {
    PluginDirectory dir;
    dir.Add(RBPLAN_FIXTURE_PATH_LINE, "a.so");
    EXPECT_THAT(Message(ModelPluginSet::LoadDirectory(dir.path(), {"line"}).status()),
                HasSubstr("is a model built into rbplan"));
  }
  EXPECT_THAT(Message(ModelPluginSet::LoadDirectory("/no/such/dir", {}).status()),
              HasSubstr("--model-plugin-dir /no/such/dir"));
}

class LineFamilyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<std::shared_ptr<const PluginModelFamily>> loaded =
        LoadModelPlugin(dir_.Add(RBPLAN_FIXTURE_PATH_LINE, "line.so"));
    ASSERT_TRUE(loaded.ok()) << loaded.status();
    family_ = *loaded;
  }
  PluginDirectory dir_;
  std::shared_ptr<const PluginModelFamily> family_;
};

TEST_F(LineFamilyTest, ParametersAreCheckedByNameAgainstTheSchema) {
  const std::string field = "session_config.named.parameters";
  absl::StatusOr<std::vector<double>> defaults = family_->ResolveParameters({}, field);
  ASSERT_TRUE(defaults.ok());
  EXPECT_EQ(*defaults, (std::vector<double>{0.25, 3}));
  absl::StatusOr<std::vector<double>> given = family_->ResolveParameters({{"rooms", 5}}, field);
  ASSERT_TRUE(given.ok());
  EXPECT_EQ(*given, (std::vector<double>{0.25, 5}));
  const auto refused = [&](const std::map<std::string, double>& values) {
    const absl::Status status = family_->ResolveParameters(values, field).status();
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
    return Message(status);
  };
  EXPECT_THAT(refused({{"walls", 1}}),
              HasSubstr("session_config.named.parameters.walls: model line has no such parameter"));
  EXPECT_THAT(refused({{"noise", 11}}), HasSubstr("parameters.noise: 11 is outside [0.01, 10]"));
  EXPECT_THAT(refused({{"noise", std::nan("")}}), HasSubstr("parameters.noise: nan is outside"));
  EXPECT_THAT(refused({{"rooms", 2.5}}), HasSubstr("parameters.rooms: must be a whole number"));
}

TEST_F(LineFamilyTest, ThePluginsOwnRefusalNamesTheFieldAndItsReason) {
  const absl::Status status = family_->Create({0.25, 7}, "session_config.named.parameters").status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(Message(status), HasSubstr("session_config.named.parameters: model line: rooms: 7 rooms"));
  absl::StatusOr<std::shared_ptr<const PluginModel>> model =
      family_->Create({0.25, 3}, "session_config.named.parameters");
  ASSERT_TRUE(model.ok()) << model.status();
  EXPECT_EQ((*model)->action_name(2), "right");
  EXPECT_EQ((*model)->state_component_name(1), "b");
  EXPECT_EQ((*model)->terminal_event_reward(0), 10.0);
  const double nan = std::nan("");
  EXPECT_THAT(Message((*model)->CheckObservation(&nan)),
              HasSubstr("observation[0]: must be finite"));
}

TEST(ModelPluginShapeTest, AShapeBeyondTheHostsBoundsIsThePluginsFault) {
  PluginDirectory dir;
  absl::StatusOr<std::shared_ptr<const PluginModelFamily>> family =
      LoadModelPlugin(dir.Add(RBPLAN_FIXTURE_PATH_HUGE_SHAPE, "huge.so"));
  ASSERT_TRUE(family.ok()) << family.status();
  const absl::Status status = (*family)->Create({0.25, 3}, "p").status();
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(Message(status), HasSubstr("analytic_dim = 1000, outside [1, 16]"));
}

// The light-dark plug-in against its definition (examples/light_dark_plugin):
// sigma(x1) = floor + slope |x1 - L|; o = x; F = I, b = the move, Q = q^2 I.
TEST(LightDarkPluginTest, NumbersAreTheModelsClosedForms) {
  PluginDirectory dir;
  absl::StatusOr<std::shared_ptr<const PluginModelFamily>> family =
      LoadModelPlugin(dir.Add(RBPLAN_LIGHT_DARK_PATH, "ld.so"));
  ASSERT_TRUE(family.ok()) << family.status();
  absl::StatusOr<std::vector<double>> values = (*family)->ResolveParameters(
      {{"dimension", 3}, {"light", 5}, {"noise_floor", 0.1}, {"noise_slope", 0.5}}, "p");
  ASSERT_TRUE(values.ok()) << values.status();
  absl::StatusOr<std::shared_ptr<const PluginModel>> model = (*family)->Create(*values, "p");
  ASSERT_TRUE(model.ok()) << model.status();
  const PluginModel& m = **model;
  EXPECT_EQ(m.shape().sampled_dim, 1);
  EXPECT_EQ(m.shape().analytic_dim, 2);
  EXPECT_EQ(m.shape().num_actions, 7);
  const double x1 = 1.0;
  const double analytic[2] = {-0.5, 2.0};
  double r[9];
  m.ObservationNoise(&x1, r);
  const double sigma = 0.1 + 0.5 * std::abs(1.0 - 5.0);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) EXPECT_DOUBLE_EQ(r[i + 3 * j], i == j ? sigma * sigma : 0.0);
  }
  double z[3];
  m.Measure(&x1, analytic, z);
  EXPECT_EQ(z[0], 1.0);
  EXPECT_EQ(z[1], -0.5);
  EXPECT_EQ(z[2], 2.0);
  // Action 4 is "-x2": b = (-1, 0).
  EXPECT_EQ(m.action_name(4), "-x2");
  double f[4], b[2], q[4];
  m.AnalyticTransition(&x1, &x1, 4, f, b, q);
  EXPECT_EQ(b[0], -1.0);
  EXPECT_EQ(b[1], 0.0);
  EXPECT_EQ(f[0], 1.0);
  EXPECT_EQ(f[1], 0.0);
  EXPECT_DOUBLE_EQ(q[0], 0.05 * 0.05);
  // Declaring at |x| = sqrt(1 + 0.25 + 4) > 1: a miss; at the origin, a goal.
  EXPECT_EQ(m.EvaluateStep(&x1, analytic, 0).terminal_event, 1);
  const double origin_pi = 0.0, origin[2] = {0.0, 0.3};
  EXPECT_EQ(m.EvaluateStep(&origin_pi, origin, 0).terminal_event, 0);
  EXPECT_EQ(m.EvaluateStep(&origin_pi, origin, 3).terminal_event, -1);
  // The rollout heads home along the farthest axis: x3 = 2 → "-x3" (6).
  EXPECT_EQ(m.RolloutAction(&x1, analytic), 6);
}

TEST(ModelContractTest, TheExamplePassesAtEverySize) {
  PluginDirectory dir;
  absl::StatusOr<std::shared_ptr<const PluginModelFamily>> family =
      LoadModelPlugin(dir.Add(RBPLAN_LIGHT_DARK_PATH, "ld.so"));
  ASSERT_TRUE(family.ok()) << family.status();
  for (int d = 2; d <= 12; d += 5) {
    absl::StatusOr<std::vector<double>> values =
        (*family)->ResolveParameters({{"dimension", d}}, "p");
    ASSERT_TRUE(values.ok());
    const std::vector<ContractCheck> checks = CheckModelContract(**family, *values);
    EXPECT_EQ(checks.size(), 7u);  // with the full-state views' check
    EXPECT_TRUE(ContractStatus(checks).ok()) << "d = " << d << ": " << ContractStatus(checks);
  }
}

// Each fixture breaks one rule: that check fails, naming why. (A model that
// draws its own randomness also fails the checks that compare two models and
// two threads: those differ for the same reason.)
struct BrokenRule {
  const char* path;
  const char* failing_check;
  const char* reason;
};

class ModelContractBreachTest : public ::testing::TestWithParam<BrokenRule> {};

TEST_P(ModelContractBreachTest, TheBrokenRuleFailsNamingWhy) {
  PluginDirectory dir;
  absl::StatusOr<std::shared_ptr<const PluginModelFamily>> family =
      LoadModelPlugin(dir.Add(GetParam().path, "broken.so"));
  ASSERT_TRUE(family.ok()) << family.status();
  absl::StatusOr<std::vector<double>> values = (*family)->ResolveParameters({}, "p");
  ASSERT_TRUE(values.ok());
  const std::vector<ContractCheck> checks = CheckModelContract(**family, *values);
  ASSERT_EQ(checks.size(), (*family)->has_full_state_views() ? 7u : 6u);
  EXPECT_TRUE(checks[0].result.ok()) << checks[0].result;  // it makes a model
  bool found = false;
  for (const ContractCheck& check : checks) {
    if (check.name.find(GetParam().failing_check) == std::string::npos) continue;
    found = true;
    EXPECT_FALSE(check.result.ok()) << check.name;
    EXPECT_THAT(Message(check.result), HasSubstr(GetParam().reason));
  }
  EXPECT_TRUE(found) << GetParam().failing_check;
  EXPECT_FALSE(ContractStatus(checks).ok());
}

INSTANTIATE_TEST_SUITE_P(
    Fixtures, ModelContractBreachTest,
    ::testing::Values(BrokenRule{RBPLAN_FIXTURE_PATH_NONDETERMINISTIC, "deterministic with a seed",
                                 "the same seed gave other numbers"},
                      BrokenRule{RBPLAN_FIXTURE_PATH_SHARED_STATE,
                                 "two models of the same parameters agree", "models share state"},
                      BrokenRule{RBPLAN_FIXTURE_PATH_NAN, "finite numbers", "measure[0] is nan"},
                      BrokenRule{RBPLAN_FIXTURE_PATH_ACCEPTS_NAN, "refuses NaN",
                                 "accepts an observation whose component 0 is NaN"},
                      BrokenRule{RBPLAN_FIXTURE_PATH_WRONG_VIEWS,
                                 "the full-state views draw the distribution the parts describe",
                                 "sample_observation's observation, coordinate 0: variance"},
                      BrokenRule{RBPLAN_FIXTURE_PATH_WRONG_LIKELIHOOD, "finite numbers",
                                 "observation_log_likelihood gives"}));

TEST(ModelContractTest, TheLineFixtureItselfPasses) {
  PluginDirectory dir;
  for (const char* path : {RBPLAN_FIXTURE_PATH_LINE, RBPLAN_FIXTURE_PATH_VIEWS}) {
    absl::StatusOr<std::shared_ptr<const PluginModelFamily>> family =
        LoadModelPlugin(dir.Add(path, fs::path(path).filename().string()));
    ASSERT_TRUE(family.ok()) << family.status();
    const std::vector<ContractCheck> checks = CheckModelContract(**family, {0.25, 3});
    EXPECT_EQ(checks.size(), (*family)->has_full_state_views() ? 7u : 6u) << path;
    EXPECT_TRUE(ContractStatus(checks).ok()) << path << ": " << ContractStatus(checks);
  }
}

}  // namespace
}  // namespace rbplan::plugins
