#ifndef RBPLAN_CORE_MATH_ANGLES_H_
#define RBPLAN_CORE_MATH_ANGLES_H_

#include <cmath>

namespace rbplan {

inline constexpr double kPi = 3.14159265358979323846;

// Wraps an angle to (-pi, pi]. Bearings are compared through this so that an
// observation near ±pi never produces a residual of about 2*pi.
inline double WrapAngle(double angle) {
  double wrapped = std::remainder(angle, 2.0 * kPi);  // in [-pi, pi]
  if (wrapped <= -kPi) wrapped += 2.0 * kPi;
  return wrapped;
}

}  // namespace rbplan

#endif  // RBPLAN_CORE_MATH_ANGLES_H_
