#ifndef RBPLAN_CORE_MATH_FAST_ATAN2_H_
#define RBPLAN_CORE_MATH_FAST_ATAN2_H_

#include <cmath>

namespace rbplan {

// atan2 to within a few ulp, about three times faster than glibc's
// correctly rounded one, which was a third of every filter step (a bearing
// per landmark per particle or sigma point). Method: reduce to t = min/max in
// [0, 1]; pick the nearest centre c = k/8; atan t = atan c + atan u with
// u = (t − c)/(1 + t c), |u| ≤ 1/16, where seven odd Taylor terms leave a
// truncation error below 1e-19. Non-finite and zero arguments go to std::atan2
// so that every IEEE special case matches it exactly.
inline double FastAtan2(double y, double x) {
  const double ax = std::abs(x);
  const double ay = std::abs(y);
  if (!(ax > 0.0 || ay > 0.0) || !std::isfinite(ax) || !std::isfinite(ay)) {
    return std::atan2(y, x);
  }
  // atan(k/8), k = 0..8, as correctly rounded doubles.
  static constexpr double kAtanOfCentre[9] = {
      0.0,                0.12435499454676144, 0.24497866312686414,
      0.35877067027057225, 0.4636476090008061,  0.5585993153435624,
      0.6435011087932844,  0.7188299996216245,  0.7853981633974483};
  constexpr double kHalfPi = 1.5707963267948966;
  constexpr double kPiValue = 3.141592653589793;
  const bool swapped = ay > ax;
  const double t = swapped ? ax / ay : ay / ax;
  const int k = static_cast<int>(t * 8.0 + 0.5);
  const double c = k * 0.125;
  const double u = (t - c) / (1.0 + t * c);
  const double u2 = u * u;
  // atan u = u − u³/3 + u⁵/5 − … − u¹⁵/15 (Horner in u²).
  double series = -1.0 / 15.0;
  series = series * u2 + 1.0 / 13.0;
  series = series * u2 - 1.0 / 11.0;
  series = series * u2 + 1.0 / 9.0;
  series = series * u2 - 1.0 / 7.0;
  series = series * u2 + 1.0 / 5.0;
  series = series * u2 - 1.0 / 3.0;
  double angle = kAtanOfCentre[k] + (u + u * u2 * series);
  if (swapped) angle = kHalfPi - angle;
  if (x < 0.0) angle = kPiValue - angle;
  return std::signbit(y) ? -angle : angle;
}

// atan2 without a branch or a table, so that a loop of it over many points
// vectorizes (the SIR filter's likelihood over its particles): every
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
