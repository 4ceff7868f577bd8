#ifndef RBPLAN_CORE_MATH_GAUSSIAN_H_
#define RBPLAN_CORE_MATH_GAUSSIAN_H_

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "core/math/angles.h"

namespace rbplan {

inline constexpr double kLog2Pi = 1.83787706640934548356;

// Makes a covariance symmetric and positive definite in place. Returns true
// when a repair beyond symmetrization was needed (the eigenvalues were clipped
// to `min_eigenvalue`), so that callers can count repairs (docs/ARCHITECTURE.md,
// Filters).
template <typename Matrix>
bool RepairCovariance(Matrix& covariance, double min_eigenvalue) {
  covariance = 0.5 * (covariance + covariance.transpose()).eval();
  if (!covariance.allFinite()) {
    covariance.setIdentity();
    covariance *= std::max(min_eigenvalue, 1.0);
    return true;
  }
  Eigen::LLT<Matrix> llt(covariance);
  if (llt.info() == Eigen::Success) {
    // Cholesky can succeed on a matrix whose smallest eigenvalue is below the
    // floor; that is fine: it is positive definite, which is what we need.
    return false;
  }
  Eigen::SelfAdjointEigenSolver<Matrix> eigen(covariance);
  auto values = eigen.eigenvalues().eval();
  for (int i = 0; i < values.size(); ++i) values(i) = std::max(values(i), min_eigenvalue);
  covariance = eigen.eigenvectors() * values.asDiagonal() * eigen.eigenvectors().transpose();
  covariance = 0.5 * (covariance + covariance.transpose()).eval();
  return true;
}

// covariance += w d dᵀ, the weighted sums of the belief moments. A
// compile-time size evaluates the product coefficient by coefficient as
// (w d_i) d_j; at a run-time size Eigen takes its outer-product kernel,
// which pulls w out and rounds otherwise, so that size asks for the same
// coefficient-wise product (a run-time-sized model's moments are then the
// fixed-size twin's, bit for bit). The fixed-size expression is kept as it was.
template <typename Matrix, typename Vector>
void AddWeightedOuterProduct(Matrix& covariance, double w, const Vector& d) {
  if constexpr (Vector::RowsAtCompileTime == Eigen::Dynamic) {
    covariance += (w * d).lazyProduct(d.transpose());
  } else {
    covariance += w * d * d.transpose();
  }
}

// log N(residual; 0, covariance) from a Cholesky factorization that the
// caller has already checked for success.
template <typename Vector, typename Llt>
double GaussianLogDensityFromCholesky(const Vector& residual, const Llt& llt) {
  const auto whitened = llt.matrixL().solve(residual).eval();
  const auto& l = llt.matrixLLT();
  double log_det = 0.0;
  for (int i = 0; i < l.rows(); ++i) log_det += 2.0 * std::log(l(i, i));
  return -0.5 * (whitened.squaredNorm() + log_det + residual.size() * kLog2Pi);
}

}  // namespace rbplan

#endif  // RBPLAN_CORE_MATH_GAUSSIAN_H_
