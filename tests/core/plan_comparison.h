#ifndef RBPLAN_TESTS_CORE_PLAN_COMPARISON_H_
#define RBPLAN_TESTS_CORE_PLAN_COMPARISON_H_

// Bitwise comparison of two plans, for the tests that claim two searches are
// the same search (the same seed twice, or a model and its run-time-sized
// twin).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "core/planners/plan_result.h"

namespace rbplan {

inline bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

// How many representable doubles lie between a and b (0: the same number;
// a huge count for different signs or a NaN).
inline int64_t UlpDistance(double a, double b) {
  if (a == b) return 0;
  if (std::isnan(a) || std::isnan(b) || std::signbit(a) != std::signbit(b)) return INT64_MAX;
  int64_t x = 0;
  int64_t y = 0;
  std::memcpy(&x, &a, sizeof(double));
  std::memcpy(&y, &b, sizeof(double));
  return x > y ? x - y : y - x;
}

inline void ExpectWithinUlps(const std::vector<double>& a, const std::vector<double>& b,
                             int64_t max_ulps) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_LE(UlpDistance(a[i], b[i]), max_ulps) << i << ": " << a[i] << " vs " << b[i];
  }
}

// Every statistic of the two plans, bitwise (elapsed time aside), and of
// their exported trees, the node beliefs (and observations) included, those
// within `belief_ulps` (0: bitwise).
inline void ExpectIdentical(const PlanResult& a, const PlanResult& b, int64_t belief_ulps = 0) {
  EXPECT_EQ(a.best_action, b.best_action);
  EXPECT_TRUE(SameBits(a.best_q, b.best_q)) << a.best_q << " vs " << b.best_q;
  EXPECT_EQ(a.best_visits, b.best_visits);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.tree_nodes, b.tree_nodes);
  EXPECT_EQ(a.max_depth_reached, b.max_depth_reached);
  EXPECT_EQ(a.stop_reason, b.stop_reason);
  ASSERT_EQ(a.actions.size(), b.actions.size());
  for (size_t i = 0; i < a.actions.size(); ++i) {
    EXPECT_EQ(a.actions[i].action, b.actions[i].action);
    EXPECT_EQ(a.actions[i].visits, b.actions[i].visits);
    EXPECT_TRUE(SameBits(a.actions[i].q, b.actions[i].q)) << i;
  }
  ASSERT_EQ(a.trees.size(), b.trees.size());
  for (size_t t = 0; t < a.trees.size(); ++t) {
    ASSERT_EQ(a.trees[t].nodes.size(), b.trees[t].nodes.size());
    for (size_t n = 0; n < a.trees[t].nodes.size(); ++n) {
      const PlanTreeNode& x = a.trees[t].nodes[n];
      const PlanTreeNode& y = b.trees[t].nodes[n];
      EXPECT_EQ(x.visits, y.visits);
      EXPECT_TRUE(SameBits(x.q, y.q));
      EXPECT_EQ(x.children, y.children);
      EXPECT_EQ(x.particles, y.particles);
      ExpectWithinUlps(x.observation, y.observation, belief_ulps);
      ASSERT_EQ(x.belief.has_value(), y.belief.has_value());
      if (x.belief.has_value()) {
        ExpectWithinUlps(x.belief->mean, y.belief->mean, belief_ulps);
        ExpectWithinUlps(x.belief->covariance, y.belief->covariance, belief_ulps);
        EXPECT_LE(UlpDistance(x.belief->normalized_ess, y.belief->normalized_ess), belief_ulps);
      }
    }
  }
}

}  // namespace rbplan

#endif  // RBPLAN_TESTS_CORE_PLAN_COMPARISON_H_
