#ifndef RBPLAN_CORE_QUADRATURE_QUADRATURE_INTERNAL_H_
#define RBPLAN_CORE_QUADRATURE_QUADRATURE_INTERNAL_H_

// Private to core/quadrature/*.cc: limits shared by validation and the
// builders, and the contract check used by the unvalidated builders.

#include <cstdio>
#include <cstdlib>

namespace rbplan {
namespace quadrature_internal {

// Caps enforced by QuadratureSpec::Validate and BuildQuadratureRule (the
// validated path). They bound the cost of building a rule from a request a
// user typed, not the mathematics: at 40 points a side the outermost
// Gauss–Hermite weight is already 1.5e-29 (exact to degree 79), and a Smolyak
// level above 12 (degree 23) is far past the accuracy a planner here can use.
inline constexpr int kMaxDimension = 16;
inline constexpr int kMaxGaussHermitePoints = 40;
inline constexpr int kMaxSmolyakLevel = 12;
inline constexpr int kMaxMonteCarloSamples = 1000000;
// Upper bound on the points a deterministic rule may have (for Smolyak: the
// points before merging, a bound on the unique ones). 1e6 points of 16
// coordinates are 128 MB, already far more than a planning loop can afford.
inline constexpr double kMaxRulePoints = 1e6;

// Coordinates within this distance are the same point when Smolyak grids are
// merged, and coordinates this close to zero are exactly zero (docs/ARCHITECTURE.md,
// Quadrature).
inline constexpr double kMergeTolerance = 1e-12;

// The raw builders (GaussHermiteRule, SmolyakRule, ...) return a rule, not a
// status, so a violated precondition is a programming error: fail loudly
// rather than hand back an empty rule whose weighted sums are silently zero.
// No exceptions (docs/ARCHITECTURE.md, Invariants).
[[noreturn]] inline void PreconditionFailed(const char* function, const char* what) {
  std::fprintf(stderr, "rbplan quadrature: %s: precondition failed: %s\n", function, what);
  std::abort();
}

inline void CheckPrecondition(bool ok, const char* function, const char* what) {
  if (!ok) PreconditionFailed(function, what);
}

// (total number of points) of n^d, in double so that it cannot overflow.
double TensorPointCount(int dimension, int n);
// Points of the Smolyak sum before coincident ones are merged (an upper bound
// on the unique points), in double.
double SmolyakPointCountBeforeMerge(int dimension, int level);

}  // namespace quadrature_internal
}  // namespace rbplan

#endif  // RBPLAN_CORE_QUADRATURE_QUADRATURE_INTERNAL_H_
