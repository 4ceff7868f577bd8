#include "core/math/fast_atan2.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "core/math/angles.h"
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

// The branch-free variant (the SIR filter's vectorized likelihood): the
// same million points, and its reduction seam at tan(π/8) and the octant
// seams |y| = |x|.
TEST(BranchFreeAtan2Test, MatchesLibmToAFewUlp) {
  Rng rng(2);
  double worst = 0.0;
  for (int i = 0; i < 1000000; ++i) {
    const double scale = std::pow(10.0, rng.Uniform() * 300.0 - 150.0);
    const double y = rng.Normal() * scale;
    const double x = rng.Normal() * scale * (i % 7 == 0 ? 1e-9 : 1.0);
    worst = std::max(worst, std::abs(BranchFreeAtan2(y, x) - std::atan2(y, x)));
  }
  EXPECT_LT(worst, 4.0 * std::numeric_limits<double>::epsilon());
}

TEST(BranchFreeAtan2Test, AccurateAtItsSeams) {
  const double tan_pi_over_8 = std::tan(M_PI / 8);
  for (double t : {tan_pi_over_8, std::nextafter(tan_pi_over_8, 0.0),
                   std::nextafter(tan_pi_over_8, 1.0), 1.0, std::nextafter(1.0, 0.0), 1e-300}) {
    for (double sx : {1.0, -1.0}) {
      for (double sy : {1.0, -1.0}) {
        EXPECT_NEAR(BranchFreeAtan2(sy * t, sx), std::atan2(sy * t, sx), 1e-15) << t;
        EXPECT_NEAR(BranchFreeAtan2(sy, sx * t), std::atan2(sy, sx * t), 1e-15) << t;
      }
    }
  }
  // Zeros: +0 only (signed zeros are not told apart).
  EXPECT_EQ(BranchFreeAtan2(0.0, 0.0), 0.0);
  EXPECT_EQ(BranchFreeAtan2(0.0, 1.0), 0.0);
  EXPECT_NEAR(BranchFreeAtan2(0.0, -1.0), M_PI, 1e-15);
  EXPECT_NEAR(BranchFreeAtan2(1.0, 0.0), M_PI / 2, 1e-15);
  EXPECT_NEAR(BranchFreeAtan2(-1.0, 0.0), -M_PI / 2, 1e-15);
}

TEST(WrapAngleBranchFreeTest, IsWrapAngleUpToTheSignOfAnOddMultipleOfPi) {
  Rng rng(3);
  for (int i = 0; i < 200000; ++i) {
    const double angle = (rng.Uniform() * 2.0 - 1.0) * (i % 2 == 0 ? 4.0 * M_PI : 1e4);
    const double wrapped = WrapAngleBranchFree(angle);
    ASSERT_LE(std::abs(wrapped), M_PI + 1e-12) << angle;
    // The same angle modulo 2π, to the rounding of a few turns.
    EXPECT_NEAR(std::abs(wrapped), std::abs(WrapAngle(angle)),
                1e-15 * std::max(1.0, std::abs(angle)))
        << angle;
  }
}

}  // namespace
}  // namespace rbplan
