// docs/ARCHITECTURE.md, Planners: with a seed and an iteration budget a plan is bit-for-bit
// repeatable, with one thread or several; different seeds give different
// searches.

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "core/filters/rb_particle_filter.h"
#include "core/filters/sir_particle_filter.h"
#include "core/math/rng.h"
#include "core/models/localization/localization_model.h"
#include "core/planners/planner.h"
#include "core/planners/planner_options.h"
#include "tests/core/plan_comparison.h"

namespace rbplan {
namespace {

bool AnyDifference(const PlanResult& a, const PlanResult& b) {
  if (a.actions.size() != b.actions.size() || a.tree_nodes != b.tree_nodes) return true;
  for (size_t i = 0; i < a.actions.size(); ++i) {
    if (a.actions[i].visits != b.actions[i].visits || !SameBits(a.actions[i].q, b.actions[i].q)) {
      return true;
    }
  }
  return false;
}

struct DeterminismCase {
  PlannerAlgorithm algorithm;
  int threads;
};

class PlannerDeterminismTest : public ::testing::TestWithParam<DeterminismCase> {
 protected:
  void SetUp() override {
    absl::StatusOr<LocalizationModel> model = LocalizationModel::Create(LocalizationOptions());
    ASSERT_TRUE(model.ok()) << model.status();
    model_ = std::make_shared<const LocalizationModel>(*model);
  }

  absl::StatusOr<PlanResult> Plan(uint64_t seed) {
    PlannerOptions options;
    options.algorithm = GetParam().algorithm;
    options.threads = GetParam().threads;
    // Monte Carlo in the rollout: its draws must come from the seeded stream.
    options.rollout_quadrature = {QuadratureKind::kMonteCarlo, 2};
    absl::StatusOr<Planner<LocalizationModel>> planner =
        Planner<LocalizationModel>::Create(model_, options, nullptr);
    EXPECT_TRUE(planner.ok()) << planner.status();
    PlannerBudget budget;
    budget.max_iterations = 120;
    // A deadline that never binds must not make the plan timing-dependent.
    budget.time_budget_nanos = int64_t{3600} * 1000000000;
    // The belief after a few filter steps (non-uniform weights, spread
    // covariances), the same in every run.
    if (NeedsRbBelief(options.algorithm)) {
      RbpfOptions filter_options;
      filter_options.num_particles = 100;
      auto filter = RbParticleFilter<LocalizationModel>::Create(model_, filter_options, 77);
      EXPECT_TRUE(filter.ok());
      Advance(*filter);
      return planner->PlanFromRb(filter->particles(), filter->weights(), filter_options.ukf, budget,
                                 seed, 3);
    }
    SirpfOptions filter_options;
    filter_options.num_particles = 500;
    auto filter = SirParticleFilter<LocalizationModel>::Create(model_, filter_options, 77);
    EXPECT_TRUE(filter.ok());
    Advance(*filter);
    return planner->PlanFromStates(filter->particles(), filter->weights(), budget, seed, 3);
  }

  template <typename Filter>
  void Advance(Filter& filter) {
    Rng world(5);
    LocalizationModel::State state = model_->SampleInitialState(world);
    for (int step = 0; step < 3; ++step) {
      state = model_->SampleTransition(state, 4, world);
      ASSERT_TRUE(filter.Update(4, model_->SampleObservation(state, world)).ok());
    }
  }

  std::shared_ptr<const LocalizationModel> model_;
};

TEST_P(PlannerDeterminismTest, SameSeedSamePlanDifferentSeedDifferentSearch) {
  absl::StatusOr<PlanResult> first = Plan(42);
  absl::StatusOr<PlanResult> second = Plan(42);
  ASSERT_TRUE(first.ok()) << first.status();
  ASSERT_TRUE(second.ok()) << second.status();
  ExpectIdentical(*first, *second);
  EXPECT_EQ(first->trees.size(), static_cast<size_t>(GetParam().threads));

  absl::StatusOr<PlanResult> other = Plan(43);
  ASSERT_TRUE(other.ok()) << other.status();
  EXPECT_TRUE(AnyDifference(*first, *other));
}

std::string CaseName(const ::testing::TestParamInfo<DeterminismCase>& param_info) {
  std::string name = PlannerAlgorithmName(param_info.param.algorithm);
  for (char& c : name) {
    if (c == '-') c = '_';
  }
  return name + "_threads" + std::to_string(param_info.param.threads);
}

INSTANTIATE_TEST_SUITE_P(AllAlgorithms, PlannerDeterminismTest,
                         ::testing::Values(DeterminismCase{PlannerAlgorithm::kRbPomcpow, 1},
                                           DeterminismCase{PlannerAlgorithm::kRbPomcpow, 2},
                                           DeterminismCase{PlannerAlgorithm::kPomcpow, 1},
                                           DeterminismCase{PlannerAlgorithm::kPomcpow, 2},
                                           DeterminismCase{PlannerAlgorithm::kPomcpowRbSampled, 2},
                                           DeterminismCase{PlannerAlgorithm::kRbPomcp, 1},
                                           DeterminismCase{PlannerAlgorithm::kRbPomcp, 2},
                                           DeterminismCase{PlannerAlgorithm::kPomcp, 2}),
                         CaseName);

TEST(PlannerThreadsTest, TwoTreesAreTheMergeOfTheirRootStatistics) {
  // With threads = 2 the trees are seeded Fork(0) and Fork(1) of the seed;
  // tree 0 of a 2-thread plan with 2N iterations is the tree of a 1-thread
  // plan with N iterations (same stream, same share), and the merged Q is
  // the visit-weighted mean of the two trees' root Q.
  absl::StatusOr<LocalizationModel> created = LocalizationModel::Create(LocalizationOptions());
  ASSERT_TRUE(created.ok());
  const auto model = std::make_shared<const LocalizationModel>(*created);
  RbpfOptions filter_options;
  auto filter = RbParticleFilter<LocalizationModel>::Create(model, filter_options, 1);
  ASSERT_TRUE(filter.ok());
  PlannerOptions options;
  options.threads = 2;
  auto two = Planner<LocalizationModel>::Create(model, options, nullptr);
  options.threads = 1;
  auto one = Planner<LocalizationModel>::Create(model, options, nullptr);
  ASSERT_TRUE(two.ok() && one.ok());
  PlannerBudget budget;
  budget.max_iterations = 60;
  auto merged =
      two->PlanFromRb(filter->particles(), filter->weights(), filter_options.ukf, budget, 9, 0);
  budget.max_iterations = 30;
  auto single =
      one->PlanFromRb(filter->particles(), filter->weights(), filter_options.ukf, budget, 9, 0);
  ASSERT_TRUE(merged.ok() && single.ok());
  ASSERT_EQ(merged->trees.size(), 2u);
  ASSERT_EQ(single->trees.size(), 1u);
  // Tree 0 of the merged plan equals the single plan's tree.
  const auto& tree0 = merged->trees[0].nodes;
  const auto& tree_single = single->trees[0].nodes;
  ASSERT_EQ(tree0.size(), tree_single.size());
  for (size_t i = 0; i < tree0.size(); ++i) {
    EXPECT_EQ(tree0[i].action, tree_single[i].action);
    EXPECT_EQ(tree0[i].visits, tree_single[i].visits);
    EXPECT_TRUE(SameBits(tree0[i].q, tree_single[i].q));
  }
  // The merge, recomputed from the two returned root levels.
  for (const ActionStatistics& action : merged->actions) {
    int64_t visits = 0;
    double weighted = 0.0;
    for (const PlanTree& tree : merged->trees) {
      for (const int child : tree.nodes[0].children) {
        if (tree.nodes[child].action != action.action) continue;
        visits += tree.nodes[child].visits;
        weighted += static_cast<double>(tree.nodes[child].visits) * tree.nodes[child].q;
      }
    }
    EXPECT_EQ(action.visits, visits);
    EXPECT_NEAR(action.q, weighted / static_cast<double>(visits), 1e-12);
  }
  EXPECT_EQ(merged->iterations, 60);
}

}  // namespace
}  // namespace rbplan
