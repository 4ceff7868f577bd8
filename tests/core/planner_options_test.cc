// PlannerOptions::Validate and the name/parse functions.

#include "core/planners/planner_options.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace rbplan {
namespace {

using ::testing::HasSubstr;

TEST(PlannerOptionsTest, DefaultsAreValid) { EXPECT_TRUE(PlannerOptions().Validate().ok()); }

struct BadField {
  std::string field;  // expected in the message, after "planner."
  std::function<void(PlannerOptions&)> spoil;
};

class PlannerOptionsInvalidTest : public ::testing::TestWithParam<BadField> {};

TEST_P(PlannerOptionsInvalidTest, NamesTheFieldAndTheReason) {
  PlannerOptions options;
  GetParam().spoil(options);
  const absl::Status status = options.Validate();
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(status.message()), HasSubstr("planner." + GetParam().field + ": "));
}

const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

INSTANTIATE_TEST_SUITE_P(
    EveryField, PlannerOptionsInvalidTest,
    ::testing::Values(
        BadField{"algorithm", [](PlannerOptions& o) { o.algorithm = PlannerAlgorithm(99); }},
        BadField{"max_iterations", [](PlannerOptions& o) { o.max_iterations = 0; }},
        BadField{"max_iterations",
                 [](PlannerOptions& o) { o.max_iterations = PlannerOptions::kMaxIterations + 1; }},
        BadField{"max_depth", [](PlannerOptions& o) { o.max_depth = 0; }},
        BadField{"max_depth",
                 [](PlannerOptions& o) { o.max_depth = PlannerOptions::kMaxDepth + 1; }},
        BadField{"exploration_constant", [](PlannerOptions& o) { o.exploration_constant = -1; }},
        BadField{"exploration_constant", [](PlannerOptions& o) { o.exploration_constant = kNan; }},
        BadField{"exploration_constant", [](PlannerOptions& o) { o.exploration_constant = kInf; }},
        BadField{"action_widening_k", [](PlannerOptions& o) { o.action_widening_k = 0; }},
        BadField{"action_widening_k", [](PlannerOptions& o) { o.action_widening_k = kNan; }},
        BadField{"action_widening_alpha",
                 [](PlannerOptions& o) { o.action_widening_alpha = -0.1; }},
        BadField{"action_widening_alpha", [](PlannerOptions& o) { o.action_widening_alpha = 1.5; }},
        BadField{"observation_widening_k",
                 [](PlannerOptions& o) { o.observation_widening_k = -2; }},
        BadField{"observation_widening_alpha",
                 [](PlannerOptions& o) { o.observation_widening_alpha = kNan; }},
        BadField{"discount_epsilon", [](PlannerOptions& o) { o.discount_epsilon = 1.0; }},
        BadField{"discount_epsilon", [](PlannerOptions& o) { o.discount_epsilon = -0.01; }},
        BadField{"simulate_quadrature",
                 [](PlannerOptions& o) {
                   o.simulate_quadrature = {QuadratureKind::kSmolyak, 0};
                 }},
        BadField{"rollout_quadrature",
                 [](PlannerOptions& o) {
                   o.rollout_quadrature = {QuadratureKind::kMonteCarlo, -3};
                 }},
        BadField{"rollout_policy",
                 [](PlannerOptions& o) { o.rollout_policy = RolloutPolicyKind(7); }},
        BadField{"max_rollout_depth", [](PlannerOptions& o) { o.max_rollout_depth = -1; }},
        BadField{"observation_key_resolution",
                 [](PlannerOptions& o) { o.observation_key_resolution = 0.0; }},
        BadField{"observation_key_resolution",
                 [](PlannerOptions& o) { o.observation_key_resolution = kInf; }},
        BadField{"threads", [](PlannerOptions& o) { o.threads = 0; }},
        BadField{"threads",
                 [](PlannerOptions& o) { o.threads = PlannerOptions::kMaxThreads + 1; }}));

TEST(PlannerOptionsTest, BoundaryValuesAreValid) {
  PlannerOptions options;
  options.max_iterations = 1;
  options.max_depth = PlannerOptions::kMaxDepth;
  options.exploration_constant = 0.0;
  options.action_widening_alpha = 0.0;
  options.observation_widening_alpha = 1.0;
  options.discount_epsilon = 0.0;
  options.max_rollout_depth = 0;
  options.threads = PlannerOptions::kMaxThreads;
  options.simulate_quadrature = {QuadratureKind::kMonteCarlo, 1};
  options.rollout_quadrature = {QuadratureKind::kMean, 0};  // the mean ignores its order
  EXPECT_TRUE(options.Validate().ok()) << options.Validate();
}

TEST(PlannerAlgorithmTest, NamesRoundTrip) {
  const std::vector<std::pair<PlannerAlgorithm, std::string>> names = {
      {PlannerAlgorithm::kRbPomcpow, "rb-pomcpow"},
      {PlannerAlgorithm::kPomcpow, "pomcpow"},
      {PlannerAlgorithm::kPomcpowRbSampled, "pomcpow-rb-sampled"},
      {PlannerAlgorithm::kRbPomcp, "rb-pomcp"},
      {PlannerAlgorithm::kPomcp, "pomcp"}};
  for (const auto& [algorithm, name] : names) {
    EXPECT_EQ(PlannerAlgorithmName(algorithm), name);
    absl::StatusOr<PlannerAlgorithm> parsed = ParsePlannerAlgorithm(name);
    ASSERT_TRUE(parsed.ok()) << parsed.status();
    EXPECT_EQ(*parsed, algorithm);
  }
  // Case, blanks and underscores are forgiven.
  absl::StatusOr<PlannerAlgorithm> loose = ParsePlannerAlgorithm("  RB_POMCPOW ");
  ASSERT_TRUE(loose.ok());
  EXPECT_EQ(*loose, PlannerAlgorithm::kRbPomcpow);
}

TEST(PlannerAlgorithmTest, UnknownNamesAreRejectedWithTheChoices) {
  for (const std::string name : {"", "pomdp", "rb-pomcpow2", "rb pomcpow"}) {
    absl::StatusOr<PlannerAlgorithm> parsed = ParsePlannerAlgorithm(name);
    ASSERT_FALSE(parsed.ok()) << name;
    EXPECT_EQ(parsed.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(std::string(parsed.status().message()), HasSubstr("planner.algorithm"));
    EXPECT_THAT(std::string(parsed.status().message()), HasSubstr("pomcpow-rb-sampled"));
  }
}

TEST(PlannerAlgorithmTest, Classification) {
  EXPECT_TRUE(IsRaoBlackwellized(PlannerAlgorithm::kRbPomcpow));
  EXPECT_TRUE(IsRaoBlackwellized(PlannerAlgorithm::kRbPomcp));
  EXPECT_FALSE(IsRaoBlackwellized(PlannerAlgorithm::kPomcpow));
  EXPECT_FALSE(IsRaoBlackwellized(PlannerAlgorithm::kPomcpowRbSampled));
  EXPECT_FALSE(IsRaoBlackwellized(PlannerAlgorithm::kPomcp));
  EXPECT_TRUE(NeedsRbBelief(PlannerAlgorithm::kRbPomcpow));
  EXPECT_TRUE(NeedsRbBelief(PlannerAlgorithm::kRbPomcp));
  EXPECT_TRUE(NeedsRbBelief(PlannerAlgorithm::kPomcpowRbSampled));
  EXPECT_FALSE(NeedsRbBelief(PlannerAlgorithm::kPomcpow));
  EXPECT_FALSE(NeedsRbBelief(PlannerAlgorithm::kPomcp));
}

TEST(RolloutPolicyTest, NamesRoundTripAndUnknownIsRejected) {
  for (const RolloutPolicyKind kind :
       {RolloutPolicyKind::kRandom, RolloutPolicyKind::kHeuristic, RolloutPolicyKind::kGuided}) {
    absl::StatusOr<RolloutPolicyKind> parsed = ParseRolloutPolicy(RolloutPolicyName(kind));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, kind);
  }
  EXPECT_EQ(RolloutPolicyName(RolloutPolicyKind::kRandom), "random");
  EXPECT_EQ(RolloutPolicyName(RolloutPolicyKind::kHeuristic), "heuristic");
  EXPECT_EQ(RolloutPolicyName(RolloutPolicyKind::kGuided), "guided");
  absl::StatusOr<RolloutPolicyKind> bad = ParseRolloutPolicy("greedy");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(std::string(bad.status().message()), HasSubstr("planner.rollout_policy"));
}

TEST(LeafValueTest, NamesRoundTripAndUnknownIsRejected) {
  for (const LeafValueKind kind :
       {LeafValueKind::kRollout, LeafValueKind::kZero, LeafValueKind::kHeuristic}) {
    absl::StatusOr<LeafValueKind> parsed = ParseLeafValue(LeafValueName(kind));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, kind);
  }
  EXPECT_EQ(*ParseLeafValue(" Zero "), LeafValueKind::kZero);
  absl::StatusOr<LeafValueKind> bad = ParseLeafValue("oracle");
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(std::string(bad.status().message()), HasSubstr("planner.leaf_value"));
  PlannerOptions options;
  options.leaf_value = static_cast<LeafValueKind>(17);
  EXPECT_THAT(std::string(options.Validate().message()), HasSubstr("planner.leaf_value"));
}

TEST(PlannerPresetTest, PaperPresetIsThePapersConfiguration) {
  absl::StatusOr<PlannerOptions> paper = PlannerPreset("paper");
  ASSERT_TRUE(paper.ok());
  EXPECT_TRUE(paper->Validate().ok());
  // Section IV: the sparse grid of level 3 in Simulate, the mean in Rollout,
  // 50 iterations; and none of this additions.
  EXPECT_EQ(paper->simulate_quadrature.kind, QuadratureKind::kSmolyak);
  EXPECT_EQ(paper->simulate_quadrature.order, 3);
  EXPECT_EQ(paper->rollout_quadrature.kind, QuadratureKind::kMean);
  EXPECT_EQ(paper->max_iterations, 50);
  EXPECT_EQ(paper->rollout_policy, RolloutPolicyKind::kHeuristic);
  EXPECT_EQ(paper->leaf_value, LeafValueKind::kRollout);
  EXPECT_FALSE(paper->condition_on_survival);
  absl::StatusOr<PlannerOptions> defaults = PlannerPreset("Default");
  ASSERT_TRUE(defaults.ok());
  EXPECT_EQ(defaults->simulate_quadrature.kind, PlannerOptions().simulate_quadrature.kind);
  EXPECT_EQ(defaults->leaf_value, PlannerOptions().leaf_value);
  absl::StatusOr<PlannerOptions> unknown = PlannerPreset("fastest");
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(unknown.status().message()), HasSubstr("planner.preset"));
}

}  // namespace
}  // namespace rbplan
