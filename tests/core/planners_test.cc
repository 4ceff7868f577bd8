// Behaviour of the five tree searches through the public Planner API: the
// known answer of a one-step problem, tree invariants, input validation.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/models/localization/localization_model.h"
#include "core/planners/planner.h"
#include "core/planners/planner_options.h"
#include "tests/core/planner_test_models.h"

namespace rbplan {
namespace {

using testing_models::InitialRbParticles;
using testing_models::InitialStates;
using testing_models::OneStepModel;

constexpr PlannerAlgorithm kAllAlgorithms[] = {
    PlannerAlgorithm::kRbPomcpow, PlannerAlgorithm::kPomcpow, PlannerAlgorithm::kPomcpowRbSampled,
    PlannerAlgorithm::kRbPomcp, PlannerAlgorithm::kPomcp};

std::string AlgorithmTestName(const ::testing::TestParamInfo<PlannerAlgorithm>& info) {
  std::string name = PlannerAlgorithmName(info.param);
  for (char& c : name) {
    if (c == '-') c = '_';
  }
  return name;
}

template <typename Model>
Planner<Model> MakePlanner(std::shared_ptr<const Model> model, const PlannerOptions& options) {
  absl::StatusOr<Planner<Model>> planner =
      Planner<Model>::Create(std::move(model), options, std::make_shared<QuadratureRuleCache>());
  EXPECT_TRUE(planner.ok()) << planner.status();
  return *std::move(planner);
}

PlannerBudget IterationBudget(int64_t iterations) {
  PlannerBudget budget;
  budget.max_iterations = iterations;
  return budget;
}

class OneStepProblemTest : public ::testing::TestWithParam<PlannerAlgorithm> {};

TEST_P(OneStepProblemTest, ChoosesTheCertainTerminalReward) {
  auto model = std::make_shared<const OneStepModel>();
  PlannerOptions options;
  options.algorithm = GetParam();
  options.max_iterations = 300;
  options.max_depth = 5;
  options.exploration_constant = 5.0;
  options.simulate_quadrature = {QuadratureKind::kGaussHermite, 3};
  const Planner<OneStepModel> planner = MakePlanner(model, options);
  Rng rng(7);
  const std::vector<RbParticle<OneStepModel>> particles = InitialRbParticles(*model, 50, rng);
  const std::vector<double> weights(particles.size(), 1.0);

  absl::StatusOr<PlanResult> plan =
      planner.PlanFromRb(particles, weights, UkfOptions(), IterationBudget(300), 11, -1);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->best_action, OneStepModel::kCashIn);
  // Every simulation through cash-in returns exactly its reward.
  EXPECT_NEAR(plan->best_q, OneStepModel::kCashInReward, 1e-12);
  EXPECT_EQ(plan->iterations, 300);
  EXPECT_EQ(plan->stop_reason, PlanStopReason::kIterations);
  // The other actions were tried and found worse.
  ASSERT_EQ(plan->actions.size(), 3u);
  for (const ActionStatistics& action : plan->actions) {
    if (action.action != OneStepModel::kCashIn) {
      EXPECT_LT(action.q, 9.0);
    }
  }

  if (!NeedsRbBelief(GetParam())) {
    const std::vector<OneStepModel::State> states = InitialStates(*model, 200, rng);
    const std::vector<double> state_weights(states.size(), 0.5);
    absl::StatusOr<PlanResult> state_plan =
        planner.PlanFromStates(states, state_weights, IterationBudget(300), 12, -1);
    ASSERT_TRUE(state_plan.ok()) << state_plan.status();
    EXPECT_EQ(state_plan->best_action, OneStepModel::kCashIn);
    EXPECT_NEAR(state_plan->best_q, OneStepModel::kCashInReward, 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(AllAlgorithms, OneStepProblemTest, ::testing::ValuesIn(kAllAlgorithms),
                         AlgorithmTestName);

std::shared_ptr<const LocalizationModel> CanonicalModel() {
  absl::StatusOr<LocalizationModel> model = LocalizationModel::Create(LocalizationOptions());
  EXPECT_TRUE(model.ok()) << model.status();
  return std::make_shared<const LocalizationModel>(*model);
}

// Plans on the canonical scenario from its initial belief (RB particles for
// PlanFromRb; for the full-state algorithms, PlanFromStates).
absl::StatusOr<PlanResult> PlanCanonical(const PlannerOptions& options, int64_t iterations,
                                         uint64_t seed, int tree_depth) {
  const std::shared_ptr<const LocalizationModel> model = CanonicalModel();
  const Planner<LocalizationModel> planner = MakePlanner(model, options);
  Rng rng(seed ^ 0x5EEDULL);
  const PlannerBudget budget = IterationBudget(iterations);
  if (NeedsRbBelief(options.algorithm)) {
    const auto particles = InitialRbParticles(*model, 100, rng);
    return planner.PlanFromRb(particles, std::vector<double>(particles.size(), 0.01), UkfOptions(),
                              budget, seed, tree_depth);
  }
  const auto states = InitialStates(*model, 1000, rng);
  return planner.PlanFromStates(states, std::vector<double>(states.size(), 0.001), budget, seed,
                                tree_depth);
}

bool IsPomcpow(PlannerAlgorithm algorithm) {
  return algorithm == PlannerAlgorithm::kRbPomcpow || algorithm == PlannerAlgorithm::kPomcpow ||
         algorithm == PlannerAlgorithm::kPomcpowRbSampled;
}

class TreeInvariantsTest : public ::testing::TestWithParam<PlannerAlgorithm> {};

// What holds, given how the counts are kept (Algorithm 2, lines 46–48, and
// the appendix's lines 15–17: N(h) and N(ha) grow together on the way back
// up; a new leaf is not counted, its value being a rollout):
//  - every belief node: N(h) = Σ_a N(ha), hence N(root) = the tree's
//    iterations (every simulation passes the root: d_max ≥ 1, γ⁰ ≥ ε);
//  - POMCPOW: a child is added at a visit whose prior count n satisfied
//    |C| ≤ k nᵅ, so |C(h)| ≤ k_a (N(h) − 1)^α_a + 1 ≤ max(1, k_a N(h)^α_a) + 1,
//    |C(h)| ≤ the number of actions, and |C(ha)| ≤ k_o (N(ha) − 1)^α_o + 1;
//    every visit of ha appends one particle to one child, so
//    Σ_o |B(hao)| = N(ha); each child is new once, M(hao) = 1;
//  - POMCP: C(h) = all actions at every node in T; Σ_o M(hao) ≤ N(ha)
//    and Σ_o N(hao) ≤ N(ha);
//  - no Q is NaN; an unvisited action node has Q = 0.
TEST_P(TreeInvariantsTest, CountsAndWideningBoundsHold) {
  PlannerOptions options;
  options.algorithm = GetParam();
  options.threads = 2;
  constexpr int64_t kIterations = 401;  // split 201 + 200
  absl::StatusOr<PlanResult> plan = PlanCanonical(options, kIterations, 21, 100000);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->trees.size(), 2u);
  const int64_t shares[] = {201, 200};
  int64_t total_nodes = 0;
  int deepest = 0;
  for (size_t t = 0; t < plan->trees.size(); ++t) {
    const std::vector<PlanTreeNode>& nodes = plan->trees[t].nodes;
    total_nodes += static_cast<int64_t>(nodes.size());
    ASSERT_FALSE(nodes.empty());
    EXPECT_EQ(nodes[0].kind, PlanTreeNode::Kind::kBelief);
    EXPECT_EQ(nodes[0].visits, shares[t]);
    int belief_nodes = 0;
    for (const PlanTreeNode& node : nodes) {
      if (node.kind == PlanTreeNode::Kind::kBelief) {
        ++belief_nodes;
        deepest = std::max(deepest, node.depth);
        int64_t action_visits = 0;
        for (const int child : node.children) {
          ASSERT_EQ(nodes[child].kind, PlanTreeNode::Kind::kAction);
          EXPECT_EQ(nodes[child].depth, node.depth);
          action_visits += nodes[child].visits;
        }
        EXPECT_EQ(node.visits, action_visits);
        const double children = static_cast<double>(node.children.size());
        if (IsPomcpow(GetParam())) {
          EXPECT_LE(children, 6.0);
          if (node.visits == 0) {
            EXPECT_EQ(children, 0.0);
          } else {
            EXPECT_LE(children, options.action_widening_k *
                                        std::pow(node.visits - 1.0, options.action_widening_alpha) +
                                    1.0);
            EXPECT_LE(children, std::max(1.0, options.action_widening_k *
                                                  std::pow(static_cast<double>(node.visits),
                                                           options.action_widening_alpha)) +
                                    1.0);
          }
        } else {
          EXPECT_EQ(children, 6.0);
        }
      } else {
        EXPECT_FALSE(std::isnan(node.q));
        if (node.visits == 0) {
          EXPECT_EQ(node.q, 0.0);
        }
        int64_t child_visits = 0;
        int64_t child_particles = 0;
        int64_t child_counts = 0;
        for (const int child : node.children) {
          ASSERT_EQ(nodes[child].kind, PlanTreeNode::Kind::kBelief);
          EXPECT_EQ(nodes[child].depth, node.depth + 1);
          child_visits += nodes[child].visits;
          child_particles += nodes[child].particles;
          child_counts += nodes[child].observation_count;
          if (IsPomcpow(GetParam())) {
            EXPECT_EQ(nodes[child].observation_count, 1);
          }
        }
        EXPECT_LE(child_visits, node.visits);
        const double children = static_cast<double>(node.children.size());
        if (IsPomcpow(GetParam())) {
          EXPECT_EQ(child_particles, node.visits);
          if (node.visits > 0) {
            EXPECT_LE(children,
                      options.observation_widening_k *
                              std::pow(node.visits - 1.0, options.observation_widening_alpha) +
                          1.0);
          }
        } else {
          EXPECT_LE(child_counts, node.visits);
        }
      }
    }
    EXPECT_GT(belief_nodes, 1);
  }
  // The whole trees were returned: their sizes and depth are the result's.
  EXPECT_EQ(total_nodes, plan->tree_nodes);
  EXPECT_EQ(deepest, plan->max_depth_reached);
  EXPECT_GE(plan->max_depth_reached, 2);
  // The root statistics are the merge of the trees' root action nodes.
  int64_t root_visits = 0;
  for (const ActionStatistics& action : plan->actions) root_visits += action.visits;
  EXPECT_EQ(root_visits, kIterations);
}

INSTANTIATE_TEST_SUITE_P(AllAlgorithms, TreeInvariantsTest, ::testing::ValuesIn(kAllAlgorithms),
                         AlgorithmTestName);

TEST(PlanTreeTest, TreeDepthLimitsTheReturnedTree) {
  PlannerOptions options;
  absl::StatusOr<PlanResult> shallow = PlanCanonical(options, 200, 5, 0);
  ASSERT_TRUE(shallow.ok()) << shallow.status();
  ASSERT_EQ(shallow->trees.size(), 1u);
  // Depth 0: the root and its action nodes only, one per root action.
  const std::vector<PlanTreeNode>& nodes = shallow->trees[0].nodes;
  EXPECT_EQ(nodes.size(), 1 + shallow->actions.size());
  for (size_t i = 1; i < nodes.size(); ++i) {
    EXPECT_EQ(nodes[i].kind, PlanTreeNode::Kind::kAction);
    EXPECT_TRUE(nodes[i].children.empty());
  }
  absl::StatusOr<PlanResult> none = PlanCanonical(options, 200, 5, -1);
  ASSERT_TRUE(none.ok()) << none.status();
  EXPECT_TRUE(none->trees.empty());
  // The tree is a view: asking for it does not change the plan.
  EXPECT_EQ(none->best_action, shallow->best_action);
  EXPECT_EQ(none->best_q, shallow->best_q);
}

TEST(PlanResultTest, BestActionIsTheArgmaxOfQAmongTheRootActions) {
  PlannerOptions options;
  absl::StatusOr<PlanResult> plan = PlanCanonical(options, 300, 8, -1);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_FALSE(plan->actions.empty());
  bool found = false;
  for (const ActionStatistics& action : plan->actions) {
    EXPECT_GT(action.visits, 0);
    EXPECT_LE(action.q, plan->best_q);
    if (action.action == plan->best_action) {
      found = true;
      EXPECT_EQ(action.q, plan->best_q);
      EXPECT_EQ(action.visits, plan->best_visits);
    }
  }
  EXPECT_TRUE(found);
  EXPECT_GT(plan->tree_nodes, 300);
  EXPECT_GE(plan->elapsed_nanos, 0);
}

TEST(PlannerInputTest, RejectsBadInputWithInvalidArgument) {
  const std::shared_ptr<const LocalizationModel> model = CanonicalModel();
  PlannerOptions options;
  const Planner<LocalizationModel> planner = MakePlanner(model, options);
  Rng rng(1);
  const auto particles = InitialRbParticles(*model, 10, rng);
  const std::vector<double> weights(10, 0.1);
  const PlannerBudget budget = IterationBudget(10);
  const auto code = [](const absl::StatusOr<PlanResult>& r) { return r.status().code(); };

  EXPECT_EQ(code(planner.PlanFromRb({}, {}, UkfOptions(), budget, 1, -1)),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(
      code(planner.PlanFromRb(particles, std::vector<double>(9, 0.1), UkfOptions(), budget, 1, -1)),
      absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code(planner.PlanFromRb(particles, std::vector<double>(10, 0.0), UkfOptions(), budget,
                                    1, -1)),
            absl::StatusCode::kInvalidArgument);
  std::vector<double> negative = weights;
  negative[3] = -0.1;
  EXPECT_EQ(code(planner.PlanFromRb(particles, negative, UkfOptions(), budget, 1, -1)),
            absl::StatusCode::kInvalidArgument);
  std::vector<double> nan_weight = weights;
  nan_weight[2] = std::nan("");
  EXPECT_EQ(code(planner.PlanFromRb(particles, nan_weight, UkfOptions(), budget, 1, -1)),
            absl::StatusCode::kInvalidArgument);
  auto bad_particles = particles;
  bad_particles[4].mean(1) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(code(planner.PlanFromRb(bad_particles, weights, UkfOptions(), budget, 1, -1)),
            absl::StatusCode::kInvalidArgument);
  UkfOptions bad_ukf;
  bad_ukf.alpha = -1.0;
  EXPECT_EQ(code(planner.PlanFromRb(particles, weights, bad_ukf, budget, 1, -1)),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(code(planner.PlanFromRb(particles, weights, UkfOptions(), budget, 1, -2)),
            absl::StatusCode::kInvalidArgument);
  // Zero-weight particles are allowed as long as some weight is positive.
  std::vector<double> some_zero(10, 0.0);
  some_zero[7] = 1.0;
  EXPECT_TRUE(planner.PlanFromRb(particles, some_zero, UkfOptions(), budget, 1, -1).ok());

  // The RB algorithms and the sampled arm need an RB belief.
  const auto states = InitialStates(*model, 10, rng);
  for (const PlannerAlgorithm algorithm : {PlannerAlgorithm::kRbPomcpow, PlannerAlgorithm::kRbPomcp,
                                           PlannerAlgorithm::kPomcpowRbSampled}) {
    PlannerOptions rb_options;
    rb_options.algorithm = algorithm;
    const absl::StatusOr<PlanResult> plan =
        MakePlanner(model, rb_options).PlanFromStates(states, weights, budget, 1, -1);
    EXPECT_EQ(plan.status().code(), absl::StatusCode::kInvalidArgument)
        << PlannerAlgorithmName(algorithm);
  }
  PlannerOptions pomcp;
  pomcp.algorithm = PlannerAlgorithm::kPomcp;
  auto bad_states = states;
  bad_states[0](2) = std::nan("");
  EXPECT_EQ(code(MakePlanner(model, pomcp).PlanFromStates(bad_states, weights, budget, 1, -1)),
            absl::StatusCode::kInvalidArgument);
}

TEST(PlannerCreateTest, RejectsBadOptionsAndNullModel) {
  PlannerOptions options;
  options.max_depth = 0;
  absl::StatusOr<Planner<LocalizationModel>> bad =
      Planner<LocalizationModel>::Create(CanonicalModel(), options, nullptr);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(bad.status().message()), ::testing::HasSubstr("planner.max_depth"));

  absl::StatusOr<Planner<LocalizationModel>> null_model =
      Planner<LocalizationModel>::Create(nullptr, PlannerOptions(), nullptr);
  EXPECT_EQ(null_model.status().code(), absl::StatusCode::kInvalidArgument);

  // A rule too large for the dimension is caught at Create, with the field.
  PlannerOptions huge;
  huge.simulate_quadrature = {QuadratureKind::kGaussHermite, 40};
  huge.rollout_quadrature = {QuadratureKind::kMean, 1};
  absl::StatusOr<Planner<testing_models::OneStepModel>> fine =
      Planner<testing_models::OneStepModel>::Create(
          std::make_shared<const testing_models::OneStepModel>(), huge, nullptr);
  EXPECT_TRUE(fine.ok()) << fine.status();  // 40 points in 1-D are fine

  // Deterministic rules are built once, in the cache passed in.
  auto cache = std::make_shared<QuadratureRuleCache>();
  PlannerOptions smolyak;
  smolyak.simulate_quadrature = {QuadratureKind::kSmolyak, 4};
  smolyak.rollout_quadrature = {QuadratureKind::kGaussHermite, 2};
  ASSERT_TRUE(Planner<LocalizationModel>::Create(CanonicalModel(), smolyak, cache).ok());
  ASSERT_TRUE(Planner<LocalizationModel>::Create(CanonicalModel(), smolyak, cache).ok());
  EXPECT_EQ(cache->size(), 2u);
  PlannerOptions monte_carlo = smolyak;
  monte_carlo.rollout_quadrature = {QuadratureKind::kMonteCarlo, 4};
  ASSERT_TRUE(Planner<LocalizationModel>::Create(CanonicalModel(), monte_carlo, cache).ok());
  EXPECT_EQ(cache->size(), 2u);  // Monte Carlo rules are not cached
}

TEST(PlannerQuadratureTest, EveryRuleKindPlansInSimulateAndRollout) {
  for (const QuadratureSpec spec :
       {QuadratureSpec{QuadratureKind::kMean, 1}, QuadratureSpec{QuadratureKind::kMonteCarlo, 3},
        QuadratureSpec{QuadratureKind::kGaussHermite, 2},
        QuadratureSpec{QuadratureKind::kSmolyak, 2}}) {
    for (const PlannerAlgorithm algorithm :
         {PlannerAlgorithm::kRbPomcpow, PlannerAlgorithm::kRbPomcp}) {
      PlannerOptions options;
      options.algorithm = algorithm;
      options.simulate_quadrature = spec;
      options.rollout_quadrature = spec;
      absl::StatusOr<PlanResult> plan = PlanCanonical(options, 40, 3, -1);
      ASSERT_TRUE(plan.ok()) << plan.status();
      EXPECT_EQ(plan->iterations, 40);
      EXPECT_TRUE(std::isfinite(plan->best_q)) << spec.ToString();
    }
  }
}

TEST(PlannerRolloutTest, RandomRolloutPolicyPlans) {
  for (const PlannerAlgorithm algorithm : kAllAlgorithms) {
    PlannerOptions options;
    options.algorithm = algorithm;
    options.rollout_policy = RolloutPolicyKind::kRandom;
    absl::StatusOr<PlanResult> plan = PlanCanonical(options, 60, 4, -1);
    ASSERT_TRUE(plan.ok()) << plan.status();
    EXPECT_TRUE(std::isfinite(plan->best_q)) << PlannerAlgorithmName(algorithm);
  }
}

}  // namespace
}  // namespace rbplan
