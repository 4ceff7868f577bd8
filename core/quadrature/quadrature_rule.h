#ifndef RBPLAN_CORE_QUADRATURE_QUADRATURE_RULE_H_
#define RBPLAN_CORE_QUADRATURE_QUADRATURE_RULE_H_

#include <string>

#include <Eigen/Core>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/math/rng.h"

namespace rbplan {

// A rule for E[f(z)], z ~ N(0, I_d): E[f] ≈ Σ_k weights(k) f(points.col(k)).
// Weights sum to one and may be negative (Smolyak). Map to N(μ, Σ) with
// x_k = μ + L z_k, L the Cholesky factor of Σ (docs/ARCHITECTURE.md, Quadrature).
struct QuadratureRule {
  Eigen::MatrixXd points;   // d × M
  Eigen::VectorXd weights;  // M
  int dimension() const { return static_cast<int>(points.rows()); }
  int size() const { return static_cast<int>(points.cols()); }
};

enum class QuadratureKind {
  kMean,          // the single point at the mean
  kMonteCarlo,    // `order` standard-normal samples, weight 1/order, fresh per use
  kGaussHermite,  // tensor product of `order`-point Gauss–Hermite rules
  kSmolyak,       // Smolyak sparse grid of level `order` (q = 1 is the mean)
  kCubature,      // third-degree spherical-radial cubature: 2d points (order ignored)
  // The `order`-point Gauss–Hermite tensor while it has at most
  // kAutoMaxTensorPoints points, the cubature beyond: positive weights in
  // every dimension, and a cost that grows as 2d rather than order^d
  // (docs/ARCHITECTURE.md, Quadrature).
  kAuto,
};

// The largest tensor product kAuto builds: 3^4 (Gauss–Hermite 3 up to four
// analytic dimensions, 2 up to six). The built-in models integrate two
// dimensions, where kAuto is the tensor rule bit for bit.
inline constexpr double kAutoMaxTensorPoints = 81;

struct QuadratureSpec {
  QuadratureKind kind = QuadratureKind::kSmolyak;
  // Samples for Monte Carlo, points a side for Gauss–Hermite and for the
  // tensor rule of kAuto, level q for Smolyak; ignored for the mean and the
  // cubature.
  int order = 3;

  // OK, or INVALID_ARGUMENT with the reason.
  absl::Status Validate() const;
  std::string ToString() const;  // e.g. "smolyak(3)", "gauss-hermite(3)", "auto(3)", "mean"
};

// Parses "mean", "cubature", "mc:<n>", "gh:<n>", "smolyak:<q>", "auto:<n>"
// (also the long names of ToString); INVALID_ARGUMENT otherwise.
absl::StatusOr<QuadratureSpec> ParseQuadratureSpec(const std::string& text);

// 1-D Gauss–Hermite rule for N(0, 1) (probabilists'), by Golub–Welsch:
// the eigenvalues of the Jacobi matrix with off-diagonal sqrt(k) are the
// nodes, and the squared first eigenvector components the weights.
// n ≥ 1. Nodes ascending.
QuadratureRule GaussHermiteRule(int n);

// Tensor product of n-point rules in d dimensions: n^d points.
QuadratureRule TensorGaussHermiteRule(int dimension, int n);

// Smolyak sparse grid of level q ≥ 1 over non-nested Gauss–Hermite rules
// (level k uses the k-point rule), with coincident points merged. Level q is
// exact for every monomial of total degree ≤ 2q − 1.
QuadratureRule SmolyakRule(int dimension, int level);

QuadratureRule MeanRule(int dimension);

// Third-degree spherical-radial cubature (Arasaratnam & Haykin, "Cubature
// Kalman Filters", 2009): the 2d points ±√d e_i, weight 1/(2d) each, exact
// for every monomial of total degree ≤ 3. Point 2i is +√d e_i, 2i + 1 is
// −√d e_i.
QuadratureRule CubatureRule(int dimension);

// What kAuto of `order` points a side is in `dimension` dimensions: the
// Gauss–Hermite spec while order^dimension ≤ kAutoMaxTensorPoints, the
// cubature otherwise. Any other spec is returned as it is.
QuadratureSpec ResolveAutoQuadrature(int dimension, const QuadratureSpec& spec);

// n independent standard-normal draws, weight 1/n each.
QuadratureRule MonteCarloRule(int dimension, int n, Rng& rng);

// Builds the deterministic rule for a spec (INVALID_ARGUMENT for Monte Carlo,
// which is drawn per use, or for an invalid spec).
absl::StatusOr<QuadratureRule> BuildQuadratureRule(int dimension, const QuadratureSpec& spec);

}  // namespace rbplan

#endif  // RBPLAN_CORE_QUADRATURE_QUADRATURE_RULE_H_
