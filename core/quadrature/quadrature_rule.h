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
};

struct QuadratureSpec {
  QuadratureKind kind = QuadratureKind::kSmolyak;
  // Samples for Monte Carlo, points a side for Gauss–Hermite, level q for
  // Smolyak; ignored for the mean.
  int order = 3;

  // OK, or INVALID_ARGUMENT with the reason.
  absl::Status Validate() const;
  std::string ToString() const;  // e.g. "smolyak(3)", "gauss-hermite(3)", "mean"
};

// Parses "mean", "mc:<n>", "gh:<n>", "smolyak:<q>" (also the long names of
// ToString); INVALID_ARGUMENT otherwise.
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

// n independent standard-normal draws, weight 1/n each.
QuadratureRule MonteCarloRule(int dimension, int n, Rng& rng);

// Builds the deterministic rule for a spec (INVALID_ARGUMENT for Monte Carlo,
// which is drawn per use, or for an invalid spec).
absl::StatusOr<QuadratureRule> BuildQuadratureRule(int dimension, const QuadratureSpec& spec);

}  // namespace rbplan

#endif  // RBPLAN_CORE_QUADRATURE_QUADRATURE_RULE_H_
