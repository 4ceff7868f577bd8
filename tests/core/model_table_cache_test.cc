// ModelTableCache: one table per key while an agent holds it, built once,
// dropped with its last holder; racing misses end with one table. And the
// localization model's use of it: the agents of one map share one
// cost-to-go field and plan bit for bit as agents that solved their own.

#include "core/agent/model_table_cache.h"

#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "core/agent/planning_agent.h"
#include "core/models/localization/localization_scenario.h"

namespace rbplan {
namespace {

TEST(ModelTableCacheTest, OneTablePerKeyWhileHeldBuiltOnce) {
  ModelTableCache cache;
  int built = 0;
  const auto build = [&built](int value) {
    return [&built, value] {
      ++built;
      return std::make_shared<const int>(value);
    };
  };
  std::shared_ptr<const int> a = cache.GetOrBuild<int>("a", build(1));
  std::shared_ptr<const int> a_again = cache.GetOrBuild<int>("a", build(2));
  std::shared_ptr<const int> b = cache.GetOrBuild<int>("b", build(3));
  EXPECT_EQ(a.get(), a_again.get());
  EXPECT_EQ(*a_again, 1);  // the held one, not a second build
  EXPECT_EQ(*b, 3);
  EXPECT_EQ(built, 2);
  EXPECT_EQ(cache.builds(), 2);
  EXPECT_EQ(cache.live_tables(), 2u);

  // Dropped with its last holder: the next use builds again.
  a.reset();
  EXPECT_EQ(cache.live_tables(), 2u);
  a_again.reset();
  EXPECT_EQ(cache.live_tables(), 1u);
  EXPECT_EQ(*cache.GetOrBuild<int>("a", build(4)), 4);
  EXPECT_EQ(built, 3);
}

TEST(ModelTableCacheTest, ManyKeysComeAndGoWithoutTheMapGrowingWithThem) {
  ModelTableCache cache;
  std::shared_ptr<const int> kept = cache.GetOrBuild<int>("kept", [] {
    return std::make_shared<const int>(0);
  });
  for (int i = 0; i < 1000; ++i) {
    const std::string key = "k" + std::to_string(i);
    EXPECT_EQ(*cache.GetOrBuild<int>(key, [i] { return std::make_shared<const int>(i); }), i);
  }
  EXPECT_EQ(cache.live_tables(), 1u);
  EXPECT_EQ(*cache.GetOrBuild<int>("kept", [] { return std::make_shared<const int>(-1); }), 0);
}

TEST(ModelTableCacheTest, RacingMissesEndWithOneTableForAll) {
  ModelTableCache cache;
  constexpr int kThreads = 8;
  std::vector<std::shared_ptr<const int>> got(kThreads);
  std::atomic<int> ready{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      ready.fetch_add(1);
      while (ready.load() < kThreads) {
      }
      got[t] = cache.GetOrBuild<int>("shared", [t] {
        std::this_thread::yield();
        return std::make_shared<const int>(t);
      });
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (int t = 1; t < kThreads; ++t) EXPECT_EQ(got[t].get(), got[0].get()) << t;
  EXPECT_GE(cache.builds(), 1);
  EXPECT_LE(cache.builds(), kThreads);
  EXPECT_EQ(cache.live_tables(), 1u);
}

PlannerBudget Iterations(int n) {
  PlannerBudget budget;
  budget.max_iterations = n;
  return budget;
}

// The canonical map's field is solved once for the agents of one cache, a
// second map gets its own, and an agent on the shared field plans exactly
// as one that solved its own (the field is a function of its inputs).
TEST(ModelTableCacheTest, AgentsOfOneMapShareItsFieldAndPlanAsWithTheirOwn) {
  const AgentCaches caches = AgentCaches::Fresh();
  AgentConfig config;
  config.seed = 7;
  absl::StatusOr<std::unique_ptr<PlanningAgent>> first = PlanningAgent::Create(config, caches);
  config.seed = 8;
  absl::StatusOr<std::unique_ptr<PlanningAgent>> second = PlanningAgent::Create(config, caches);
  ASSERT_TRUE(first.ok() && second.ok());
  EXPECT_EQ(caches.tables->builds(), 1);
  EXPECT_EQ(caches.tables->live_tables(), 1u);

  LocalizationOptions moved;
  moved.obstacles.front().center.x() += 0.5;
  AgentConfig other_map;
  other_map.scenario = MakeLocalizationScenario(moved);
  ASSERT_NE(other_map.scenario->ModelTableKey(), config.scenario->ModelTableKey());
  absl::StatusOr<std::unique_ptr<PlanningAgent>> third = PlanningAgent::Create(other_map, caches);
  ASSERT_TRUE(third.ok());
  EXPECT_EQ(caches.tables->live_tables(), 2u);

  absl::StatusOr<std::unique_ptr<PlanningAgent>> alone =
      PlanningAgent::Create(config, std::make_shared<QuadratureRuleCache>());
  ASSERT_TRUE(alone.ok());
  const absl::StatusOr<PlanResult> shared_plan = (*second)->Plan(Iterations(300));
  const absl::StatusOr<PlanResult> own_plan = (*alone)->Plan(Iterations(300));
  ASSERT_TRUE(shared_plan.ok() && own_plan.ok());
  EXPECT_EQ(shared_plan->best_action, own_plan->best_action);
  ASSERT_EQ(shared_plan->actions.size(), own_plan->actions.size());
  for (size_t i = 0; i < own_plan->actions.size(); ++i) {
    EXPECT_EQ(shared_plan->actions[i].visits, own_plan->actions[i].visits) << i;
    EXPECT_EQ(shared_plan->actions[i].q, own_plan->actions[i].q) << i;
  }

  first->reset();
  second->reset();
  EXPECT_EQ(caches.tables->live_tables(), 1u);  // the other map's, held by the third
  third->reset();
  EXPECT_EQ(caches.tables->live_tables(), 0u);
}

}  // namespace
}  // namespace rbplan
