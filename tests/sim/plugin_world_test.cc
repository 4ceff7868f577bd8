// The true world of a plug-in model (world/models/plugin/plugin_world.h) on
// real shared libraries built here: the example light-dark plug-in and the
// loader tests' line fixtures (tests/plugins/). Its statistics are checked
// against light-dark's closed form (docs/MODELS.md; examples/light_dark_plugin):
//
//   a move along axis i adds ±1 to x_i, and every coordinate gets N(0, σ_p²)
//   process noise; the observation is o = x' + v, v ~ N(0, σ(x'_1)² I) with
//   σ(x_1) = noise_floor + noise_slope · |x_1 − light|;
//
// Monte Carlo over many seeds, each estimate within kSigmas of its standard
// error, so that a wrong draw (the noise of the state before the step, the
// observation of the old state, a missing component) fails by many errors.

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/math/angles.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "plugins/model_plugin_library.h"
#include "tests/support/plugin_directory.h"
#include "world/models/plugin/plugin_world.h"

namespace rbplan::sim {
namespace {

using ::testing::HasSubstr;

// Five standard errors: with the dozen or so estimates below a false
// failure has a probability near 1e-5, and the seeds are fixed anyway.
constexpr double kSigmas = 5.0;

// Light-dark's actions (examples/light_dark_plugin/light_dark.cc).
constexpr int kDeclare = 0;
constexpr int kPlusX1 = 1;
constexpr int kPlusX2 = 3;

// The plug-ins, loaded from copies in a directory of their own
// (tests/support/plugin_directory.h: modes 0755, which the loader needs
// whatever the build tree's umask made).
class Plugins {
 public:
  std::shared_ptr<const PluginModelFamily> Load(const std::string& built,
                                                const std::string& name) {
    absl::StatusOr<std::shared_ptr<const PluginModelFamily>> family =
        plugins::LoadModelPlugin(directory_.Add(built, name));
    EXPECT_TRUE(family.ok()) << family.status();
    return family.ok() ? *family : nullptr;
  }

 private:
  rbplan::testing::PluginDirectory directory_;
};

std::shared_ptr<const PluginModel> MakeModel(const PluginModelFamily& family,
                                             const std::map<std::string, double>& given) {
  absl::StatusOr<std::vector<double>> values = family.ResolveParameters(given, "parameters");
  EXPECT_TRUE(values.ok()) << values.status();
  if (!values.ok()) return nullptr;
  absl::StatusOr<std::shared_ptr<const PluginModel>> model = family.Create(*values, "parameters");
  EXPECT_TRUE(model.ok()) << model.status();
  return model.ok() ? *model : nullptr;
}

std::unique_ptr<PluginWorld> MakeWorld(std::shared_ptr<const PluginModel> model, uint64_t seed) {
  absl::StatusOr<std::unique_ptr<PluginWorld>> world = PluginWorld::Create(std::move(model), seed);
  EXPECT_TRUE(world.ok()) << world.status();
  return world.ok() ? *std::move(world) : nullptr;
}

// Sample moments of one variable: mean, variance, and their standard errors
// for a Gaussian (σ/√n and σ²·√(2/(n−1))).
struct Moments {
  double mean = 0.0;
  double variance = 0.0;
  double mean_error = 0.0;
  double variance_error = 0.0;
};

Moments MomentsOf(const std::vector<double>& x) {
  const double n = static_cast<double>(x.size());
  Moments m;
  for (double v : x) m.mean += v;
  m.mean /= n;
  for (double v : x) m.variance += (v - m.mean) * (v - m.mean);
  m.variance /= n - 1.0;
  m.mean_error = std::sqrt(m.variance / n);
  m.variance_error = m.variance * std::sqrt(2.0 / (n - 1.0));
  return m;
}

// The sample covariance of two variables and its standard error when they
// are independent (σ_x σ_y / √n).
double Covariance(const std::vector<double>& x, const std::vector<double>& y) {
  const Moments mx = MomentsOf(x), my = MomentsOf(y);
  double sum = 0.0;
  for (size_t i = 0; i < x.size(); ++i) sum += (x[i] - mx.mean) * (y[i] - my.mean);
  return sum / (static_cast<double>(x.size()) - 1.0);
}
double IndependentCovarianceError(const std::vector<double>& x, const std::vector<double>& y) {
  return std::sqrt(MomentsOf(x).variance * MomentsOf(y).variance / static_cast<double>(x.size()));
}

void ExpectGaussian(const std::vector<double>& x, double mean, double variance,
                    const std::string& what) {
  const Moments m = MomentsOf(x);
  EXPECT_NEAR(m.mean, mean, kSigmas * m.mean_error) << what << ": mean";
  EXPECT_NEAR(m.variance, variance, kSigmas * m.variance_error) << what << ": variance";
}

class PluginWorldTest : public ::testing::Test {
 protected:
  void SetUp() override {
    light_dark_ = plugins_.Load(RBPLAN_LIGHT_DARK_PATH, "liblight_dark.so");
    ASSERT_NE(light_dark_, nullptr);
  }

  Plugins plugins_;
  std::shared_ptr<const PluginModelFamily> light_dark_;
};

TEST_F(PluginWorldTest, StartStateIsTheInitialBelief) {
  // Every coordinate ~ N(start, start_stddev²), independently: x1 from
  // sample_initial_sampled, the rest from initial_analytic.
  const double start = 2.0, start_stddev = 1.5;
  const auto model =
      MakeModel(*light_dark_, {{"dimension", 3}, {"start", start}, {"start_stddev", start_stddev}});
  ASSERT_NE(model, nullptr);
  constexpr int kSeeds = 20000;
  std::vector<std::vector<double>> component(3);
  for (int seed = 0; seed < kSeeds; ++seed) {
    const auto world = MakeWorld(model, seed);
    ASSERT_NE(world, nullptr);
    const std::vector<double> state = world->true_state();
    ASSERT_EQ(state.size(), 3u);
    for (int c = 0; c < 3; ++c) component[c].push_back(state[c]);
  }
  for (int c = 0; c < 3; ++c) {
    ExpectGaussian(component[c], start, start_stddev * start_stddev, "x" + std::to_string(c + 1));
  }
  EXPECT_NEAR(Covariance(component[0], component[1]), 0.0,
              kSigmas * IndependentCovarianceError(component[0], component[1]));
  EXPECT_NEAR(Covariance(component[1], component[2]), 0.0,
              kSigmas * IndependentCovarianceError(component[1], component[2]));
}

TEST_F(PluginWorldTest, TransitionMovesLinearlyWithGaussianNoise) {
  // x' − x = move + N(0, σ_p² I), for the sampled x1 and the analytic rest,
  // whichever axis the action moves.
  const double process_stddev = 0.3;
  const auto model = MakeModel(*light_dark_, {{"dimension", 3}, {"process_stddev", process_stddev}});
  ASSERT_NE(model, nullptr);
  constexpr int kSeeds = 20000;
  for (const int action : {kPlusX1, kPlusX2}) {
    std::vector<std::vector<double>> delta(3);
    for (int seed = 0; seed < kSeeds; ++seed) {
      const auto world = MakeWorld(model, seed);
      ASSERT_NE(world, nullptr);
      const std::vector<double> before = world->true_state();
      ASSERT_TRUE(world->Step(action).ok());
      const std::vector<double> after = world->true_state();
      for (int c = 0; c < 3; ++c) delta[c].push_back(after[c] - before[c]);
    }
    for (int c = 0; c < 3; ++c) {
      const bool moved = (action == kPlusX1 && c == 0) || (action == kPlusX2 && c == 1);
      ExpectGaussian(delta[c], moved ? 1.0 : 0.0, process_stddev * process_stddev,
                     "action " + std::to_string(action) + ", x" + std::to_string(c + 1));
    }
    EXPECT_NEAR(Covariance(delta[0], delta[1]), 0.0,
                kSigmas * IndependentCovarianceError(delta[0], delta[1]));
    EXPECT_NEAR(Covariance(delta[1], delta[2]), 0.0,
                kSigmas * IndependentCovarianceError(delta[1], delta[2]));
  }
}

TEST_F(PluginWorldTest, ObservationSeesTheNewStateWithItsNoise) {
  // o − x' ~ N(0, σ(x'_1)² I): standardized by σ at the state the action led
  // to, every component is N(0, 1) and they are uncorrelated. The action
  // moves x1 by one unit, so σ at the state before (slope 0.5: half a unit
  // off) or an observation of the state before (its x1 one unit off) would
  // miss by hundreds of standard errors.
  const double light = 5.0, noise_floor = 0.2, noise_slope = 0.5;
  const auto model = MakeModel(*light_dark_, {{"dimension", 3},
                                              {"light", light},
                                              {"noise_floor", noise_floor},
                                              {"noise_slope", noise_slope}});
  ASSERT_NE(model, nullptr);
  constexpr int kSeeds = 20000;
  std::vector<std::vector<double>> standardized(3);
  for (int seed = 0; seed < kSeeds; ++seed) {
    const auto world = MakeWorld(model, seed);
    ASSERT_NE(world, nullptr);
    absl::StatusOr<WorldStep> step = world->Step(kPlusX1);
    ASSERT_TRUE(step.ok()) << step.status();
    ASSERT_EQ(step->observation.size(), 3u);
    const std::vector<double> state = world->true_state();
    const double sigma = noise_floor + noise_slope * std::abs(state[0] - light);
    for (int c = 0; c < 3; ++c) {
      standardized[c].push_back((step->observation[c] - state[c]) / sigma);
    }
  }
  for (int c = 0; c < 3; ++c) {
    ExpectGaussian(standardized[c], 0.0, 1.0, "standardized o" + std::to_string(c + 1));
  }
  EXPECT_NEAR(Covariance(standardized[0], standardized[1]), 0.0,
              kSigmas * IndependentCovarianceError(standardized[0], standardized[1]));
  EXPECT_NEAR(Covariance(standardized[0], standardized[2]), 0.0,
              kSigmas * IndependentCovarianceError(standardized[0], standardized[2]));
}

TEST_F(PluginWorldTest, SameSeedSameTrajectory) {
  const auto model = MakeModel(*light_dark_, {{"dimension", 4}});
  ASSERT_NE(model, nullptr);
  const auto a = MakeWorld(model, 42), b = MakeWorld(model, 42), other = MakeWorld(model, 43);
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  ASSERT_NE(other, nullptr);
  EXPECT_EQ(a->true_state(), b->true_state());
  EXPECT_NE(a->true_state(), other->true_state());
  for (const int action : {1, 3, 5, 2, 8, 7}) {
    absl::StatusOr<WorldStep> sa = a->Step(action), sb = b->Step(action);
    ASSERT_TRUE(sa.ok() && sb.ok());
    EXPECT_EQ(sa->observation, sb->observation);  // bit for bit
    EXPECT_EQ(sa->reward, sb->reward);
    EXPECT_EQ(a->true_state(), b->true_state());
  }
  EXPECT_EQ(a->discounted_return(), b->discounted_return());
}

TEST_F(PluginWorldTest, DeclaringInsideTheGoalEndsWithTheGoalReward) {
  // Start at the origin, almost surely: the first declare is a goal, worth
  // goal_reward − step_cost, and ends the episode.
  const auto model = MakeModel(*light_dark_, {{"dimension", 4},
                                              {"start", 0.0},
                                              {"start_stddev", 0.001},
                                              {"goal_reward", 100.0},
                                              {"step_cost", 1.0}});
  ASSERT_NE(model, nullptr);
  const auto world = MakeWorld(model, 7);
  ASSERT_NE(world, nullptr);
  absl::StatusOr<WorldStep> step = world->Step(kDeclare);
  ASSERT_TRUE(step.ok()) << step.status();
  EXPECT_EQ(step->outcome, EpisodeOutcome::kTerminal);
  EXPECT_EQ(world->outcome(), EpisodeOutcome::kTerminal);
  EXPECT_TRUE(world->done());
  EXPECT_EQ(world->outcome_name(), "goal");
  EXPECT_EQ(world->terminal_event(), 0);
  EXPECT_DOUBLE_EQ(step->reward, 99.0);
  EXPECT_DOUBLE_EQ(world->undiscounted_return(), 99.0);
  EXPECT_DOUBLE_EQ(world->discounted_return(), 99.0);  // the first step is undiscounted
  EXPECT_EQ(world->steps(), 1);
}

TEST_F(PluginWorldTest, DeclaringOutsideTheGoalIsAMissAndReturnsAreDiscounted) {
  // Start far from the origin: move once (−step_cost), then declare, a miss
  // (−miss_penalty − step_cost) discounted once.
  const auto model = MakeModel(*light_dark_, {{"dimension", 2},
                                              {"start", 20.0},
                                              {"start_stddev", 0.001},
                                              {"miss_penalty", 50.0},
                                              {"step_cost", 2.0},
                                              {"discount", 0.5}});
  ASSERT_NE(model, nullptr);
  const auto world = MakeWorld(model, 7);
  ASSERT_NE(world, nullptr);
  ASSERT_TRUE(world->Step(kPlusX1).ok());
  EXPECT_FALSE(world->done());
  absl::StatusOr<WorldStep> step = world->Step(kDeclare);
  ASSERT_TRUE(step.ok()) << step.status();
  EXPECT_EQ(step->outcome, EpisodeOutcome::kTerminal);
  EXPECT_EQ(world->outcome_name(), "miss");
  EXPECT_EQ(world->terminal_event(), 1);
  EXPECT_DOUBLE_EQ(step->reward, -52.0);
  EXPECT_DOUBLE_EQ(world->undiscounted_return(), -54.0);
  EXPECT_DOUBLE_EQ(world->discounted_return(), -2.0 + 0.5 * -52.0);
}

TEST_F(PluginWorldTest, StepAfterTheEndIsRefused) {
  const auto model = MakeModel(*light_dark_, {{"dimension", 2}});
  ASSERT_NE(model, nullptr);
  const auto world = MakeWorld(model, 3);
  ASSERT_NE(world, nullptr);
  ASSERT_TRUE(world->Step(kDeclare).ok());
  ASSERT_TRUE(world->done());
  const std::vector<double> state = world->true_state();
  const absl::StatusOr<WorldStep> again = world->Step(kPlusX1);
  EXPECT_EQ(again.status().code(), absl::StatusCode::kFailedPrecondition) << again.status();
  EXPECT_THAT(std::string(again.status().message()), HasSubstr("has ended"));
  EXPECT_EQ(world->true_state(), state);
  EXPECT_EQ(world->steps(), 1);
}

TEST_F(PluginWorldTest, UnknownActionIsInvalidArgument) {
  const auto model = MakeModel(*light_dark_, {{"dimension", 2}});  // 5 actions
  ASSERT_NE(model, nullptr);
  const auto world = MakeWorld(model, 3);
  ASSERT_NE(world, nullptr);
  EXPECT_EQ(world->num_actions(), 5);
  EXPECT_EQ(world->Step(5).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(world->Step(-1).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(world->steps(), 0);
}

TEST_F(PluginWorldTest, StepLimitEndsTheEpisode) {
  const auto model = MakeModel(*light_dark_, {{"dimension", 2}, {"max_steps", 3}});
  ASSERT_NE(model, nullptr);
  const auto world = MakeWorld(model, 3);
  ASSERT_NE(world, nullptr);
  EXPECT_EQ(world->max_steps(), 3);
  for (int k = 1; k <= 3; ++k) {
    absl::StatusOr<WorldStep> step = world->Step(kPlusX1);
    ASSERT_TRUE(step.ok()) << step.status();
    EXPECT_EQ(step->outcome, k < 3 ? EpisodeOutcome::kRunning : EpisodeOutcome::kStepLimit);
  }
  EXPECT_EQ(world->outcome_name(), "step-limit");
  EXPECT_EQ(world->terminal_event(), -1);
}

TEST_F(PluginWorldTest, UpperBoundIsUnknown) {
  const auto model = MakeModel(*light_dark_, {});
  ASSERT_NE(model, nullptr);
  const auto world = MakeWorld(model, 1);
  ASSERT_NE(world, nullptr);
  EXPECT_TRUE(std::isnan(world->upper_bound()));
}

TEST(PluginWorldFixtureTest, NoiseFreeAnalyticPartStaysPut) {
  // The line fixture's Q is 0: positive semidefinite without a Cholesky
  // factor. The beacon b must come through unchanged (F = 1, b = 0), not as
  // NaN nor refused.
  Plugins plugins;
  const auto family = plugins.Load(RBPLAN_FIXTURE_PATH_LINE, "libline.so");
  ASSERT_NE(family, nullptr);
  const auto model = MakeModel(*family, {});
  ASSERT_NE(model, nullptr);
  const auto world = MakeWorld(model, 5);
  ASSERT_NE(world, nullptr);
  const double beacon = world->true_state()[1];
  ASSERT_TRUE(std::isfinite(beacon));
  for (int k = 0; k < 5 && !world->done(); ++k) {
    absl::StatusOr<WorldStep> step = world->Step(2);
    ASSERT_TRUE(step.ok()) << step.status();
    EXPECT_EQ(world->true_state()[1], beacon);
    EXPECT_TRUE(std::isfinite(step->observation[0]));
  }
}

TEST(PluginWorldFixtureTest, AngleComponentsAreWrapped) {
  // The angle fixture: x a heading that turns about one radian per "right",
  // the observation b − x a bearing. Both leave (−π, π] within a few steps
  // unwrapped; the world must wrap them, and the bearing must still be b − x
  // up to its noise (variance 0.25) modulo a turn.
  Plugins plugins;
  const auto family = plugins.Load(RBPLAN_FIXTURE_PATH_ANGLE, "libangle.so");
  ASSERT_NE(family, nullptr);
  const auto model = MakeModel(*family, {});
  ASSERT_NE(model, nullptr);
  int steps = 0;
  for (int seed = 0; seed < 200; ++seed) {
    const auto world = MakeWorld(model, seed);
    ASSERT_NE(world, nullptr);
    while (!world->done()) {
      absl::StatusOr<WorldStep> step = world->Step(2);
      ASSERT_TRUE(step.ok()) << step.status();
      ++steps;
      const std::vector<double> state = world->true_state();
      EXPECT_GT(state[0], -kPi);
      EXPECT_LE(state[0], kPi);
      EXPECT_GT(step->observation[0], -kPi);
      EXPECT_LE(step->observation[0], kPi);
      // Ten noise standard deviations, after the nearest whole turn.
      EXPECT_LT(std::abs(WrapAngle(step->observation[0] - (state[1] - state[0]))), 5.0)
          << "seed " << seed;
    }
  }
  EXPECT_GT(steps, 1000);  // most episodes run to the step limit of 20
}

TEST(PluginWorldFixtureTest, NonFiniteMeasurementIsThePluginsFault) {
  // The nan fixture measures NaN once |x| > 0.5: moving right twice gets
  // there. The step is refused naming the plug-in, and the world is left as
  // it was before the step.
  Plugins plugins;
  const auto family = plugins.Load(RBPLAN_FIXTURE_PATH_NAN, "libnan.so");
  ASSERT_NE(family, nullptr);
  const auto model = MakeModel(*family, {});
  ASSERT_NE(model, nullptr);
  const auto world = MakeWorld(model, 5);
  ASSERT_NE(world, nullptr);
  absl::Status refused;
  std::vector<double> before;
  int steps_before = 0;
  for (int k = 0; k < 10 && refused.ok() && !world->done(); ++k) {
    before = world->true_state();
    steps_before = world->steps();
    refused = world->Step(2).status();
  }
  ASSERT_FALSE(refused.ok()) << "the fixture never measured NaN";
  EXPECT_EQ(refused.code(), absl::StatusCode::kFailedPrecondition) << refused;
  EXPECT_THAT(std::string(refused.message()), HasSubstr("line-nan"));
  EXPECT_THAT(std::string(refused.message()), HasSubstr("not finite"));
  EXPECT_EQ(world->true_state(), before);
  EXPECT_EQ(world->steps(), steps_before);
  EXPECT_FALSE(world->done());
}

}  // namespace
}  // namespace rbplan::sim
