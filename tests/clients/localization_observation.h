#ifndef RBPLAN_TESTS_CLIENTS_LOCALIZATION_OBSERVATION_H_
#define RBPLAN_TESTS_CLIENTS_LOCALIZATION_OBSERVATION_H_

// A noise-free observation of the canonical localization scenario, so that
// client tests can send plausible data without linking core (clients talk to
// the server over the wire only).

#include <cmath>
#include <vector>

namespace rbplan::client_tests {

// (ρ1, φ1, …, ρ4, φ4) from pose (x, y, heading) to the four default
// landmarks, bearings wrapped to (−π, π].
inline std::vector<double> CanonicalObservation(double x, double y, double heading) {
  constexpr double kPi = 3.14159265358979323846;
  const double landmarks[4][2] = {{-10.0, 0.0}, {0.0, -10.0}, {5.0, 5.0}, {-5.0, 5.0}};
  std::vector<double> observation;
  for (const auto& landmark : landmarks) {
    const double dx = landmark[0] - x;
    const double dy = landmark[1] - y;
    double bearing = std::atan2(dy, dx) - heading;
    while (bearing > kPi) bearing -= 2.0 * kPi;
    while (bearing <= -kPi) bearing += 2.0 * kPi;
    observation.push_back(std::hypot(dx, dy));
    observation.push_back(bearing);
  }
  return observation;
}

}  // namespace rbplan::client_tests

#endif  // RBPLAN_TESTS_CLIENTS_LOCALIZATION_OBSERVATION_H_
