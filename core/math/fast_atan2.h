#ifndef RBPLAN_CORE_MATH_FAST_ATAN2_H_
#define RBPLAN_CORE_MATH_FAST_ATAN2_H_

#include <cmath>

namespace rbplan {

// atan2 to within a few ulp of glibc's correctly rounded one (which was a
// third of every filter step), without a branch or a table, so that a loop of
// it over many points vectorizes (the SIR filter's likelihood over its particles): every
// choice is a select, and one division. Method: t = min/max of |x|, |y| in
// [0, 1]; above tan(π/8), atan t = π/4 + atan((t − 1)/(t + 1)), formed as
// (min − max)/(min + max) without t; then atan u = u + u³ P(u²) on
// |u| ≤ tan(π/8), P of degree 9 fitted to atan in 40-digit arithmetic
// (relative error 2.4e-16 before rounding); the octant by selects. Within a
// few ulp of π of std::atan2 for finite arguments (tested); (0, 0) gives 0
// and signed zeros are not told apart, which no caller needs.
inline double BranchFreeAtan2(double y, double x) {
  constexpr double kTanPiOver8 = 0.41421356237309503;
  constexpr double kQuarterPi = 0.78539816339744831;
  constexpr double kHalfPi = 1.5707963267948966;
  constexpr double kPiValue = 3.141592653589793;
  const double ax = std::abs(x);
  const double ay = std::abs(y);
  const double low = ay < ax ? ay : ax;
  const double high = ay < ax ? ax : ay;
  const bool reduced = low > high * kTanPiOver8;
  const double numerator = reduced ? low - high : low;
  const double denominator = reduced ? low + high : high;
  const double u = numerator / (denominator > 0.0 ? denominator : 1.0);
  const double z = u * u;
  double p = 0x1.516d9cac3cbf2p-6;
  p = p * z - 0x1.60445c78257f8p-5;
  p = p * z + 0x1.d080dede35d27p-5;
  p = p * z - 0x1.0fd3cd52df4c5p-4;
  p = p * z + 0x1.3af5dd528df63p-4;
  p = p * z - 0x1.745b40d169ce9p-4;
  p = p * z + 0x1.c71c5f5cdf5b0p-4;
  p = p * z - 0x1.249248edb452ap-3;
  p = p * z + 0x1.99999998ef4e5p-3;
  p = p * z - 0x1.5555555554f16p-2;
  double angle = (reduced ? kQuarterPi : 0.0) + (u + u * z * p);
  angle = ay > ax ? kHalfPi - angle : angle;
  angle = x < 0.0 ? kPiValue - angle : angle;
  return y < 0.0 ? -angle : angle;
}

}  // namespace rbplan

#endif  // RBPLAN_CORE_MATH_FAST_ATAN2_H_
