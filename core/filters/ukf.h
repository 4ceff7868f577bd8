#ifndef RBPLAN_CORE_FILTERS_UKF_H_
#define RBPLAN_CORE_FILTERS_UKF_H_

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>

#include "absl/status/status.h"
#include "core/filters/small_cholesky.h"
#include "core/math/gaussian.h"
#include "core/models/rb_model.h"

namespace rbplan {

// Scaled unscented transform parameters (Julier; Wan & van der Merwe).
// λ = α²(n + κ) − n; the centre mean weight is λ / (n + λ). The defaults
// (α = 1, β = 2, κ = 1) give λ = 1 and a centre weight of 1/3 for n = 2, so
// no sigma-point weight is negative (docs/ARCHITECTURE.md, Filters).
struct UkfOptions {
  double alpha = 1.0;
  double beta = 2.0;
  double kappa = 1.0;
  // Eigenvalue floor used when a covariance must be repaired.
  double min_eigenvalue = 1e-9;

  // The RBPF's measurement update (UnscentedKalmanFilter::IteratedUpdate):
  // after the ordinary single pass, which linearizes h over the prior, it
  // re-linearizes h over the current posterior estimate and redoes the
  // Kalman update from the prior (the iterated posterior linearization
  // filter, IPLF), when h is strongly nonlinear over the prior. The trigger
  // is the first pass's own statistical linear regression: Ω = Cov[h] −
  // P_xzᵀ P⁻¹ P_xz is the covariance of h's departure from its best linear
  // fit over the prior, and the update iterates when max_i Ω_ii / R_ii (that
  // departure in units of the measurement noise variance) reaches
  // `relinearization_trigger`. On the canonical scenario it is 0.05 at the
  // start (prior σ = 1 m, landmarks ≥ 10 m away) and mostly below 0.01 later;
  // 0.07 % of the particle updates of bench/belief_update's drive reach 1
  // (0.6 % of the tests' 50-step drives). A landmark 1.25 m from a 1 m prior
  // gives about 25, 3 m about 1.4, 4 m about 0.4, 6 m about 0.1. The default
  // trigger 1 catches landmarks within about 3 m of such a prior (first-
  // posterior bias over eight seeds: single pass 0.7–1.7 σ on average,
  // iterated 0.07–0.23 σ, worst seed 1.0 σ with the landmark at 2 m); at 4–6 m
  // the single pass is still 0.2–0.4 σ off on average, which a trigger of
  // 0.1 would fix at the price of iterating 3 % of the canonical drives'
  // particle updates instead of 0.6 %. The planner's single-pass Update and
  // UpdateFromPrediction ignore these fields.
  //
  // Re-linearizations after the first pass (0: never iterate). The damped
  // iteration (IteratedUpdate) converges in 2–6 where the exact posterior is
  // close to Gaussian; where it is bimodal (a landmark inside the prior) it
  // may need about 30 (tests/core/ukf_test.cc), and 50 leaves room for that.
  // The cap bounds the cost of the rare update that needs it: 0.07 % of the
  // canonical drive's particle updates iterate at all.
  int max_relinearizations = 50;
  // Iterate when the first pass's max_i Ω_ii / R_ii is at least this (≥ 0;
  // 0 always iterates).
  double relinearization_trigger = 1.0;
  // Stop when the posterior mean of a re-linearization differs from the mean
  // of the Gaussian it linearized over by less than this, in the new
  // posterior's Mahalanobis norm, sqrt(δᵀ Σ⁺⁻¹ δ) (> 0): δ is the residual
  // of the fixed-point equation the iteration solves.
  double relinearization_tolerance = 0.05;
  static constexpr int kMaxRelinearizations = 100;

  // OK for a tractable state of dimension `n`, or INVALID_ARGUMENT with the
  // reason (the scaling must keep n + λ > 0).
  absl::Status Validate(int n) const;
};

// The innovation covariance's factorization: Eigen's LLT at run-time size
// (the dynamic path, as before), the square-root-free SmallLdlt at a fixed
// size M.
template <int M>
using InnovationFactorization =
    std::conditional_t<M == Eigen::Dynamic, Eigen::LLT<ObservationMatrix>,
                       SmallLdlt<M == Eigen::Dynamic ? 1 : M>>;

// N × M (the cross covariance P_xz); a matrix of at most one row (N = 1, or
// a run-time N bounded by MaxN = 1) must be row-major.
template <int N, int M, int MaxN = N>
using CrossCovarianceMatrix =
    Eigen::Matrix<double, N, M, (MaxN == 1 && M != 1 ? Eigen::RowMajor : Eigen::ColMajor), MaxN,
                  (M == Eigen::Dynamic ? kMaxObservationDim : M)>;

// The first n columns of x: a fixed-width block when N is fixed (as the
// fixed-size code always had it), a run-time one for N = Eigen::Dynamic.
template <int N, typename Derived>
auto LeftColumns(Eigen::MatrixBase<Derived>& x, int n) {
  if constexpr (N == Eigen::Dynamic) {
    return x.leftCols(n);
  } else {
    static_cast<void>(n);
    return x.template leftCols<N>();
  }
}
template <int N, typename Derived>
auto LeftColumns(const Eigen::MatrixBase<Derived>& x, int n) {
  if constexpr (N == Eigen::Dynamic) {
    return x.leftCols(n);
  } else {
    static_cast<void>(n);
    return x.template leftCols<N>();
  }
}

// What the unscented transform predicts of the measurement: ẑ, the
// innovation covariance S = Cov[h] + R, and the cross covariance P_xz. M is
// the observation length when it is fixed at compile time (the RBPF's
// dispatch, core/filters/rb_particle.h), or Eigen::Dynamic. MaxN bounds a
// run-time N (rb_model.h).
template <int N, int M = Eigen::Dynamic, int MaxN = N>
struct UkfMeasurementPrediction {
  ObservationVectorOf<M> mean;
  ObservationMatrixOf<M> innovation_covariance;
  CrossCovarianceMatrix<N, M, MaxN> cross_covariance;
  InnovationFactorization<M> innovation_llt;
  int repairs = 0;
};

template <int N, int M = Eigen::Dynamic, int MaxN = N>
struct UkfUpdateResult {
  VectorOf<N, MaxN> mean;
  SquareMatrixOf<N, MaxN> covariance;
  // log Λ = log N(ν; 0, S): the innovation likelihood that reweights the
  // particle (Algorithm 1, lines 3–4).
  double log_likelihood = 0.0;
  ObservationVectorOf<M> innovation;  // ν = z ⊖ ẑ (angles wrapped)
  double normalized_innovation_squared = 0.0;  // νᵀ S⁻¹ ν (NIS)
  int repairs = 0;  // covariances that needed more than symmetrizing
};

// What the iterated update did (UnscentedKalmanFilter::IteratedUpdate).
struct UkfIterationReport {
  // max_i Ω_ii / R_ii of the first pass (the trigger statistic); when the
  // cheaper upper bound max_i Cov[h]_ii / R_ii is already below the trigger,
  // that bound.
  double nonlinearity = 0.0;
  // Re-linearizations done (0: the single-pass result).
  int relinearizations = 0;
  // The last re-linearization met relinearization_tolerance. False when the
  // update did not iterate, or stopped at max_relinearizations, on a
  // non-finite iteration or with its step length at the floor.
  bool converged = false;
  // The damped iteration's step length when it stopped (1: never damped).
  double step_length = 1.0;
};

// The largest run-time N whose algebra runs on fixed-size K × K kernels (the
// smallest sizes, where loops with run-time bounds, Eigen's run-time product
// dispatch and copies through memmove cost a run-time-sized model twice the
// fixed one's time, docs/PERFORMANCE.md, Run-time model sizes). A run-time n
// ≤ kMaxFixedKernelDim computes exactly what the fixed-size code at N = n
// computes (the same functions on the same numbers), so that a run-time-sized
// model agrees bit for bit with its fixed-size twin.
inline constexpr int kMaxFixedKernelDim = 4;

// Calls fn(std::integral_constant<int, K>()) with K = n when n is in [1,
// min(MaxN, kMaxFixedKernelDim)] and returns true; false (fn not called)
// otherwise.
template <int MaxN, typename Fn>
bool WithFixedKernelDim(int n, Fn&& fn) {
  switch (n) {
    case 1:
      fn(std::integral_constant<int, 1>());
      return true;
    case 2:
      if constexpr (MaxN >= 2) {
        fn(std::integral_constant<int, 2>());
        return true;
      }
      break;
    case 3:
      if constexpr (MaxN >= 3) {
        fn(std::integral_constant<int, 3>());
        return true;
      }
      break;
    case 4:
      if constexpr (MaxN >= 4) {
        fn(std::integral_constant<int, 4>());
        return true;
      }
      break;
    default:
      break;
  }
  return false;
}

// dst ← src, src fixed-size and dst run-time-sized, coefficient by
// coefficient (Eigen's vectorized assignment of a 1 × 1 source into a bounded
// matrix has a packet path that GCC's -Warray-bounds flags as reading past the
// source; at run time it is never taken).
template <typename Dst, typename Src>
void AssignFromFixed(Dst& dst, const Src& src) {
  dst.resize(src.rows(), src.cols());
  for (Eigen::Index j = 0; j < src.cols(); ++j) {
    for (Eigen::Index i = 0; i < src.rows(); ++i) dst(i, j) = src(i, j);
  }
}

// Exact Kalman predict through s' = F s + b + w, w ~ N(0, Q). A run-time N
// of at most kMaxFixedKernelDim runs the fixed-size predict.
template <int N, int MaxN>
void KalmanPredict(const LinearGaussianTransition<N, MaxN>& transition, VectorOf<N, MaxN>& mean,
                   SquareMatrixOf<N, MaxN>& covariance) {
  if constexpr (N == Eigen::Dynamic) {
    if (WithFixedKernelDim<MaxN>(static_cast<int>(mean.size()), [&](auto size_tag) {
          constexpr int K = decltype(size_tag)::value;
          const LinearGaussianTransition<K> fixed{transition.F, transition.b, transition.Q};
          VectorOf<K> fixed_mean = mean;
          SquareMatrixOf<K> fixed_covariance = covariance;
          KalmanPredict(fixed, fixed_mean, fixed_covariance);
          AssignFromFixed(mean, fixed_mean);
          AssignFromFixed(covariance, fixed_covariance);
        })) {
      return;
    }
  }
  mean = transition.F * mean + transition.b;
  covariance = transition.F * covariance * transition.F.transpose() + transition.Q;
}

// Unscented Kalman measurement update for an N-dimensional Gaussian and a
// nonlinear measurement h with additive noise R. Residuals go through the
// model's residual function so that bearings near ±π never jump by 2π.
//
// The measurement methods take the observation length M as a template
// argument: Eigen::Dynamic (the default) works on ObservationVector and
// ObservationMatrix at run-time size; a fixed M (the RBPF's dispatch on the
// observation length, core/filters/rb_particle.h) runs the same algorithm
// on M-sized Eigen types, SmallCholesky and one forward substitution
// (UpdateFromPrediction), with every loop bound known to the compiler. The
// measure and residual functions must then return (or convert to)
// ObservationVectorOf<M>.
//
// N = Eigen::Dynamic (a run-time-sized tractable part, rb_model.h) takes the
// state dimension n ≤ MaxN at construction; the sigma points (2n + 1) and
// every N-sized matrix are then bounded-dynamic (fixed-capacity storage, no
// heap), and the algorithm is the same, step for step.
template <int N, int MaxN = N>
class UnscentedKalmanFilter;

namespace ukf_internal {
// The fixed-size filters a run-time-sized one hands its smallest sizes to
// (kMaxFixedKernelDim, defined below the filter); nothing for a fixed N.
struct NoKernels {
  explicit NoKernels(const UkfOptions&) {}
};
template <int MaxN>
struct FixedKernels;
}  // namespace ukf_internal

template <int N, int MaxN>
class UnscentedKalmanFilter {
 public:
  static_assert(N > 0 || (N == Eigen::Dynamic && MaxN > 0),
                "UnscentedKalmanFilter: a fixed N or a bounded run-time one");
  using Vector = VectorOf<N, MaxN>;
  using Matrix = SquareMatrixOf<N, MaxN>;
  static constexpr int kSigmaPoints = N == Eigen::Dynamic ? Eigen::Dynamic : 2 * N + 1;
  static constexpr int kMaxSigmaPoints = 2 * MaxN + 1;
  using SigmaWeights = Eigen::Matrix<double, kSigmaPoints, 1, Eigen::ColMajor, kMaxSigmaPoints, 1>;
  // N × (2N + 1): one row (N, or its bound, 1) must be row-major, which is
  // also what Eigen::Matrix<double, 1, 3> always was here.
  using SigmaMatrix =
      Eigen::Matrix<double, N, kSigmaPoints, (MaxN == 1 ? Eigen::RowMajor : Eigen::ColMajor), MaxN,
                    kMaxSigmaPoints>;
  template <int M>
  using Prediction = UkfMeasurementPrediction<N, M, MaxN>;
  template <int M>
  using Result = UkfUpdateResult<N, M, MaxN>;

  // `n`: the state dimension, read only when N is Eigen::Dynamic (then in
  // [1, MaxN]).
  explicit UnscentedKalmanFilter(const UkfOptions& options = UkfOptions(),
                                 int n = N == Eigen::Dynamic ? 1 : N)
      : options_(options), n_(N == Eigen::Dynamic ? n : N), kernels_(options) {
    const int dim = this->dim();
    const double lambda = options.alpha * options.alpha * (dim + options.kappa) - dim;
    spread_ = std::sqrt(dim + lambda);
    mean_weights_.setConstant(2 * dim + 1, 0.5 / (dim + lambda));
    covariance_weights_ = mean_weights_;
    mean_weights_(0) = lambda / (dim + lambda);
    covariance_weights_(0) =
        mean_weights_(0) + (1.0 - options.alpha * options.alpha + options.beta);
  }

  const UkfOptions& options() const { return options_; }
  // The state dimension: the constant N, or the run-time one.
  int dim() const {
    if constexpr (N == Eigen::Dynamic) {
      return n_;
    } else {
      return N;
    }
  }
  int sigma_points() const { return 2 * dim() + 1; }

  // The unscented transform of h over N(mean, covariance). `covariance` is
  // repaired in place if it is not positive definite.
  template <int M = Eigen::Dynamic, typename MeasureFn, typename ResidualFn>
  Prediction<M> PredictMeasurement(const Vector& mean, Matrix& covariance,
                                   const ObservationMatrixOf<M>& noise_covariance,
                                   MeasureFn&& measure, ResidualFn&& residual) const {
    using ObservationVectorM = ObservationVectorOf<M>;
    const int n = dim();
    const int sigma_points = 2 * n + 1;
    Prediction<M> prediction;
    if constexpr (N == Eigen::Dynamic) {
      if (WithKernel([&](const auto& kernel) {
            using Kernel = std::decay_t<decltype(kernel)>;
            typename Kernel::Matrix fixed_covariance = covariance;
            const auto fixed = kernel.template PredictMeasurement<M>(
                typename Kernel::Vector(mean), fixed_covariance, noise_covariance, measure,
                residual);
            AssignFromFixed(covariance, fixed_covariance);
            FromKernelPrediction<M>(fixed, prediction);
          })) {
        return prediction;
      }
    }
    SmallCholesky<N, MaxN> llt(covariance);
    if (llt.info() != Eigen::Success) {
      RepairCovariance(covariance, options_.min_eigenvalue);
      ++prediction.repairs;
      llt.compute(covariance);
    }
    const Matrix offsets = spread_ * Matrix(llt.matrixL());
    SigmaMatrix sigma;
    sigma.resize(n, sigma_points);
    sigma.col(0) = mean;
    for (int i = 0; i < n; ++i) {
      sigma.col(1 + i) = mean + offsets.col(i);
      sigma.col(1 + n + i) = mean - offsets.col(i);
    }
    const int m = static_cast<int>(noise_covariance.rows());
    Eigen::Matrix<double, M, kSigmaPoints, Eigen::ColMajor,
                  (M == Eigen::Dynamic ? kMaxObservationDim : M), kMaxSigmaPoints>
        deviations;
    deviations.resize(m, sigma_points);
    const ObservationVectorM centre = measure(sigma.col(0).eval());
    // ẑ = h(χ₀) + Σ Wᵢ (h(χᵢ) ⊖ h(χ₀)): averaging residuals about the centre
    // keeps the mean of angles on the right branch.
    ObservationVectorM offset_sum = ObservationVectorM::Zero(m);
    for (int i = 1; i < sigma_points; ++i) {
      deviations.col(i) = residual(measure(sigma.col(i).eval()), centre);
      offset_sum += mean_weights_(i) * deviations.col(i);
    }
    deviations.col(0).setZero();
    // Residual against zero wraps the angular components of the mean itself.
    prediction.mean = residual((centre + offset_sum).eval(), ObservationVectorM::Zero(m).eval());
    for (int i = 0; i < sigma_points; ++i) deviations.col(i) -= offset_sum;
    // S = R + D W_c Dᵀ and P_xz = X W_c Dᵀ. Coefficient-wise (lazy) products:
    // at these sizes the blocked kernels cost more than they save.
    SigmaMatrix weighted_state_deviations;
    weighted_state_deviations.resize(n, sigma_points);
    for (int i = 0; i < sigma_points; ++i) {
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

  // log N(observation; ẑ, S) under a prediction. At a fixed M, from the
  // LDLᵀ of S as UpdateFromPrediction does it: one forward substitution
  // y = L⁻¹ ν, νᵀ S⁻¹ ν = yᵀ D⁻¹ y, det S = Π D_kk (one logarithm).
  template <int M = Eigen::Dynamic, typename ResidualFn>
  static double LogLikelihood(const Prediction<M>& prediction,
                              const ObservationVectorOf<M>& observation, ResidualFn&& residual) {
    const ObservationVectorOf<M> innovation = residual(observation, prediction.mean);
    if constexpr (M == Eigen::Dynamic) {
      return GaussianLogDensityFromCholesky(innovation, prediction.innovation_llt);
    } else {
      ObservationVectorOf<M> whitened = innovation;
      prediction.innovation_llt.SolveUnitLowerInPlace(whitened);
      const double nis =
          whitened.dot(prediction.innovation_llt.inverse_pivots().cwiseProduct(whitened));
      return -0.5 * (nis + std::log(prediction.innovation_llt.PivotProduct()) + M * kLog2Pi);
    }
  }

  // The measurement update of AnalytUpd (Algorithm 1, line 3): the posterior
  // N(μ⁺, Σ⁺) given the observation, and the innovation likelihood Λ.
  template <int M = Eigen::Dynamic, typename MeasureFn, typename ResidualFn>
  Result<M> Update(const Vector& mean, const Matrix& covariance,
                   const ObservationVectorOf<M>& observation,
                   const ObservationMatrixOf<M>& noise_covariance, MeasureFn&& measure,
                   ResidualFn&& residual) const {
    Matrix prior_covariance = covariance;
    Prediction<M> prediction =
        PredictMeasurement<M>(mean, prior_covariance, noise_covariance, measure, residual);
    return UpdateFromPrediction(mean, prior_covariance, prediction, observation, residual);
  }

  // The RBPF's measurement update: the single-pass Update, then, if the
  // first pass shows h strongly nonlinear over the prior (UkfOptions), the
  // iterated posterior linearization filter (García-Fernández, Svensson,
  // Morelande & Särkkä, "Posterior linearization filter: principles and
  // implementation using sigma points", IEEE TSP 2015): the statistical
  // linear regression h(x) ≈ A x + b, with residual covariance Ω, of h over
  // the current posterior estimate N(μ_j, Σ_j), and the exact Kalman update
  // of the prior N(μ, Σ) through z = A x + b + e, e ~ N(0, Ω + R), repeated.
  // The first pass is the ordinary update (the SLR over the prior gives it
  // exactly), so a linear h gives the plain Kalman update and never iterates.
  //
  // The iteration is damped. Write G(q) for the Kalman update of the prior
  // through the SLR over the Gaussian q = N(μ_q, Σ_q); the IPLF looks for a
  // fixed point q = G(q). The undamped iteration q ← G(q) can cycle instead
  // of converging: with a landmark inside the prior it went round a
  // three-cycle 1.6–2.9 posterior σ from the exact posterior mean for as
  // long as it was run (tests/core/ukf_test.cc, trial 0). Here q ← q +
  // α (G(q) − q) on the mean and the covariance (a convex combination of two
  // covariances, so positive definite), the step-length control of damped
  // Gauss-Newton iterated Kalman filters; the damped PLF of Raitoharju,
  // Svensson, García-Fernández & Piché ("Damped posterior linearization
  // filter", IEEE SPL 2018) likewise damps the PLF's mean update, there by a
  // line search in a nested loop. α starts at 1, so an iteration that
  // contracts on its own is the undamped one step for step, and is halved
  // whenever the fixed-point residual δ = μ_G(q) − μ_q fails to shrink (in
  // the Mahalanobis norm of Σ_G(q)) or points against the previous residual
  // (an oscillation); it never grows back (growing it again re-entered the
  // cycle on that trial). Damping changes the path, not the fixed point, and
  // the stop test is the residual's norm, as before. The iteration also
  // stops once α is below 2⁻¹⁰ (it can no longer move).
  //
  // The posterior, the innovation and Λ all come from the final
  // linearization: the result is G(q) of the last q. An iteration that
  // returns anything non-finite is discarded and the previous one kept.
  // `iteration`, if not null, receives the trigger statistic, the number of
  // re-linearizations, whether the residual met the tolerance and the final
  // step length.
  template <int M = Eigen::Dynamic, typename MeasureFn, typename ResidualFn>
  Result<M> IteratedUpdate(const Vector& mean, const Matrix& covariance,
                           const ObservationVectorOf<M>& observation,
                           const ObservationMatrixOf<M>& noise_covariance, MeasureFn&& measure,
                           ResidualFn&& residual, UkfIterationReport* iteration = nullptr) const {
    using ObservationVectorM = ObservationVectorOf<M>;
    if constexpr (N == Eigen::Dynamic) {
      Result<M> dispatched;
      if (WithKernel([&](const auto& kernel) {
            using Kernel = std::decay_t<decltype(kernel)>;
            dispatched = FromKernelResult<M>(kernel.template IteratedUpdate<M>(
                typename Kernel::Vector(mean), typename Kernel::Matrix(covariance), observation,
                noise_covariance, measure, residual, iteration));
          })) {
        return dispatched;
      }
    }
    UkfIterationReport unused;
    UkfIterationReport& report = iteration != nullptr ? *iteration : unused;
    report = UkfIterationReport();
    Matrix prior_covariance = covariance;
    const Prediction<M> prediction =
        PredictMeasurement<M>(mean, prior_covariance, noise_covariance, measure, residual);
    // One named result, returned from every exit, so that it is built in
    // place (no copy on the common single-pass path).
    Result<M> result =
        UpdateFromPrediction(mean, prior_covariance, prediction, observation, residual);
    if (options_.max_relinearizations <= 0) return result;
    // The trigger statistic max_i Ω_ii / R_ii, Ω_ii = Cov[h]_ii − (P_xzᵀ P⁻¹
    // P_xz)_ii with Cov[h]_ii = S_ii − R_ii. Since Ω_ii ≤ Cov[h]_ii, the
    // cheap bound max_i Cov[h]_ii / R_ii settles most updates without
    // forming Ω (99 % of those of bench/belief_update's canonical drive).
    const int m = static_cast<int>(noise_covariance.rows());
    double nonlinearity = 0.0;
    for (int i = 0; i < m; ++i) {
      const double noise = noise_covariance(i, i);
      nonlinearity = std::max(nonlinearity, (prediction.innovation_covariance(i, i) - noise) /
                                                std::max(noise, options_.min_eigenvalue));
    }
    report.nonlinearity = nonlinearity;
    if (!(nonlinearity >= options_.relinearization_trigger)) return result;
    // The N × N inverses and the lazy products here and below keep this path
    // off the dynamic triangular-solve and matrix-product kernels of the
    // single pass: sharing them cost it its specialized clones (measured +10 %
    // instructions per RBPF update).
    // PredictMeasurement has made prior_covariance positive definite.
    const Matrix prior_information = prior_covariance.inverse();
    if (!prior_information.allFinite()) return result;
    nonlinearity = 0.0;
    for (int i = 0; i < m; ++i) {
      const double noise = noise_covariance(i, i);
      const Vector cross = prediction.cross_covariance.col(i);
      const double departure =
          prediction.innovation_covariance(i, i) - noise - cross.dot(prior_information * cross);
      nonlinearity = std::max(nonlinearity, departure / std::max(noise, options_.min_eigenvalue));
    }
    report.nonlinearity = nonlinearity;
    if (!(nonlinearity >= options_.relinearization_trigger)) return result;

    // q_1 = G(prior), the first pass's posterior (a full step, α = 1).
    Vector linearization_mean = result.mean;
    Matrix linearization_covariance = result.covariance;
    double step_length = 1.0;
    double previous_residual_squared = std::numeric_limits<double>::infinity();
    Vector previous_residual = Vector::Zero(dim());
    constexpr double kMinStepLength = 1.0 / 1024.0;
    for (int j = 0; j < options_.max_relinearizations; ++j) {
      // SLR of h over the current posterior estimate q_j = N(μ_j, Σ_j);
      // PredictMeasurement repairs linearization_covariance if it must.
      const Prediction<M> slr = PredictMeasurement<M>(
          linearization_mean, linearization_covariance, noise_covariance, measure, residual);
      Matrix linearization_information;
      if (!Invert(linearization_covariance, &linearization_information)) break;
      // Aᵀ = Σ_j⁻¹ P_xz,j (N × m).
      const auto gain_basis = linearization_information.lazyProduct(slr.cross_covariance).eval();
      // The linear model at the prior: ẑ = z̄_j + A (μ − μ_j), S = A Σ Aᵀ +
      // Ω_j + R = S_j + A (Σ − Σ_j) Aᵀ (S_j = Cov_j[h] + R), P_xz = Σ Aᵀ.
      Prediction<M> linearized;
      linearized.repairs = slr.repairs;
      linearized.mean = residual(
          (slr.mean + gain_basis.transpose().lazyProduct(mean - linearization_mean)).eval(),
          ObservationVectorM::Zero(m).eval());
      const Matrix covariance_change = prior_covariance - linearization_covariance;
      linearized.innovation_covariance = slr.innovation_covariance;
      linearized.innovation_covariance +=
          gain_basis.transpose().lazyProduct(covariance_change.lazyProduct(gain_basis).eval());
      linearized.innovation_covariance =
          0.5 * (linearized.innovation_covariance + linearized.innovation_covariance.transpose())
                    .eval();
      linearized.cross_covariance = prior_covariance.lazyProduct(gain_basis);
      linearized.innovation_llt.compute(linearized.innovation_covariance);
      if (linearized.innovation_llt.info() != Eigen::Success) {
        RepairCovariance(linearized.innovation_covariance, options_.min_eigenvalue);
        ++linearized.repairs;
        linearized.innovation_llt.compute(linearized.innovation_covariance);
      }
      const Result<M> next =
          UpdateFromPrediction(mean, prior_covariance, linearized, observation, residual);
      if (!next.mean.allFinite() || !next.covariance.allFinite() ||
          !std::isfinite(next.log_likelihood)) {
        break;
      }
      const int repairs = result.repairs;
      result = next;
      result.repairs += repairs;
      ++report.relinearizations;
      // The fixed-point residual δ = μ_G(q_j) − μ_j, in Σ_G(q_j)'s norm.
      const Vector fixed_point_residual = result.mean - linearization_mean;
      Matrix posterior_information;
      if (!Invert(result.covariance, &posterior_information)) break;
      const Vector weighted_residual = posterior_information.lazyProduct(fixed_point_residual);
      const double residual_squared = fixed_point_residual.dot(weighted_residual);
      if (residual_squared <
          options_.relinearization_tolerance * options_.relinearization_tolerance) {
        report.converged = true;
        break;
      }
      // Halve α when the residual did not shrink or reversed direction.
      if (!(residual_squared < previous_residual_squared) ||
          previous_residual.dot(weighted_residual) < 0.0) {
        step_length *= 0.5;
        if (step_length < kMinStepLength) break;
      }
      previous_residual_squared = residual_squared;
      previous_residual = fixed_point_residual;
      // q_{j+1} = q_j + α (G(q_j) − q_j); G(q_j) itself while undamped.
      if (step_length == 1.0) {
        linearization_mean = result.mean;
        linearization_covariance = result.covariance;
      } else {
        linearization_mean += step_length * fixed_point_residual;
        linearization_covariance += step_length * (result.covariance - linearization_covariance);
      }
    }
    report.step_length = step_length;
    return result;
  }

  template <int M, typename ResidualFn>
  Result<M> UpdateFromPrediction(const Vector& mean, const Matrix& covariance,
                                 const Prediction<M>& prediction,
                                 const ObservationVectorOf<M>& observation,
                                 ResidualFn&& residual) const {
    Result<M> result;
    if constexpr (N == Eigen::Dynamic) {
      if (WithKernel([&](const auto& kernel) {
            using Kernel = std::decay_t<decltype(kernel)>;
            // What the update reads of the prediction (not S itself).
            typename Kernel::template Prediction<M> fixed;
            fixed.mean = prediction.mean;
            fixed.cross_covariance = prediction.cross_covariance;
            fixed.innovation_llt = prediction.innovation_llt;
            fixed.repairs = prediction.repairs;
            result = FromKernelResult<M>(kernel.UpdateFromPrediction(
                typename Kernel::Vector(mean), typename Kernel::Matrix(covariance), fixed,
                observation, residual));
          })) {
        return result;
      }
    }
    result.repairs = prediction.repairs;
    result.innovation = residual(observation, prediction.mean);
    double log_det = 0.0;  // log det S (S ≥ R keeps the products below in range)
    if constexpr (M == Eigen::Dynamic) {
      // K = P_xz S⁻¹, computed as (S⁻¹ P_xzᵀ)ᵀ through the Cholesky factor.
      // At a run-time N, one vector solve per column: Eigen's solve with a
      // matrix right-hand side multiplies by each pivot's reciprocal where
      // its vector solve (N = 1 at compile time) divides, so a run-time N of
      // 1 would round otherwise than the fixed one.
      const auto gain_transposed = [&] {
        if constexpr (N == Eigen::Dynamic) {
          const int n = dim();
          Eigen::Matrix<double, Eigen::Dynamic, N, Eigen::ColMajor, kMaxObservationDim, MaxN> gain;
          gain.resize(prediction.cross_covariance.cols(), n);
          for (int j = 0; j < n; ++j) {
            gain.col(j) = prediction.innovation_llt.solve(
                prediction.cross_covariance.row(j).transpose());
          }
          return gain;
        } else {
          return prediction.innovation_llt.solve(prediction.cross_covariance.transpose()).eval();
        }
      }();
      result.mean = mean + gain_transposed.transpose() * result.innovation;
      result.covariance =
          covariance - gain_transposed.transpose() * prediction.cross_covariance.transpose();
      // One triangular solve serves both the NIS and the log-likelihood.
      const auto whitened = prediction.innovation_llt.matrixL().solve(result.innovation).eval();
      result.normalized_innovation_squared = whitened.squaredNorm();
      // log det S = 2 log Π L_ii: one logarithm.
      const auto& factor = prediction.innovation_llt.matrixLLT();
      double diagonal_product = 1.0;
      for (int i = 0; i < factor.rows(); ++i) diagonal_product *= factor(i, i);
      log_det = 2.0 * std::log(diagonal_product);
    } else {
      // One forward substitution Y = L⁻¹ [P_xzᵀ ν] (S = L D Lᵀ) serves the
      // whole update: with Z = D⁻¹ Y, K ν = P_xz S⁻¹ ν = Y_xᵀ z_ν,
      // K P_xzᵀ = P_xz S⁻¹ P_xzᵀ = Y_xᵀ Z_x and νᵀ S⁻¹ ν = y_νᵀ z_ν, so no
      // back substitution is needed; det S = Π D_kk.
      // [P_xzᵀ ν] is M × (n + 1); at a run-time n, bounded by MaxN + 1.
      const int n = dim();
      using Solved = Eigen::Matrix<double, M, (N == Eigen::Dynamic ? Eigen::Dynamic : N + 1),
                                   (M == 1 ? Eigen::RowMajor : Eigen::ColMajor), M, MaxN + 1>;
      Solved solved;
      solved.resize(M, n + 1);
      LeftColumns<N>(solved, n) = prediction.cross_covariance.transpose();
      solved.col(n) = result.innovation;
      prediction.innovation_llt.SolveUnitLowerInPlace(solved);
      const Solved scaled = prediction.innovation_llt.inverse_pivots().asDiagonal() * solved;
      const auto solved_cross = LeftColumns<N>(solved, n);
      result.mean = mean + solved_cross.transpose() * scaled.col(n);
      result.covariance = covariance - solved_cross.transpose() * LeftColumns<N>(scaled, n);
      result.normalized_innovation_squared = solved.col(n).dot(scaled.col(n));
      log_det = std::log(prediction.innovation_llt.PivotProduct());
    }
    result.covariance = 0.5 * (result.covariance + result.covariance.transpose()).eval();
    if (SmallCholesky<N, MaxN>(result.covariance).info() != Eigen::Success) {
      RepairCovariance(result.covariance, options_.min_eigenvalue);
      ++result.repairs;
    }
    result.log_likelihood =
        -0.5 * (result.normalized_innovation_squared + log_det + result.innovation.size() * kLog2Pi);
    return result;
  }

 private:
  // The inverse of a positive definite N × N matrix, or false if it is not
  // positive definite (closed form for N ≤ 4).
  static bool Invert(const Matrix& covariance, Matrix* information) {
    if (SmallCholesky<N, MaxN>(covariance).info() != Eigen::Success) return false;
    *information = covariance.inverse();
    return information->allFinite();
  }

  // A fixed-size result or prediction in this filter's types (N dynamic).
  template <int M, typename Fixed>
  static Result<M> FromKernelResult(const Fixed& fixed) {
    Result<M> result;
    AssignFromFixed(result.mean, fixed.mean);
    AssignFromFixed(result.covariance, fixed.covariance);
    result.log_likelihood = fixed.log_likelihood;
    result.innovation = fixed.innovation;
    result.normalized_innovation_squared = fixed.normalized_innovation_squared;
    result.repairs = fixed.repairs;
    return result;
  }
  template <int M, typename Fixed>
  static void FromKernelPrediction(const Fixed& fixed, Prediction<M>& prediction) {
    prediction.mean = fixed.mean;
    prediction.innovation_covariance = fixed.innovation_covariance;
    AssignFromFixed(prediction.cross_covariance, fixed.cross_covariance);
    prediction.innovation_llt = fixed.innovation_llt;
    prediction.repairs = fixed.repairs;
  }

  // Calls fn(kernel), the fixed-size filter of the run-time n, when N is
  // dynamic and n ≤ kMaxFixedKernelDim; false (fn not called) otherwise.
  template <typename Fn>
  bool WithKernel(Fn&& fn) const {
    if constexpr (N == Eigen::Dynamic) {
      return WithFixedKernelDim<MaxN>(n_, [&](auto size_tag) {
        fn(kernels_.template Get<decltype(size_tag)::value>());
      });
    } else {
      static_cast<void>(fn);
      return false;
    }
  }

  UkfOptions options_;
  int n_ = 0;  // the run-time N (read only when N is Eigen::Dynamic)
  std::conditional_t<N == Eigen::Dynamic, ukf_internal::FixedKernels<MaxN>,
                     ukf_internal::NoKernels>
      kernels_;
  double spread_ = 0.0;
  SigmaWeights mean_weights_;
  SigmaWeights covariance_weights_;
};

namespace ukf_internal {
template <int MaxN>
struct FixedKernels {
  explicit FixedKernels(const UkfOptions& options)
      : k1(options), k2(options), k3(options), k4(options) {}
  template <int K>
  const UnscentedKalmanFilter<K>& Get() const {
    if constexpr (K == 1) {
      return k1;
    } else if constexpr (K == 2) {
      return k2;
    } else if constexpr (K == 3) {
      return k3;
    } else {
      return k4;
    }
  }
  UnscentedKalmanFilter<1> k1;
  UnscentedKalmanFilter<2> k2;
  UnscentedKalmanFilter<3> k3;
  UnscentedKalmanFilter<4> k4;
};
}  // namespace ukf_internal

}  // namespace rbplan

#endif  // RBPLAN_CORE_FILTERS_UKF_H_
