#ifndef RBPLAN_CORE_MATH_ANGLES_H_
#define RBPLAN_CORE_MATH_ANGLES_H_

#include <cmath>

namespace rbplan {

inline constexpr double kPi = 3.14159265358979323846;

// Wraps an angle to (-pi, pi]. Bearings are compared through this so that an
// observation near ±pi never produces a residual of about 2*pi.
// Residuals of wrapped angles lie in (−2π, 2π], so one conditional add is
// the common path; std::remainder (slow: it is a third of a filter step's
// time) handles the rest.
inline double WrapAngle(double angle) {
  constexpr double kTwoPi = 2.0 * kPi;
  if (angle > -kPi && angle <= kPi) return angle;
  if (angle > kPi && angle <= 3.0 * kPi) return angle - kTwoPi;
  if (angle <= -kPi && angle > -3.0 * kPi) return angle + kTwoPi;
  double wrapped = std::remainder(angle, kTwoPi);  // in [-pi, pi]
  if (wrapped <= -kPi) wrapped += kTwoPi;
  return wrapped;
}

// The angle minus the nearest whole number of turns: in [-π, π] (either end
// for an odd multiple of π), without a branch, so that loops of it
// vectorize. The nearest integer comes from adding and removing 1.5·2⁵²
// (exact round-to-nearest for |angle| < 2⁵¹ turns); for a squared residual,
// where only |wrapped| matters, it is WrapAngle.
inline double WrapAngleBranchFree(double angle) {
  constexpr double kTwoPi = 2.0 * kPi;
  constexpr double kInverseTwoPi = 1.0 / kTwoPi;
  constexpr double kRoundingShift = 0x1.8p52;
  const double turns = (angle * kInverseTwoPi + kRoundingShift) - kRoundingShift;
  return angle - turns * kTwoPi;
}

}  // namespace rbplan

#endif  // RBPLAN_CORE_MATH_ANGLES_H_
