// Plug-in models in the core (issue 27, item 3): a light-dark plug-in, loaded
// from the real shared library, runs in every filter and planner through
// PluginScenario. Its beliefs are checked against independent references:
// with noise that does not depend on the state, the exact Kalman filter
// (every coordinate is then a one-dimensional linear-Gaussian chain); with
// noise that grows away from the light, a SIR filter of 100,000 particles.
// The capacity rungs give the same numbers, the planners are deterministic
// with a seed, a snapshot restores the belief, and a rollout policy the
// plug-in lacks is refused naming the field.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/agent/planning_agent.h"
#include "core/math/rng.h"
#include "core/models/plugin/plugin_agents.h"
#include "core/models/plugin/plugin_scenario.h"
#include "plugins/model_plugin_library.h"
#include "tests/support/plugin_directory.h"

namespace rbplan {
namespace {

using ::testing::HasSubstr;

// Light-dark's actions: 0 declares, 1 + 2j moves +1 along axis j, 2 + 2j -1.
constexpr int kPlusX1 = 1;
constexpr int kMinusX2 = 4;
constexpr int kPlusX3 = 5;

class PluginAgentTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    directory_ = new testing::PluginDirectory();
    absl::StatusOr<std::shared_ptr<const PluginModelFamily>> light_dark =
        plugins::LoadModelPlugin(directory_->Add(RBPLAN_LIGHT_DARK_PATH, "liblight_dark.so"));
    ASSERT_TRUE(light_dark.ok()) << light_dark.status();
    light_dark_ = new std::shared_ptr<const PluginModelFamily>(*light_dark);
    absl::StatusOr<std::shared_ptr<const PluginModelFamily>> line =
        plugins::LoadModelPlugin(directory_->Add(RBPLAN_FIXTURE_PATH_LINE, "libline.so"));
    ASSERT_TRUE(line.ok()) << line.status();
    line_ = new std::shared_ptr<const PluginModelFamily>(*line);
  }
  static void TearDownTestSuite() {
    delete light_dark_;
    delete line_;
    delete directory_;
  }

  static std::shared_ptr<const PluginModel> Model(const PluginModelFamily& family,
                                                  const std::map<std::string, double>& given) {
    absl::StatusOr<std::vector<double>> values = family.ResolveParameters(given, "parameters");
    EXPECT_TRUE(values.ok()) << values.status();
    absl::StatusOr<std::shared_ptr<const PluginModel>> model =
        family.Create(*values, "parameters");
    EXPECT_TRUE(model.ok()) << model.status();
    return *model;
  }
  static std::shared_ptr<const PluginModel> LightDark(
      const std::map<std::string, double>& given) {
    return Model(**light_dark_, given);
  }

  static AgentConfig Config(std::shared_ptr<const PluginModel> model, FilterKind filter,
                            int particles, uint64_t seed = 7) {
    AgentConfig config;
    config.scenario = std::make_shared<PluginScenario>(std::move(model));
    config.filter = filter;
    config.rbpf.num_particles = particles;
    config.sirpf.num_particles = particles;
    config.planner.algorithm =
        filter == FilterKind::kRbpf ? PlannerAlgorithm::kRbPomcpow : PlannerAlgorithm::kPomcpow;
    config.seed = seed;
    return config;
  }

  static std::unique_ptr<PlanningAgent> Agent(const AgentConfig& config) {
    EXPECT_TRUE(config.Validate().ok()) << config.Validate();
    absl::StatusOr<std::unique_ptr<PlanningAgent>> agent =
        PlanningAgent::Create(config, AgentCaches::Fresh());
    EXPECT_TRUE(agent.ok()) << agent.status();
    return agent.ok() ? *std::move(agent) : nullptr;
  }

  static testing::PluginDirectory* directory_;
  static std::shared_ptr<const PluginModelFamily>* light_dark_;
  static std::shared_ptr<const PluginModelFamily>* line_;
};

testing::PluginDirectory* PluginAgentTest::directory_ = nullptr;
std::shared_ptr<const PluginModelFamily>* PluginAgentTest::light_dark_ = nullptr;
std::shared_ptr<const PluginModelFamily>* PluginAgentTest::line_ = nullptr;

// One coordinate's exact Kalman filter: x' = x + u + w, w ~ N(0, q); z = x + v,
// v ~ N(0, r).
struct ScalarKalman {
  double mean;
  double variance;
  void Step(double u, double q, double z, double r) {
    mean += u;
    variance += q;
    const double gain = variance / (variance + r);
    mean += gain * (z - mean);
    variance *= 1.0 - gain;
  }
};

// A light-dark true trajectory's observations for `actions`, drawn with the
// model's own noise (constant noise `sigma`).
std::vector<std::vector<double>> Observations(int dimension, double start,
                                              const std::vector<int>& actions, double process,
                                              double sigma, uint64_t seed) {
  Rng rng(seed);
  std::vector<double> x(dimension, start);
  std::vector<std::vector<double>> out;
  for (const int action : actions) {
    std::vector<double> z(dimension);
    for (int j = 0; j < dimension; ++j) {
      const double move = action == 1 + 2 * j ? 1.0 : action == 2 + 2 * j ? -1.0 : 0.0;
      x[j] += move + process * rng.Normal();
      z[j] = x[j] + sigma * rng.Normal();
    }
    out.push_back(z);
  }
  return out;
}

TEST_F(PluginAgentTest, WithConstantNoiseTheRbpfIsTheExactKalmanFilter) {
  constexpr double kStart = 2.0, kStartStddev = 1.5, kProcess = 0.3, kSigma = 0.8;
  const std::shared_ptr<const PluginModel> model =
      LightDark({{"dimension", 3}, {"noise_slope", 0.0}, {"noise_floor", kSigma},
                 {"start", kStart}, {"start_stddev", kStartStddev},
                 {"process_stddev", kProcess}});
  std::unique_ptr<PlanningAgent> agent = Agent(Config(model, FilterKind::kRbpf, 4000));
  ASSERT_NE(agent, nullptr);
  const std::vector<int> actions = {kPlusX1, kMinusX2, kPlusX3, kMinusX2};
  const std::vector<std::vector<double>> observations =
      Observations(3, kStart, actions, kProcess, kSigma, 11);
  std::vector<ScalarKalman> exact(3, ScalarKalman{kStart, kStartStddev * kStartStddev});
  for (size_t t = 0; t < actions.size(); ++t) {
    ASSERT_TRUE(agent->UpdateBelief(actions[t], observations[t]).ok());
    for (int j = 0; j < 3; ++j) {
      const double move = actions[t] == 1 + 2 * j ? 1.0 : actions[t] == 2 + 2 * j ? -1.0 : 0.0;
      exact[j].Step(move, kProcess * kProcess, observations[t][j], kSigma * kSigma);
    }
  }
  // The analytic part (x2, x3) is the Kalman filter in every particle, to
  // rounding: the noise does not depend on the particle's x1.
  for (const ParticleView& particle : agent->Particles()) {
    ASSERT_EQ(particle.mean.size(), 2u);
    for (int j = 0; j < 2; ++j) {
      EXPECT_NEAR(particle.mean[j], exact[j + 1].mean, 1e-9);
      EXPECT_NEAR(particle.covariance[j * 2 + j], exact[j + 1].variance, 1e-9);
    }
    EXPECT_NEAR(particle.covariance[1], 0.0, 1e-12);
  }
  // The sampled x1: the particles' posterior against the Kalman filter's,
  // within 5 standard errors of the weighted mean (and its variance within
  // 15 %: a few hundred effective particles estimate it to about 5 %).
  const BeliefSummary summary = agent->Summary();
  const double ess = summary.normalized_ess * summary.num_particles;
  EXPECT_NEAR(summary.mean(0), exact[0].mean, 5.0 * std::sqrt(exact[0].variance / ess));
  EXPECT_NEAR(summary.covariance(0, 0) / exact[0].variance, 1.0, 0.15);
}

TEST_F(PluginAgentTest, WithStateDependentNoiseTheRbpfAgreesWithAManyParticleSirFilter) {
  // The light at x1 = 3, the start at 2: the noise differs across the
  // belief, so each particle's x2 posterior has its own variance.
  const std::map<std::string, double> given = {{"dimension", 2},      {"light", 3.0},
                                               {"noise_floor", 0.2},   {"noise_slope", 0.8},
                                               {"start_stddev", 1.0},  {"process_stddev", 0.2}};
  const std::shared_ptr<const PluginModel> model = LightDark(given);
  std::unique_ptr<PlanningAgent> rbpf = Agent(Config(model, FilterKind::kRbpf, 4000, 3));
  std::unique_ptr<PlanningAgent> sir = Agent(Config(model, FilterKind::kSirpf, 100000, 4));
  ASSERT_NE(rbpf, nullptr);
  ASSERT_NE(sir, nullptr);
  const std::vector<int> actions = {kPlusX1, kMinusX2, kMinusX2};
  const std::vector<std::vector<double>> observations = {{3.1, 0.9}, {3.0, 0.2}, {2.8, -0.7}};
  for (size_t t = 0; t < actions.size(); ++t) {
    ASSERT_TRUE(rbpf->UpdateBelief(actions[t], observations[t]).ok());
    ASSERT_TRUE(sir->UpdateBelief(actions[t], observations[t]).ok());
  }
  const BeliefSummary a = rbpf->Summary();
  const BeliefSummary b = sir->Summary();
  for (int j = 0; j < 2; ++j) {
    const double se = std::sqrt(a.covariance(j, j) / (a.normalized_ess * a.num_particles) +
                                b.covariance(j, j) / (b.normalized_ess * b.num_particles));
    EXPECT_NEAR(a.mean(j), b.mean(j), 5.0 * se) << "component " << j;
    EXPECT_NEAR(a.covariance(j, j) / b.covariance(j, j), 1.0, 0.2) << "component " << j;
  }
}

TEST_F(PluginAgentTest, EveryCapacityRungGivesTheSameBeliefAndPlan) {
  const std::shared_ptr<const PluginModel> model = LightDark({{"dimension", 3}});
  AgentConfig config = Config(model, FilterKind::kRbpf, 64);
  config.planner.max_iterations = 300;
  absl::StatusOr<std::unique_ptr<PlanningAgent>> small =
      CreateBoundedPluginAgent<2, 4>(model, config, nullptr);
  absl::StatusOr<std::unique_ptr<PlanningAgent>> large =
      CreateBoundedPluginAgent<8, 16>(model, config, nullptr);
  ASSERT_TRUE(small.ok()) << small.status();
  ASSERT_TRUE(large.ok()) << large.status();
  const std::vector<std::vector<double>> observations = {{2.9, 1.8, 2.1}, {3.7, 1.2, 2.0}};
  for (const std::vector<double>& z : observations) {
    ASSERT_TRUE((*small)->UpdateBelief(kPlusX1, z).ok());
    ASSERT_TRUE((*large)->UpdateBelief(kPlusX1, z).ok());
  }
  const BeliefSummary a = (*small)->Summary();
  const BeliefSummary b = (*large)->Summary();
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(a.mean(j), b.mean(j), 1e-12 * (1.0 + std::abs(b.mean(j))));
  }
  PlannerBudget budget;
  budget.max_iterations = 300;
  absl::StatusOr<PlanResult> plan_a = (*small)->Plan(budget);
  absl::StatusOr<PlanResult> plan_b = (*large)->Plan(budget);
  ASSERT_TRUE(plan_a.ok() && plan_b.ok());
  EXPECT_EQ(plan_a->best_action, plan_b->best_action);
  EXPECT_NEAR(plan_a->best_q, plan_b->best_q, 1e-9 * (1.0 + std::abs(plan_b->best_q)));
  EXPECT_EQ(plan_a->best_visits, plan_b->best_visits);
}

TEST_F(PluginAgentTest, TheSmallestRungThatHoldsAModelIsChosen) {
  const PluginScenario small(LightDark({{"dimension", 5}}));  // 1 + 4
  const PluginScenario large(LightDark({{"dimension", 6}}));  // 1 + 5
  const int64_t small_rung = BoundedPluginBytesPerParticle<2, 4>(FilterKind::kRbpf);
  const int64_t large_rung = BoundedPluginBytesPerParticle<8, 16>(FilterKind::kRbpf);
  EXPECT_EQ(small.BytesPerParticle(FilterKind::kRbpf), small_rung);
  EXPECT_EQ(large.BytesPerParticle(FilterKind::kRbpf), large_rung);
  EXPECT_LT(small.BytesPerParticle(FilterKind::kRbpf), large.BytesPerParticle(FilterKind::kRbpf));
}

struct PlannerCase {
  FilterKind filter;
  PlannerAlgorithm algorithm;
};

TEST_F(PluginAgentTest, EveryPlannerPlansDeterministicallyWithASeed) {
  const std::shared_ptr<const PluginModel> model = LightDark({{"dimension", 4}});
  const std::vector<PlannerCase> cases = {
      {FilterKind::kRbpf, PlannerAlgorithm::kRbPomcpow},
      {FilterKind::kRbpf, PlannerAlgorithm::kRbPomcp},
      {FilterKind::kRbpf, PlannerAlgorithm::kPomcpowRbSampled},
      {FilterKind::kSirpf, PlannerAlgorithm::kPomcpow},
      {FilterKind::kSirpf, PlannerAlgorithm::kPomcp}};
  for (const PlannerCase& c : cases) {
    SCOPED_TRACE(PlannerAlgorithmName(c.algorithm));
    AgentConfig config = Config(model, c.filter, 100);
    config.planner.algorithm = c.algorithm;
    for (const LeafValueKind leaf : {LeafValueKind::kHeuristic, LeafValueKind::kRollout}) {
      config.planner.leaf_value = leaf;
      std::unique_ptr<PlanningAgent> first = Agent(config);
      std::unique_ptr<PlanningAgent> second = Agent(config);
      ASSERT_NE(first, nullptr);
      ASSERT_TRUE(first->UpdateBelief(kPlusX1, {3.1, 2.2, 1.9, 2.0}).ok());
      ASSERT_TRUE(second->UpdateBelief(kPlusX1, {3.1, 2.2, 1.9, 2.0}).ok());
      PlannerBudget budget;
      budget.max_iterations = 200;
      absl::StatusOr<PlanResult> a = first->Plan(budget);
      absl::StatusOr<PlanResult> b = second->Plan(budget);
      ASSERT_TRUE(a.ok()) << a.status();
      ASSERT_TRUE(b.ok()) << b.status();
      EXPECT_EQ(a->iterations, 200);
      EXPECT_GE(a->best_action, 0);
      EXPECT_LT(a->best_action, first->num_actions());
      EXPECT_EQ(a->best_action, b->best_action);
      EXPECT_EQ(a->best_q, b->best_q);
      EXPECT_TRUE(std::isfinite(a->best_q));
    }
  }
}

TEST_F(PluginAgentTest, ASnapshotRestoresTheBeliefAndWhatFollows) {
  const std::shared_ptr<const PluginModel> model = LightDark({{"dimension", 3}});
  for (const FilterKind filter : {FilterKind::kRbpf, FilterKind::kSirpf}) {
    SCOPED_TRACE(FilterKindName(filter));
    const AgentConfig config = Config(model, filter, 50);
    std::unique_ptr<PlanningAgent> agent = Agent(config);
    ASSERT_TRUE(agent->UpdateBelief(kPlusX1, {3.0, 2.1, 1.8}).ok());
    absl::StatusOr<std::unique_ptr<PlanningAgent>> restored =
        PlanningAgent::Restore(config, AgentCaches::Fresh(), agent->Snapshot());
    ASSERT_TRUE(restored.ok()) << restored.status();
    ASSERT_TRUE(agent->UpdateBelief(kPlusX3, {3.1, 2.0, 2.9}).ok());
    ASSERT_TRUE((*restored)->UpdateBelief(kPlusX3, {3.1, 2.0, 2.9}).ok());
    const BeliefSummary a = agent->Summary();
    const BeliefSummary b = (*restored)->Summary();
    EXPECT_EQ(a.step, b.step);
    for (int j = 0; j < 3; ++j) EXPECT_EQ(a.mean(j), b.mean(j));
  }
}

TEST_F(PluginAgentTest, ObservationsAreCheckedByThePlugin) {
  std::unique_ptr<PlanningAgent> agent =
      Agent(Config(LightDark({{"dimension", 2}}), FilterKind::kRbpf, 20));
  const absl::Status wrong_length = agent->CheckObservation(kPlusX1, std::vector<double>{1.0});
  EXPECT_EQ(wrong_length.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(wrong_length.message()), HasSubstr("expected 2 values, got 1"));
  const absl::Status not_finite =
      agent->CheckObservation(kPlusX1, std::vector<double>{1.0, std::nan("")});
  EXPECT_EQ(not_finite.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(not_finite.message()), HasSubstr("observation[1]"));
}

TEST_F(PluginAgentTest, ARolloutPolicyThePluginLacksIsRefusedNamingTheField) {
  AgentConfig config = Config(Model(**line_, {}), FilterKind::kRbpf, 20);
  config.planner.leaf_value = LeafValueKind::kRollout;
  config.planner.rollout_policy = RolloutPolicyKind::kGuided;
  const absl::Status refused = config.Validate();
  EXPECT_EQ(refused.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(refused.message()), HasSubstr("planner.rollout_policy: guided"));
  // Random rollouts need nothing of the plug-in, nor does the default leaf:
  // without a leaf value of its own, a heuristic leaf is worth 0.
  config.planner.rollout_policy = RolloutPolicyKind::kRandom;
  EXPECT_TRUE(config.Validate().ok()) << config.Validate();
  config.planner.leaf_value = LeafValueKind::kHeuristic;
  EXPECT_TRUE(config.Validate().ok()) << config.Validate();
  EXPECT_NE(Agent(config), nullptr);
}

}  // namespace
}  // namespace rbplan
