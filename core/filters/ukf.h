#ifndef RBPLAN_CORE_FILTERS_UKF_H_
#define RBPLAN_CORE_FILTERS_UKF_H_

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "absl/status/status.h"
#include "core/math/gaussian.h"
#include "core/models/rb_model.h"

namespace rbplan {

// Scaled unscented transform parameters (Julier; Wan & van der Merwe).
// λ = α²(n + κ) − n; the centre mean weight is λ / (n + λ). The defaults
// (α = 1, β = 2, κ = 1) give λ = 1 and a centre weight of 1/3 for n = 2, so
// no sigma-point weight is negative (DESIGN §3.3).
struct UkfOptions {
  double alpha = 1.0;
  double beta = 2.0;
  double kappa = 1.0;
  // Eigenvalue floor used when a covariance must be repaired.
  double min_eigenvalue = 1e-9;

  // OK for a tractable state of dimension `n`, or INVALID_ARGUMENT with the
  // reason (the scaling must keep n + λ > 0).
  absl::Status Validate(int n) const;
};

// What the unscented transform predicts of the measurement: ẑ, the
// innovation covariance S = Cov[h] + R, and the cross covariance P_xz.
template <int N>
struct UkfMeasurementPrediction {
  ObservationVector mean;
  ObservationMatrix innovation_covariance;
  Eigen::Matrix<double, N, Eigen::Dynamic, (N == 1 ? Eigen::RowMajor : Eigen::ColMajor), N,
                kMaxObservationDim>
      cross_covariance;
  Eigen::LLT<ObservationMatrix> innovation_llt;
  int repairs = 0;
};

template <int N>
struct UkfUpdateResult {
  Eigen::Matrix<double, N, 1> mean;
  Eigen::Matrix<double, N, N> covariance;
  // log Λ = log N(ν; 0, S): the innovation likelihood that reweights the
  // particle (Algorithm 1, lines 3–4).
  double log_likelihood = 0.0;
  ObservationVector innovation;  // ν = z ⊖ ẑ (angles wrapped)
  double normalized_innovation_squared = 0.0;  // νᵀ S⁻¹ ν (NIS)
  int repairs = 0;  // covariances that needed more than symmetrizing
};

// Exact Kalman predict through s' = F s + b + w, w ~ N(0, Q).
template <int N>
void KalmanPredict(const LinearGaussianTransition<N>& transition,
                   Eigen::Matrix<double, N, 1>& mean, Eigen::Matrix<double, N, N>& covariance) {
  mean = transition.F * mean + transition.b;
  covariance = transition.F * covariance * transition.F.transpose() + transition.Q;
}

// Unscented Kalman measurement update for an N-dimensional Gaussian and a
// nonlinear measurement h with additive noise R. Residuals go through the
// model's residual function so that bearings near ±π never jump by 2π.
template <int N>
class UnscentedKalmanFilter {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;
  static constexpr int kSigmaPoints = 2 * N + 1;

  explicit UnscentedKalmanFilter(const UkfOptions& options = UkfOptions()) : options_(options) {
    const double lambda = options.alpha * options.alpha * (N + options.kappa) - N;
    spread_ = std::sqrt(N + lambda);
    mean_weights_.setConstant(0.5 / (N + lambda));
    covariance_weights_ = mean_weights_;
    mean_weights_(0) = lambda / (N + lambda);
    covariance_weights_(0) =
        mean_weights_(0) + (1.0 - options.alpha * options.alpha + options.beta);
  }

  const UkfOptions& options() const { return options_; }

  // The unscented transform of h over N(mean, covariance). `covariance` is
  // repaired in place if it is not positive definite.
  template <typename MeasureFn, typename ResidualFn>
  UkfMeasurementPrediction<N> PredictMeasurement(const Vector& mean, Matrix& covariance,
                                                 const ObservationMatrix& noise_covariance,
                                                 MeasureFn&& measure,
                                                 ResidualFn&& residual) const {
    UkfMeasurementPrediction<N> prediction;
    Eigen::LLT<Matrix> llt(covariance);
    if (llt.info() != Eigen::Success) {
      RepairCovariance(covariance, options_.min_eigenvalue);
      ++prediction.repairs;
      llt.compute(covariance);
    }
    const Matrix offsets = spread_ * Matrix(llt.matrixL());
    Eigen::Matrix<double, N, kSigmaPoints> sigma;
    sigma.col(0) = mean;
    for (int i = 0; i < N; ++i) {
      sigma.col(1 + i) = mean + offsets.col(i);
      sigma.col(1 + N + i) = mean - offsets.col(i);
    }
    const int m = static_cast<int>(noise_covariance.rows());
    Eigen::Matrix<double, Eigen::Dynamic, kSigmaPoints, Eigen::ColMajor, kMaxObservationDim,
                  kSigmaPoints>
        deviations(m, kSigmaPoints);
    ObservationVector centre = measure(sigma.col(0).eval());
    // ẑ = h(χ₀) + Σ Wᵢ (h(χᵢ) ⊖ h(χ₀)): averaging residuals about the centre
    // keeps the mean of angles on the right branch.
    ObservationVector offset_sum = ObservationVector::Zero(m);
    for (int i = 1; i < kSigmaPoints; ++i) {
      deviations.col(i) = residual(measure(sigma.col(i).eval()), centre);
      offset_sum += mean_weights_(i) * deviations.col(i);
    }
    deviations.col(0).setZero();
    // Residual against zero wraps the angular components of the mean itself.
    prediction.mean = residual(centre + offset_sum, ObservationVector::Zero(m).eval());
    for (int i = 0; i < kSigmaPoints; ++i) deviations.col(i) -= offset_sum;
    // S = R + D W_c Dᵀ and P_xz = X W_c Dᵀ. Coefficient-wise (lazy) products:
    // at these sizes the blocked kernels cost more than they save.
    Eigen::Matrix<double, N, kSigmaPoints> weighted_state_deviations;
    for (int i = 0; i < kSigmaPoints; ++i) {
      weighted_state_deviations.col(i) = covariance_weights_(i) * (sigma.col(i) - mean);
    }
    const auto weighted_deviations = (deviations * covariance_weights_.asDiagonal()).eval();
    prediction.innovation_covariance = noise_covariance;
    prediction.innovation_covariance += weighted_deviations.lazyProduct(deviations.transpose());
    prediction.cross_covariance = weighted_state_deviations.lazyProduct(deviations.transpose());
    prediction.innovation_llt.compute(prediction.innovation_covariance);
    if (prediction.innovation_llt.info() != Eigen::Success) {
      RepairCovariance(prediction.innovation_covariance, options_.min_eigenvalue);
      ++prediction.repairs;
      prediction.innovation_llt.compute(prediction.innovation_covariance);
    }
    return prediction;
  }

  // log N(observation; ẑ, S) under a prediction.
  template <typename ResidualFn>
  static double LogLikelihood(const UkfMeasurementPrediction<N>& prediction,
                              const ObservationVector& observation, ResidualFn&& residual) {
    const ObservationVector innovation = residual(observation, prediction.mean);
    return GaussianLogDensityFromCholesky(innovation, prediction.innovation_llt);
  }

  // The measurement update of AnalytUpd (Algorithm 1, line 3): the posterior
  // N(μ⁺, Σ⁺) given the observation, and the innovation likelihood Λ.
  template <typename MeasureFn, typename ResidualFn>
  UkfUpdateResult<N> Update(const Vector& mean, const Matrix& covariance,
                            const ObservationVector& observation,
                            const ObservationMatrix& noise_covariance, MeasureFn&& measure,
                            ResidualFn&& residual) const {
    Matrix prior_covariance = covariance;
    UkfMeasurementPrediction<N> prediction =
        PredictMeasurement(mean, prior_covariance, noise_covariance, measure, residual);
    return UpdateFromPrediction(mean, prior_covariance, prediction, observation, residual);
  }

  template <typename ResidualFn>
  UkfUpdateResult<N> UpdateFromPrediction(const Vector& mean, const Matrix& covariance,
                                          const UkfMeasurementPrediction<N>& prediction,
                                          const ObservationVector& observation,
                                          ResidualFn&& residual) const {
    UkfUpdateResult<N> result;
    result.repairs = prediction.repairs;
    result.innovation = residual(observation, prediction.mean);
    // K = P_xz S⁻¹, computed as (S⁻¹ P_xzᵀ)ᵀ through the Cholesky factor.
    const auto gain_transposed =
        prediction.innovation_llt.solve(prediction.cross_covariance.transpose()).eval();
    result.mean = mean + gain_transposed.transpose() * result.innovation;
    result.covariance = covariance - gain_transposed.transpose() * prediction.cross_covariance.transpose();
    result.covariance = 0.5 * (result.covariance + result.covariance.transpose()).eval();
    if (Eigen::LLT<Matrix>(result.covariance).info() != Eigen::Success) {
      RepairCovariance(result.covariance, options_.min_eigenvalue);
      ++result.repairs;
    }
    // One triangular solve serves both the NIS and the log-likelihood.
    const auto whitened = prediction.innovation_llt.matrixL().solve(result.innovation).eval();
    result.normalized_innovation_squared = whitened.squaredNorm();
    const auto& factor = prediction.innovation_llt.matrixLLT();
    // log det S = 2 log Π L_ii: one logarithm (S ≥ R keeps the product in range).
    double diagonal_product = 1.0;
    for (int i = 0; i < factor.rows(); ++i) diagonal_product *= factor(i, i);
    const double log_det = 2.0 * std::log(diagonal_product);
    result.log_likelihood =
        -0.5 * (result.normalized_innovation_squared + log_det + result.innovation.size() * kLog2Pi);
    return result;
  }

 private:
  UkfOptions options_;
  double spread_ = 0.0;
  Eigen::Matrix<double, kSigmaPoints, 1> mean_weights_;
  Eigen::Matrix<double, kSigmaPoints, 1> covariance_weights_;
};

}  // namespace rbplan

#endif  // RBPLAN_CORE_FILTERS_UKF_H_
