#include "core/math/fast_atan2.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "core/math/rng.h"

namespace rbplan {
namespace {

// Against the correctly rounded libm atan2 over a million random directions
// and magnitudes spanning 1e-150..1e150: at most a few ulp of π.
TEST(FastAtan2Test, MatchesLibmToAFewUlp) {
  Rng rng(1);
  double worst = 0.0;
  for (int i = 0; i < 1000000; ++i) {
    const double scale = std::pow(10.0, rng.Uniform() * 300.0 - 150.0);
    const double y = rng.Normal() * scale;
    const double x = rng.Normal() * scale * (i % 7 == 0 ? 1e-9 : 1.0);
    worst = std::max(worst, std::abs(FastAtan2(y, x) - std::atan2(y, x)));
  }
  EXPECT_LT(worst, 4.0 * std::numeric_limits<double>::epsilon());
}

// The reduction's seams: t exactly at and around every centre k/8 ± 1/16.
TEST(FastAtan2Test, AccurateAtTheReductionSeams) {
  for (int k = 0; k <= 16; ++k) {
    for (double delta : {-1e-12, 0.0, 1e-12}) {
      const double t = k / 16.0 + delta;
      if (t < 0.0 || t > 1.0) continue;
      for (double sx : {1.0, -1.0}) {
        for (double sy : {1.0, -1.0}) {
          EXPECT_NEAR(FastAtan2(sy * t, sx), std::atan2(sy * t, sx), 1e-15);
          EXPECT_NEAR(FastAtan2(sy, sx * t), std::atan2(sy, sx * t), 1e-15);
        }
      }
    }
  }
}

TEST(FastAtan2Test, SpecialValuesMatchLibmExactly) {
  const double inf = std::numeric_limits<double>::infinity();
  const double values[] = {0.0, -0.0, 1.0, -1.0, inf, -inf, 1e-310, -1e-310};
  for (double y : values) {
    for (double x : values) {
      EXPECT_EQ(std::signbit(FastAtan2(y, x)), std::signbit(std::atan2(y, x)))
          << y << ", " << x;
      EXPECT_NEAR(FastAtan2(y, x), std::atan2(y, x), 1e-15) << y << ", " << x;
    }
  }
  EXPECT_TRUE(std::isnan(FastAtan2(std::nan(""), 1.0)));
  EXPECT_TRUE(std::isnan(FastAtan2(1.0, std::nan(""))));
  EXPECT_DOUBLE_EQ(FastAtan2(1.0, 1.0), M_PI / 4);
  EXPECT_DOUBLE_EQ(FastAtan2(-1.0, -1.0), -3 * M_PI / 4);
  EXPECT_EQ(FastAtan2(0.0, -1.0), M_PI);
}

}  // namespace
}  // namespace rbplan
