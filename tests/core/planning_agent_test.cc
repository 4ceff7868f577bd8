#include "core/agent/planning_agent.h"

#include <malloc.h>

#include <cmath>
#include <memory>
#include <numeric>

#include <gtest/gtest.h>

#include "core/math/angles.h"
#include "core/math/rng.h"
#include "tests/core/trajectory_fixture.h"
#include "core/models/localization/localization_scenario.h"

namespace rbplan {
namespace {

std::unique_ptr<PlanningAgent> MakeAgent(const AgentConfig& config) {
  auto agent = PlanningAgent::Create(config, std::make_shared<QuadratureRuleCache>());
  EXPECT_TRUE(agent.ok()) << agent.status();
  return agent.ok() ? *std::move(agent) : nullptr;
}

std::vector<double> ToStd(const ObservationVector& z) {
  return std::vector<double>(z.data(), z.data() + z.size());
}

PlannerBudget Iterations(int n) {
  PlannerBudget budget;
  budget.max_iterations = n;
  return budget;
}

TEST(PlanningAgentTest, RejectsPlannersThatDoNotFitTheFilter) {
  AgentConfig config;
  config.filter = FilterKind::kSirpf;
  config.planner.algorithm = PlannerAlgorithm::kRbPomcpow;
  auto agent = PlanningAgent::Create(config, std::make_shared<QuadratureRuleCache>());
  EXPECT_EQ(agent.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(agent.status().message().find("planner.algorithm"), std::string::npos);
  config.planner.algorithm = PlannerAlgorithm::kPomcpowRbSampled;
  EXPECT_FALSE(PlanningAgent::Create(config, std::make_shared<QuadratureRuleCache>()).ok());
  // The RBPF serves every planner, the SIRPF the full-state ones.
  config.planner.algorithm = PlannerAlgorithm::kPomcpow;
  EXPECT_TRUE(PlanningAgent::Create(config, std::make_shared<QuadratureRuleCache>()).ok());
  config.filter = FilterKind::kRbpf;
  for (PlannerAlgorithm algorithm :
       {PlannerAlgorithm::kRbPomcpow, PlannerAlgorithm::kPomcpow,
        PlannerAlgorithm::kPomcpowRbSampled, PlannerAlgorithm::kRbPomcp, PlannerAlgorithm::kPomcp}) {
    config.planner.algorithm = algorithm;
    EXPECT_TRUE(PlanningAgent::Create(config, std::make_shared<QuadratureRuleCache>()).ok())
        << PlannerAlgorithmName(algorithm);
  }
  EXPECT_FALSE(PlanningAgent::Create(AgentConfig(), nullptr).ok());
  LocalizationOptions no_future;
  no_future.discount = 0.0;
  config.scenario = MakeLocalizationScenario(no_future);
  EXPECT_NE(PlanningAgent::Create(config, std::make_shared<QuadratureRuleCache>())
                .status()
                .message()
                .find("discount"),
            std::string::npos);
}

TEST(PlanningAgentTest, BadObservationLeavesTheBeliefUnchanged) {
  auto agent = MakeAgent(AgentConfig());
  ASSERT_NE(agent, nullptr);
  const std::vector<ParticleView> before = agent->Particles();
  std::vector<double> bad(8, 1.0);
  bad[2] = std::nan("");
  EXPECT_EQ(agent->UpdateBelief(0, bad).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(agent->UpdateBelief(0, std::vector<double>(7, 1.0)).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(agent->UpdateBelief(0, std::vector<double>(40, 1.0)).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(agent->UpdateBelief(17, std::vector<double>(8, 1.0)).status().code(),
            absl::StatusCode::kInvalidArgument);
  const std::vector<ParticleView> after = agent->Particles();
  ASSERT_EQ(before.size(), after.size());
  for (size_t i = 0; i < before.size(); ++i) {
    EXPECT_EQ(before[i].sampled, after[i].sampled);
    EXPECT_EQ(before[i].weight, after[i].weight);
    EXPECT_EQ(before[i].mean, after[i].mean);
    EXPECT_EQ(before[i].covariance, after[i].covariance);
  }
  EXPECT_EQ(agent->step(), 0);
}

// A plan depends only on the session's state (seed and belief step): asking
// twice, or from a clone, gives the same answer bit for bit.
TEST(PlanningAgentTest, PlansAreAFunctionOfTheSessionState) {
  AgentConfig config;
  config.seed = 99;
  auto agent = MakeAgent(config);
  ASSERT_NE(agent, nullptr);
  const LocalizationModel model = *LocalizationModel::Create(*LocalizationOptionsOf(config));
  const auto trajectory = testing::SimulateTrajectory(model, {0, 4, 0}, 5);
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(agent->UpdateBelief(trajectory.actions[k], ToStd(trajectory.observations[k])).ok());
  }
  const auto first = agent->Plan(Iterations(40));
  const auto second = agent->Plan(Iterations(40));
  const auto clone = agent->Clone();
  const auto from_clone = clone->Plan(Iterations(40));
  ASSERT_TRUE(first.ok() && second.ok() && from_clone.ok());
  for (const auto* other : {&*second, &*from_clone}) {
    EXPECT_EQ(first->best_action, other->best_action);
    EXPECT_EQ(first->best_q, other->best_q);
    EXPECT_EQ(first->iterations, other->iterations);
    ASSERT_EQ(first->actions.size(), other->actions.size());
    for (size_t i = 0; i < first->actions.size(); ++i) {
      EXPECT_EQ(first->actions[i].visits, other->actions[i].visits);
      EXPECT_EQ(first->actions[i].q, other->actions[i].q);
    }
  }
  // The clone is independent: stepping it does not step the original.
  ASSERT_TRUE(clone->UpdateBelief(0, ToStd(trajectory.observations[0])).ok());
  EXPECT_EQ(clone->step(), 4);
  EXPECT_EQ(agent->step(), 3);
}

TEST(PlanningAgentTest, ViewsDescribeTheBelief) {
  for (FilterKind kind : {FilterKind::kRbpf, FilterKind::kSirpf}) {
    AgentConfig config;
    config.filter = kind;
    config.planner.algorithm = PlannerAlgorithm::kPomcpow;
    config.rbpf.num_particles = 50;
    config.sirpf.num_particles = 300;
    auto agent = MakeAgent(config);
    ASSERT_NE(agent, nullptr);
    const auto particles = agent->Particles();
    ASSERT_EQ(particles.size(), kind == FilterKind::kRbpf ? 50u : 300u);
    double total = 0.0;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    double heading_cos = 0.0;
    double heading_sin = 0.0;
    for (const ParticleView& p : particles) {
      total += p.weight;
      const double heading = p.sampled.back();  // θ: last of s^π and of the state
      EXPECT_GT(heading, -M_PI);
      EXPECT_LE(heading, M_PI);
      heading_cos += p.weight * std::cos(heading);
      heading_sin += p.weight * std::sin(heading);
      if (kind == FilterKind::kRbpf) {
        ASSERT_EQ(p.sampled.size(), 1u);
        ASSERT_EQ(p.mean.size(), 2u);
        ASSERT_EQ(p.covariance.size(), 4u);
        EXPECT_EQ(p.covariance[1], p.covariance[2]);
        mean += p.weight * Eigen::Vector3d(p.mean[0], p.mean[1], p.sampled[0]);
      } else {
        ASSERT_EQ(p.sampled.size(), 3u);
        EXPECT_TRUE(p.mean.empty());
        mean += p.weight * Eigen::Vector3d(p.sampled[0], p.sampled[1], p.sampled[2]);
      }
    }
    EXPECT_NEAR(total, 1.0, 1e-12);
    const BeliefSummary summary = agent->Summary();
    EXPECT_EQ(summary.num_particles, static_cast<int>(particles.size()));
    ASSERT_EQ(summary.mean.size(), 3);
    for (int i = 0; i < 2; ++i) EXPECT_NEAR(summary.mean(i), mean(i), 1e-12);
    // The heading's is the circular mean.
    EXPECT_NEAR(summary.mean(2), std::atan2(heading_sin, heading_cos), 1e-12);
    ASSERT_EQ(summary.angles.size(), 1u);
    EXPECT_EQ(summary.angle_components, std::vector<int>{2});
    EXPECT_NEAR(summary.angles[0].mean_resultant_length, std::hypot(heading_cos, heading_sin),
                1e-12);
    EXPECT_EQ(agent->num_actions(), 6);
    EXPECT_EQ(agent->action(0).name, "forward");
    EXPECT_EQ(agent->action(2).parameters[1], M_PI / 4);
    EXPECT_EQ(agent->observation_dim(), 8);
  }
}

// Three left turns from a heading of π − 0.05 take the belief across ±π.
// The filters carry θ unwrapped (about 5.4 here); the summary and the
// particles report it wrapped, with the circular mean, and the heading
// variance stays that of a concentrated belief (a linear mean over wrapped
// particles would put it near 0 with a variance of several rad²).
TEST(PlanningAgentTest, HeadingAcrossPiIsReportedWrappedWithCircularMoments) {
  for (FilterKind kind : {FilterKind::kRbpf, FilterKind::kSirpf}) {
    SCOPED_TRACE(FilterKindName(kind));
    AgentConfig config;
    config.filter = kind;
    config.planner.algorithm = PlannerAlgorithm::kPomcpow;
    config.rbpf.num_particles = 400;
    config.sirpf.num_particles = 2000;
    LocalizationOptions across_pi;
    across_pi.initial_heading_mean = M_PI - 0.05;
    across_pi.initial_heading_stddev = 0.05;
    across_pi.control_noise_variance = 0.001;
    config.scenario = MakeLocalizationScenario(across_pi);
    auto agent = MakeAgent(config);
    ASSERT_NE(agent, nullptr);
    absl::StatusOr<LocalizationModel> model = LocalizationModel::Create(*LocalizationOptionsOf(config));
    ASSERT_TRUE(model.ok());
    Rng rng(21);
    LocalizationModel::State truth = model->SampleInitialState(rng);
    constexpr int kLeft = 2;
    for (int step = 0; step < 3; ++step) {
      truth = model->SampleTransition(truth, kLeft, rng);
      ASSERT_TRUE(agent->UpdateBelief(kLeft, ToStd(model->SampleObservation(truth, rng))).ok());
    }
    ASSERT_GT(truth(2), M_PI);  // the true heading went past π (unwrapped)

    const BeliefSummary summary = agent->Summary();
    EXPECT_GT(summary.mean(2), -M_PI);
    EXPECT_LE(summary.mean(2), M_PI);
    EXPECT_NEAR(summary.mean(2), WrapAngle(truth(2)), 0.15);
    EXPECT_LT(summary.covariance(2, 2), 0.05);
    ASSERT_EQ(summary.angles.size(), 1u);
    EXPECT_NEAR(summary.angles[0].stddev, std::sqrt(summary.covariance(2, 2)),
                0.1 * std::sqrt(summary.covariance(2, 2)));
    for (const ParticleView& particle : agent->Particles()) {
      EXPECT_GT(particle.sampled.back(), -M_PI);
      EXPECT_LE(particle.sampled.back(), M_PI);
    }
  }
}

// The memory estimate used for admission against the server's budget is an
// upper bound of what an agent really allocates once it has updated (glibc's
// own count of allocated heap bytes), and not a wild one.
TEST(PlanningAgentTest, MemoryEstimateBoundsWhatAnAgentAllocates) {
  for (FilterKind kind : {FilterKind::kRbpf, FilterKind::kSirpf}) {
    SCOPED_TRACE(FilterKindName(kind));
    AgentConfig config;
    config.filter = kind;
    config.planner.algorithm = PlannerAlgorithm::kPomcpow;
    config.rbpf.num_particles = 20000;
    config.sirpf.num_particles = 20000;
    auto rules = std::make_shared<QuadratureRuleCache>();
    // In use: small chunks plus mmap()ed large ones (the particle vectors).
    const auto heap_in_use = [] {
      const struct mallinfo2 info = mallinfo2();
      return static_cast<int64_t>(info.uordblks + info.hblkhd);
    };
    // The test's own model (for the true state) is made before the count.
    absl::StatusOr<LocalizationModel> model = LocalizationModel::Create(*LocalizationOptionsOf(config));
    ASSERT_TRUE(model.ok());
    const int64_t before = heap_in_use();
    auto agent = PlanningAgent::Create(config, rules);
    ASSERT_TRUE(agent.ok()) << agent.status();
    Rng rng(2);
    const auto truth = model->SampleTransition(model->SampleInitialState(rng), 0, rng);
    ASSERT_TRUE((*agent)->UpdateBelief(0, ToStd(model->SampleObservation(truth, rng))).ok());
    const int64_t allocated = heap_in_use() - before;
    const int64_t estimate = EstimatedAgentMemoryBytes(config);
    EXPECT_LE(allocated, estimate);
    EXPECT_GE(allocated, estimate / 2);
  }
}

}  // namespace
}  // namespace rbplan
