// The generator's normal sampler against the closed-form normal
// distribution: the CDF over two million draws (Kolmogorov–Smirnov), the
// frequency of the tail beyond the ziggurat's R and of each wedge region,
// the first four moments, and a snapshot that goes on with the same numbers.
// That the draws are exactly the specified algorithm's is checked against an
// independent Python implementation (rng_reference_test.py, ctest
// core.rng_reference).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/math/rng.h"
#include "core/math/ziggurat_tables.h"

namespace rbplan {
namespace {

double StandardNormalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

std::vector<double> Draws(uint64_t seed, int count) {
  Rng rng(seed);
  std::vector<double> draws(count);
  for (double& draw : draws) draw = rng.Normal();
  return draws;
}

TEST(RngNormalTest, TheCdfIsTheNormalOne) {
  constexpr int kCount = 2000000;
  std::vector<double> draws = Draws(11, kCount);
  std::sort(draws.begin(), draws.end());
  double largest_gap = 0.0;
  for (int i = 0; i < kCount; ++i) {
    const double cdf = StandardNormalCdf(draws[i]);
    largest_gap = std::max({largest_gap, std::abs(cdf - static_cast<double>(i) / kCount),
                            std::abs(cdf - static_cast<double>(i + 1) / kCount)});
  }
  // The KS statistic's 0.1 % critical value is 1.95 / sqrt(n).
  EXPECT_LT(largest_gap, 1.95 / std::sqrt(static_cast<double>(kCount)));
}

TEST(RngNormalTest, MomentsAreThoseOfTheStandardNormal) {
  constexpr int kCount = 2000000;
  const std::vector<double> draws = Draws(12, kCount);
  double m1 = 0, m2 = 0, m3 = 0, m4 = 0;
  for (double x : draws) {
    m1 += x;
    m2 += x * x;
    m3 += x * x * x;
    m4 += x * x * x * x;
  }
  m1 /= kCount;
  m2 /= kCount;
  m3 /= kCount;
  m4 /= kCount;
  // Standard errors: sqrt(Var[x^k] / n), Var = 1, 2, 15, 96.
  const double n = kCount;
  EXPECT_NEAR(m1, 0.0, 5 * std::sqrt(1.0 / n));
  EXPECT_NEAR(m2, 1.0, 5 * std::sqrt(2.0 / n));
  EXPECT_NEAR(m3, 0.0, 5 * std::sqrt(15.0 / n));
  EXPECT_NEAR(m4, 3.0, 5 * std::sqrt(96.0 / n));
}

// The tail (drawn by its own method) and the wedges (accepted by exp()) are
// where a ziggurat goes wrong; their probabilities are closed forms.
TEST(RngNormalTest, TailAndWedgeRegionsHaveTheirProbabilities) {
  constexpr int kCount = 4000000;
  const std::vector<double> draws = Draws(13, kCount);
  const double r = ziggurat::kTailStart;
  // Beyond ±R; and, for a few layers, between their inner edge x[i+1] and
  // outer edge x[i] (the wedge and the rectangle part beside it).
  struct Region {
    double low, high;
  };
  std::vector<Region> regions = {{r, INFINITY}, {r + 0.5, INFINITY}};
  for (int layer : {1, 2, 10, 100, 200, 254}) {
    regions.push_back({ziggurat::kEdge[layer + 1], ziggurat::kEdge[layer]});
  }
  for (const Region& region : regions) {
    int64_t inside = 0;
    for (double x : draws) inside += std::abs(x) >= region.low && std::abs(x) < region.high;
    const double p = 2.0 * (StandardNormalCdf(-region.low) -
                            (std::isinf(region.high) ? 0.0 : StandardNormalCdf(-region.high)));
    const double expected = p * kCount;
    EXPECT_NEAR(static_cast<double>(inside), expected, 5.0 * std::sqrt(expected) + 1.0)
        << "|x| in [" << region.low << ", " << region.high << ")";
  }
}

TEST(RngNormalTest, ARestoredGeneratorDrawsTheSameNumbers) {
  Rng rng(14);
  for (int i = 0; i < 1000; ++i) rng.Normal();
  const RngState state = rng.state();
  std::vector<double> first;
  for (int i = 0; i < 1000; ++i) first.push_back(rng.Normal());
  Rng restored(99);
  ASSERT_TRUE(restored.Restore(state));
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(restored.Normal(), first[i]) << i;
}

// A snapshot written by the polar-method version holds a spare variate:
// it is drawn first, once.
TEST(RngNormalTest, ASpareFromAnOlderSnapshotIsDrawnOnce) {
  Rng rng(15);
  RngState state = rng.state();
  state.has_spare_normal = true;
  state.spare_normal = 0.375;
  Rng reference(15);
  ASSERT_TRUE(rng.Restore(state));
  EXPECT_EQ(rng.Normal(), 0.375);
  EXPECT_EQ(rng.Normal(), reference.Normal());
}

}  // namespace
}  // namespace rbplan
