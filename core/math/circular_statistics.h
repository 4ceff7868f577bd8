#ifndef RBPLAN_CORE_MATH_CIRCULAR_STATISTICS_H_
#define RBPLAN_CORE_MATH_CIRCULAR_STATISTICS_H_

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "absl/types/span.h"
#include "core/math/angles.h"
#include "core/math/gaussian.h"

namespace rbplan {

// Weighted circular statistics of one angle (Mardia & Jupp, Directional
// Statistics, §2.3). With C = Σ wᵢ cos θᵢ, S = Σ wᵢ sin θᵢ and Σ wᵢ = 1:
//   mean                 atan2(S, C), wrapped to (−π, π];
//   mean_resultant_length R = √(C² + S²) in [0, 1] (1: every angle equal);
//   stddev               √(−2 ln R), the circular standard deviation — for a
//                        wrapped normal N(μ, σ²) exactly σ; +∞ when R = 0.
// A linear mean of angles is wrong as soon as they straddle ±π (three
// particles at π − 0.1, π, −π + 0.1 have a linear mean near π/3).
struct CircularMoments {
  double mean = 0.0;
  double mean_resultant_length = 1.0;
  double stddev = 0.0;
};

// `weights` sum to one and have the size of `angles`.
inline CircularMoments WeightedCircularMoments(absl::Span<const double> angles,
                                               absl::Span<const double> weights) {
  double c = 0.0;
  double s = 0.0;
  for (size_t i = 0; i < angles.size(); ++i) {
    c += weights[i] * std::cos(angles[i]);
    s += weights[i] * std::sin(angles[i]);
  }
  CircularMoments out;
  // Rounding can push R a hair above 1 for identical angles.
  out.mean_resultant_length = std::min(1.0, std::hypot(c, s));
  out.mean = out.mean_resultant_length > 0.0 ? WrapAngle(std::atan2(s, c)) : 0.0;
  out.stddev = out.mean_resultant_length > 0.0
                   ? std::sqrt(-2.0 * std::log(out.mean_resultant_length))
                   : std::numeric_limits<double>::infinity();
  return out;
}

// The belief's moments over a full state some of whose components are angles
// (`angle_components`), from the particles' full-state means xᵢ, their
// weights and the within-particle covariance already summed, Σ wᵢ Cᵢ
// (`within`, zero in every angle row and column: angles are sampled, never
// part of a particle's Gaussian). Linear components get the weighted mean;
// angle components the circular mean; the covariance is
//   Σ wᵢ dᵢ dᵢᵀ + within,   dᵢ = xᵢ − mean with angle entries wrapped,
// i.e. each angle's deviation is measured the short way round its circular
// mean — the local picture a tracker needs, and the linear covariance
// whenever the angles do not straddle ±π around their mean. D may be
// Eigen::Dynamic with the bound MaxD (a run-time-sized model's state); the
// size is then `within`'s.
template <int D, int MaxD = D>
struct AngleAwareMoments {
  Eigen::Matrix<double, D, 1, Eigen::ColMajor, MaxD, 1> mean;
  Eigen::Matrix<double, D, D, Eigen::ColMajor, MaxD, MaxD> covariance;
  // One per angle component, in the order of `angle_components`.
  std::vector<CircularMoments> angles;
};

// (D and MaxD are given, never deduced: the arguments may be spans made
// from vectors and Eigen expressions.)
template <int D, int MaxD = D>
AngleAwareMoments<D, MaxD> AngleAwareBeliefMoments(
    absl::Span<const std::common_type_t<Eigen::Matrix<double, D, 1, Eigen::ColMajor, MaxD, 1>>>
        states,
    absl::Span<const double> weights,
    const std::common_type_t<Eigen::Matrix<double, D, D, Eigen::ColMajor, MaxD, MaxD>>& within,
    absl::Span<const int> angle_components) {
  AngleAwareMoments<D, MaxD> out;
  out.mean.setZero(within.rows());
  for (size_t i = 0; i < states.size(); ++i) out.mean += weights[i] * states[i];
  std::vector<double> angle(states.size());
  for (const int component : angle_components) {
    for (size_t i = 0; i < states.size(); ++i) angle[i] = states[i](component);
    out.angles.push_back(WeightedCircularMoments(angle, weights));
    out.mean(component) = out.angles.back().mean;
  }
  out.covariance = within;
  for (size_t i = 0; i < states.size(); ++i) {
    Eigen::Matrix<double, D, 1, Eigen::ColMajor, MaxD, 1> deviation = states[i] - out.mean;
    for (const int component : angle_components) {
      deviation(component) = WrapAngle(deviation(component));
    }
    AddWeightedOuterProduct(out.covariance, weights[i], deviation);
  }
  return out;
}

}  // namespace rbplan

#endif  // RBPLAN_CORE_MATH_CIRCULAR_STATISTICS_H_
