#ifndef RBPLAN_CORE_FILTERS_SMALL_CHOLESKY_H_
#define RBPLAN_CORE_FILTERS_SMALL_CHOLESKY_H_

#include <cmath>

#include <Eigen/Core>

#include "absl/base/attributes.h"

namespace rbplan {

// The Cholesky factorization A = L Lᵀ of a small fixed-size symmetric
// matrix, for the UKF's per-particle algebra: the N × N prior covariance
// (sigma points) and the M × M innovation covariance S of the fixed-size
// observation paths (M = 6, 8, 16). Eigen's LLT runs the same unblocked
// algorithm through run-time-sized blocks, and its triangular solves with a
// matrix right-hand side go through the blocked (packing) GEMM kernels: at
// these sizes the call and packing overhead was a quarter of an RBPF update
// (docs/PERFORMANCE.md, "Where the time goes"). Here every loop bound is a
// compile-time constant and the solves are plain substitutions.
//
// Size = Eigen::Dynamic (with the bound MaxSize) runs the same elimination
// with the matrix's run-time size as the loop bound, on fixed-capacity
// storage: the tractable part of a run-time-sized model (rb_model.h). A
// fixed Size keeps every bound a constant, as before.
//
// The member names follow Eigen::LLT (compute, info, matrixL, matrixLLT) so
// that the UKF's generic code reads the same for both. Like Eigen::LLT it
// reads only the lower triangle and fails only on a pivot <= 0: a NaN input
// propagates into the factor instead of reporting failure, so that a NaN
// observation or mean still comes out as a NaN (unusable) update rather than
// as a "repaired" finite one.
template <int Size, int MaxSize = Size>
class SmallCholesky {
 public:
  static_assert(Size > 0 || (Size == Eigen::Dynamic && MaxSize > 0),
                "SmallCholesky needs a fixed size or a bounded run-time one");
  using Matrix = Eigen::Matrix<double, Size, Size, Eigen::ColMajor, MaxSize, MaxSize>;

  SmallCholesky() = default;
  ABSL_ATTRIBUTE_ALWAYS_INLINE explicit SmallCholesky(const Matrix& a) { compute(a); }

  // Right-looking (outer-product) elimination, column by column: each step
  // scales one column by the reciprocal pivot and updates the trailing lower
  // triangle, whose inner loop runs down contiguous column entries.
  //
  // Always inlined (with the constructor): once a translation unit also
  // instantiates run-time-sized models, whose fixed-size kernels
  // (ukf.h, kMaxFixedKernelDim) call the same SmallCholesky<1>, GCC kept
  // compute out of line in the fixed-size path too, a call per sigma-point
  // factorization (docs/PERFORMANCE.md, Run-time model sizes).
  ABSL_ATTRIBUTE_ALWAYS_INLINE SmallCholesky& compute(const Matrix& a) {
    factor_ = a;
    inverse_diagonal_.resize(factor_.rows());
    success_ = true;
    const int size = this->size();
    for (int k = 0; k < size; ++k) {
      const double pivot = factor_(k, k);
      if (pivot <= 0.0) {
        success_ = false;
        return *this;
      }
      const double diagonal = std::sqrt(pivot);
      const double inverse = 1.0 / diagonal;
      factor_(k, k) = diagonal;
      inverse_diagonal_(k) = inverse;
      for (int i = k + 1; i < size; ++i) factor_(i, k) *= inverse;
      for (int j = k + 1; j < size; ++j) {
        const double l_jk = factor_(j, k);
        for (int i = j; i < size; ++i) factor_(i, j) -= factor_(i, k) * l_jk;
      }
    }
    return *this;
  }

  Eigen::ComputationInfo info() const {
    return success_ ? Eigen::Success : Eigen::NumericalIssue;
  }

  // The matrix's order: the constant Size, or the run-time one.
  int size() const {
    if constexpr (Size == Eigen::Dynamic) {
      return static_cast<int>(factor_.rows());
    } else {
      return Size;
    }
  }

  // L in the lower triangle; the strict upper triangle holds what the input
  // had there (read it through matrixL()).
  const Matrix& matrixLLT() const { return factor_; }
  auto matrixL() const { return factor_.template triangularView<Eigen::Lower>(); }

  // X ← L⁻¹ X (forward substitution), for any X with `Size` rows.
  template <typename Derived>
  void SolveLowerInPlace(Eigen::MatrixBase<Derived>& x) const {
    const int size = this->size();
    for (int k = 0; k < size; ++k) {
      x.row(k) *= inverse_diagonal_(k);
      for (int i = k + 1; i < size; ++i) x.row(i) -= factor_(i, k) * x.row(k);
    }
  }

  // Π L_ii = sqrt(det A).
  double DiagonalProduct() const {
    double product = 1.0;
    const int size = this->size();
    for (int i = 0; i < size; ++i) product *= factor_(i, i);
    return product;
  }

 private:
  Matrix factor_;
  Eigen::Matrix<double, Size, 1, Eigen::ColMajor, MaxSize, 1> inverse_diagonal_;
  bool success_ = false;
};

// The square-root-free Cholesky factorization A = L D Lᵀ (L unit lower
// triangular, D diagonal) of a small fixed-size symmetric positive definite
// matrix: the innovation covariance S of the UKF's fixed-size path. An
// update needs only L⁻¹ applied to a few columns, D⁻¹ and det S = Π D_kk
// (UnscentedKalmanFilter::UpdateFromPrediction), so no square root is
// needed: each elimination step's critical path is one division instead of a
// square root followed by a division, which at M = 8 made the factorization
// of SmallCholesky a quarter of an RBPF update (latency-bound: each pivot
// waits for the previous column). Failure as SmallCholesky: a pivot <= 0
// (the same condition, D_kk being the square of Cholesky's L_kk); NaN
// propagates.
template <int Size>
class SmallLdlt {
 public:
  static_assert(Size > 0, "SmallLdlt needs a fixed size");
  using Matrix = Eigen::Matrix<double, Size, Size>;
  using Vector = Eigen::Matrix<double, Size, 1>;

  SmallLdlt() = default;
  explicit SmallLdlt(const Matrix& a) { compute(a); }

  // Right-looking elimination, reading the lower triangle: with c the
  // unscaled column below the pivot p, the trailing lower triangle loses
  // c cᵀ / p and the column becomes c / p.
  SmallLdlt& compute(const Matrix& a) {
    factor_ = a;
    success_ = true;
    for (int k = 0; k < Size; ++k) {
      const double pivot = factor_(k, k);
      if (pivot <= 0.0) {
        success_ = false;
        return *this;
      }
      const double inverse = 1.0 / pivot;
      pivots_(k) = pivot;
      inverse_pivots_(k) = inverse;
      for (int j = k + 1; j < Size; ++j) {
        const double scaled = factor_(j, k) * inverse;
        for (int i = j; i < Size; ++i) factor_(i, j) -= factor_(i, k) * scaled;
      }
      for (int i = k + 1; i < Size; ++i) factor_(i, k) *= inverse;
    }
    return *this;
  }

  Eigen::ComputationInfo info() const {
    return success_ ? Eigen::Success : Eigen::NumericalIssue;
  }

  // X ← L⁻¹ X (forward substitution with the unit diagonal), for any X with
  // `Size` rows.
  template <typename Derived>
  void SolveUnitLowerInPlace(Eigen::MatrixBase<Derived>& x) const {
    for (int k = 0; k < Size; ++k) {
      for (int i = k + 1; i < Size; ++i) x.row(i) -= factor_(i, k) * x.row(k);
    }
  }

  const Vector& pivots() const { return pivots_; }
  const Vector& inverse_pivots() const { return inverse_pivots_; }
  // Π D_kk = det A.
  double PivotProduct() const {
    double product = 1.0;
    for (int i = 0; i < Size; ++i) product *= pivots_(i);
    return product;
  }

 private:
  Matrix factor_;
  Vector pivots_;
  Vector inverse_pivots_;
  bool success_ = false;
};

}  // namespace rbplan

#endif  // RBPLAN_CORE_FILTERS_SMALL_CHOLESKY_H_
