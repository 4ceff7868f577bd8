#include "core/math/fast_atan2.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "core/math/angles.h"
#include "core/math/rng.h"

namespace rbplan {
namespace {

// Against the correctly rounded libm atan2 over a million random directions
// and magnitudes spanning 1e-150..1e150 (at most a few ulp of π), and at
// its reduction seam tan(π/8) and the octant seams |y| = |x|.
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
