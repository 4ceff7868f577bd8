#ifndef RBPLAN_CORE_FILTERS_DIAGNOSTICS_H_
#define RBPLAN_CORE_FILTERS_DIAGNOSTICS_H_

#include <vector>

#include <Eigen/Core>

#include "absl/types/span.h"

namespace rbplan {

// Turns log-weights into normalized weights (log-sum-exp with the maximum
// subtracted). Returns log Σ exp(log_weights), or -inf when every entry is
// -inf or NaN (then `weights` is left filled with zeros): the caller decides
// how to recover.
double NormalizeLogWeights(absl::Span<const double> log_weights, std::vector<double>* weights);

// Normalized effective sample size (1 / Σ w_i²) / N in (0, 1] for normalized
// weights (the paper's N_ESS divided by N).
double NormalizedEss(absl::Span<const double> weights);

// Normalized estimation error squared eᵀ P⁻¹ e (and the same form for the
// normalized innovation squared with the innovation and its covariance).
double NormalizedErrorSquared(const Eigen::VectorXd& error, const Eigen::MatrixXd& covariance);

// Quantile of the χ² distribution with `dof` > 0 degrees of freedom, p in
// (0, 1): inverts the regularized lower incomplete gamma function.
double ChiSquareQuantile(double p, double dof);

// Two-sided `confidence` bounds for the average of `runs` independent NEES
// (or NIS) values of dimension `dim`: runs · average ~ χ²(runs · dim).
struct ChiSquareBounds {
  double lower = 0.0;
  double upper = 0.0;
};
ChiSquareBounds AverageNeesBounds(int dim, int runs, double confidence = 0.95);

}  // namespace rbplan

#endif  // RBPLAN_CORE_FILTERS_DIAGNOSTICS_H_
