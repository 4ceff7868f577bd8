// Gauss–Hermite rules for N(0, 1) and their tensor products (docs/ARCHITECTURE.md,
// Quadrature).

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

#include "core/quadrature/quadrature_internal.h"
#include "core/quadrature/quadrature_rule.h"

namespace rbplan {
namespace {

// Orthonormal probabilists' Hermite polynomials p_k = He_k / sqrt(k!) by
// their three-term recurrence sqrt(k+1) p_{k+1} = x p_k − sqrt(k) p_{k−1},
// the recurrence whose Jacobi matrix Golub–Welsch diagonalizes. Returns
// p_{n−1}(x) and p_n(x), and Σ_{k<n} p_k(x)² in `christoffel_sum`.
struct HermiteValues {
  double p_n_minus_1 = 0.0;
  double p_n = 0.0;
  double christoffel_sum = 0.0;
};

HermiteValues EvaluateOrthonormalHermite(int n, double x) {
  HermiteValues values;
  double previous = 0.0;  // p_{-1}
  double current = 1.0;   // p_0
  double sum = 0.0;
  for (int k = 0; k < n; ++k) {
    sum += current * current;
    const double next =
        (x * current - std::sqrt(static_cast<double>(k)) * previous) / std::sqrt(k + 1.0);
    previous = current;
    current = next;
  }
  values.p_n_minus_1 = previous;
  values.p_n = current;
  values.christoffel_sum = sum;
  return values;
}

}  // namespace

namespace quadrature_internal {

double TensorPointCount(int dimension, int n) {
  return std::pow(static_cast<double>(n), static_cast<double>(dimension));
}

}  // namespace quadrature_internal

QuadratureRule GaussHermiteRule(int n) {
  quadrature_internal::CheckPrecondition(n >= 1, "GaussHermiteRule", "n >= 1");

  // Golub–Welsch: the nodes are the eigenvalues of the symmetric tridiagonal
  // Jacobi matrix of the probabilists' Hermite recurrence (zero diagonal,
  // off-diagonal sqrt(k), k = 1..n−1).
  // The matrix is already tridiagonal, so it goes straight to the
  // tridiagonal QR iteration (no Householder reduction of a dense matrix).
  const Eigen::VectorXd diagonal = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd off_diagonal(n > 1 ? n - 1 : 0);
  for (int k = 1; k < n; ++k) off_diagonal(k - 1) = std::sqrt(static_cast<double>(k));
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen;
  eigen.computeFromTridiagonal(diagonal, off_diagonal, Eigen::EigenvaluesOnly);
  quadrature_internal::CheckPrecondition(eigen.info() == Eigen::Success, "GaussHermiteRule",
                                         "the Jacobi eigenvalue iteration converges");
  Eigen::VectorXd nodes = eigen.eigenvalues();  // ascending

  // One guarded Newton step on p_n (p_n' = sqrt(n) p_{n−1}) takes the
  // eigenvalues from absolute accuracy ~eps·‖J‖ to nearly full relative
  // accuracy; it is skipped if it would move a node more than a rounding error
  // (it never should, but a jump to a neighbouring root would be silent).
  for (int i = 0; i < n; ++i) {
    const HermiteValues values = EvaluateOrthonormalHermite(n, nodes(i));
    const double derivative = std::sqrt(static_cast<double>(n)) * values.p_n_minus_1;
    if (derivative == 0.0) continue;
    const double step = values.p_n / derivative;
    if (std::isfinite(step) && std::abs(step) <= 1e-8 * (1.0 + std::abs(nodes(i)))) {
      nodes(i) -= step;
    }
  }

  // The weights are the squared first components of the normalized
  // eigenvectors. We evaluate them through the identity (Christoffel numbers)
  // v_0(x_i)² = 1 / Σ_{k<n} p_k(x_i)², which is the same number in exact
  // arithmetic, but accurate to relative rounding even for the outermost
  // weights (1e-29 at n = 40), where the eigenvector components are only
  // accurate to absolute rounding: with them E[x^78] at n = 40 is off by 3e-5
  // relative, with this identity by 1e-15.
  Eigen::VectorXd weights(n);
  for (int i = 0; i < n; ++i) {
    weights(i) = 1.0 / EvaluateOrthonormalHermite(n, nodes(i)).christoffel_sum;
  }

  // The rule is symmetric about 0; enforce it exactly so that every odd
  // moment vanishes to rounding and the middle node of an odd rule is exactly
  // 0 (Smolyak merging relies on coincident points being equal; docs/ARCHITECTURE.md,
  // Quadrature).
  for (int i = 0, j = n - 1; i <= j; ++i, --j) {
    const double x = 0.5 * (nodes(j) - nodes(i));
    const double w = 0.5 * (weights(i) + weights(j));
    nodes(i) = -x;
    nodes(j) = x;
    weights(i) = weights(j) = w;
  }
  if (n % 2 == 1) nodes(n / 2) = 0.0;
  weights /= weights.sum();  // Σ w = μ_0 = 1 for N(0, 1); remove rounding drift

  QuadratureRule rule;
  rule.points = nodes.transpose();
  rule.weights = weights;
  return rule;
}

QuadratureRule TensorGaussHermiteRule(int dimension, int n) {
  quadrature_internal::CheckPrecondition(dimension >= 1, "TensorGaussHermiteRule",
                                         "dimension >= 1");
  quadrature_internal::CheckPrecondition(n >= 1, "TensorGaussHermiteRule", "n >= 1");
  quadrature_internal::CheckPrecondition(quadrature_internal::TensorPointCount(dimension, n) <=
                                             static_cast<double>(std::numeric_limits<int>::max()),
                                         "TensorGaussHermiteRule", "n^dimension fits in an int");

  const QuadratureRule line = GaussHermiteRule(n);
  const int size = static_cast<int>(quadrature_internal::TensorPointCount(dimension, n));
  QuadratureRule rule;
  rule.points.resize(dimension, size);
  rule.weights.resize(size);
  // Point k has digits (k_0, …, k_{d−1}) in base n, the last coordinate
  // varying fastest, so the points come in lexicographic order.
  for (int k = 0; k < size; ++k) {
    int rest = k;
    double weight = 1.0;
    for (int j = dimension - 1; j >= 0; --j) {
      const int digit = rest % n;
      rest /= n;
      rule.points(j, k) = line.points(0, digit);
      weight *= line.weights(digit);
    }
    rule.weights(k) = weight;
  }
  return rule;
}

}  // namespace rbplan
