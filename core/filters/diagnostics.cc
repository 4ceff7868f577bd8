#include "core/filters/diagnostics.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "absl/types/span.h"

namespace rbplan {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kEpsilon = std::numeric_limits<double>::epsilon();

// Iteration caps for the incomplete-gamma expansions. Both converge in
// O(sqrt(a)) terms near x ≈ a (the hardest place), so this allows a up to
// ~1e8 (dof ~ 2e8) before accuracy degrades; far beyond any NEES use.
constexpr int kMaxGammaIterations = 1000000;

// log of the common prefactor x^a e^{-x} / Γ(a) of both expansions, formed in
// log space because x^a and Γ(a) overflow separately long before their ratio
// does.
double LogGammaPrefactor(double a, double x) { return a * std::log(x) - x - std::lgamma(a); }

// Regularized incomplete gamma functions P(a, x) and Q(a, x) = 1 - P(a, x),
// for a > 0, x > 0. Whichever of the two is computed directly is accurate to
// a few ulp *relative*; the other is 1 minus it. Callers that need a small
// tail should therefore use the tail in the region where it is the direct
// one, which is where it is small:
//  * x < a + 1: the series P = e^{-x} x^a / Γ(a) · Σ_{n>=0} x^n / (a (a+1) ... (a+n))
//    has positive terms whose ratio x / (a + n) is below 1 from the start;
//  * otherwise: the continued fraction
//    Q = e^{-x} x^a / Γ(a) · 1 / (x + 1 - a - 1·(1-a) / (x + 3 - a - 2·(2-a) / (x + 5 - a - ...)))
//    converges quickly, while the series would need ~x terms.
struct IncompleteGamma {
  double p = 0.0;
  double q = 1.0;
};

IncompleteGamma RegularizedIncompleteGamma(double a, double x) {
  IncompleteGamma result;
  if (x <= 0.0) return result;
  if (std::isinf(x)) {
    result.p = 1.0;
    result.q = 0.0;
    return result;
  }
  const double log_prefactor = LogGammaPrefactor(a, x);
  if (x < a + 1.0) {
    double term = 1.0 / a;
    double sum = term;
    for (int n = 1; n < kMaxGammaIterations; ++n) {
      term *= x / (a + n);
      sum += term;
      if (term < sum * kEpsilon) break;
    }
    result.p = std::min(1.0, sum * std::exp(log_prefactor));
    result.q = 1.0 - result.p;
    return result;
  }
  // Modified Lentz evaluation of the continued fraction b_0 + a_1 / (b_1 + a_2 / (b_2 + ...))
  // with b_n = x + 2n + 1 - a and a_n = -n (n - a). `tiny` replaces exact
  // zeros in the recurrences, which would otherwise divide by zero.
  const double tiny = std::numeric_limits<double>::min() / kEpsilon;
  double b = x + 1.0 - a;
  double c = 1.0 / tiny;
  double d = 1.0 / b;
  double fraction = d;
  for (int n = 1; n < kMaxGammaIterations; ++n) {
    const double an = -n * (n - a);
    b += 2.0;
    d = an * d + b;
    if (std::fabs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    fraction *= delta;
    if (std::fabs(delta - 1.0) < kEpsilon) break;
  }
  result.q = std::min(1.0, fraction * std::exp(log_prefactor));
  result.p = 1.0 - result.q;
  return result;
}

// Standard normal quantile to ~4.5e-4 absolute (Abramowitz & Stegun 26.2.23).
// Only used for the starting point of the χ² inversion, which the Newton
// iteration then refines, so a cheap approximation is the right trade-off.
double ApproximateNormalQuantile(double p) {
  const double tail = p < 0.5 ? p : 1.0 - p;
  const double t = std::sqrt(-2.0 * std::log(tail));
  const double z = t - (2.515517 + t * (0.802853 + t * 0.010328)) /
                           (1.0 + t * (1.432788 + t * (0.189269 + t * 0.001308)));
  return p < 0.5 ? -z : z;
}

}  // namespace

double NormalizeLogWeights(absl::Span<const double> log_weights, std::vector<double>* weights) {
  weights->assign(log_weights.size(), 0.0);
  // Maximum over the non-NaN entries (NaN is treated as -inf: a particle
  // whose likelihood could not be evaluated gets no weight rather than
  // poisoning the whole set).
  double max_log = -kInf;
  for (double lw : log_weights) {
    if (lw > max_log) max_log = lw;  // false for NaN
  }
  if (max_log == -kInf) return -kInf;

  if (max_log == kInf) {
    // Some entries are +inf: they dominate everything finite, so they share
    // the mass equally; the total is +inf.
    std::size_t infinite = 0;
    for (double lw : log_weights) infinite += (lw == kInf) ? 1 : 0;
    for (std::size_t i = 0; i < log_weights.size(); ++i) {
      if (log_weights[i] == kInf) (*weights)[i] = 1.0 / static_cast<double>(infinite);
    }
    return kInf;
  }

  // With the maximum subtracted every exponent is <= 0 and the largest term
  // is exactly 1, so the sum is in [1, N]: it neither overflows nor
  // underflows, whatever the scale of the log-weights (e.g. -1e6).
  double sum = 0.0;
  for (std::size_t i = 0; i < log_weights.size(); ++i) {
    const double lw = log_weights[i];
    if (std::isnan(lw)) continue;
    const double w = std::exp(lw - max_log);
    (*weights)[i] = w;
    sum += w;
  }
  const double inverse = 1.0 / sum;
  for (double& w : *weights) w *= inverse;
  return max_log + std::log(sum);
}

double NormalizedEss(absl::Span<const double> weights) {
  // (Σ w)² / (N Σ w²): equal to 1 / (N Σ w²) for normalized weights, and
  // scale-invariant, so weights that sum to 1 only within rounding (or not at
  // all) still give the right answer.
  double sum = 0.0;
  double sum_squares = 0.0;
  for (double w : weights) {
    sum += w;
    sum_squares += w * w;
  }
  // No particles, or no mass: there is no effective sample at all.
  if (weights.empty() || !(sum_squares > 0.0)) return 0.0;
  const double ess = (sum * sum) / (sum_squares * static_cast<double>(weights.size()));
  // Cauchy–Schwarz bounds the exact value by 1; rounding could exceed it by an ulp.
  return std::min(ess, 1.0);
}

double NormalizedErrorSquared(const Eigen::VectorXd& error, const Eigen::MatrixXd& covariance) {
  if (covariance.rows() != error.size() || covariance.cols() != error.size()) return kNaN;
  if (error.size() == 0) return 0.0;
  // Solve P x = e instead of forming P⁻¹: cheaper and better conditioned.
  // Cholesky is the normal path for a covariance; LDLT (whose solve uses the
  // pseudo-inverse of zero pivots) is the fallback for a semi-definite one,
  // which a filter can produce transiently.
  Eigen::LLT<Eigen::MatrixXd> llt(covariance);
  if (llt.info() == Eigen::Success) {
    // eᵀ P⁻¹ e = ‖L⁻¹ e‖², which is non-negative by construction.
    return llt.matrixL().solve(error).squaredNorm();
  }
  // An indefinite matrix is not a covariance and has no meaningful NEES:
  // NaN makes that visible instead of returning a possibly negative number.
  Eigen::LDLT<Eigen::MatrixXd> ldlt(covariance);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return kNaN;
  const double value = error.dot(ldlt.solve(error));
  return std::isfinite(value) ? value : kInf;
}

double ChiSquareQuantile(double p, double dof) {
  if (std::isnan(p) || std::isnan(dof) || !(dof > 0.0) || p < 0.0 || p > 1.0) return kNaN;
  if (p == 0.0) return 0.0;
  if (p == 1.0) return kInf;

  // χ²(k) is Gamma(a = k/2, scale 2): solve P(a, x) = p for x, return 2x.
  const double a = 0.5 * dof;
  // For p <= 1/2 solve P(x) - p = 0; above, solve (1 - p) - Q(x) = 0. 1 - p is
  // exact in that range and Q is computed directly where it is small, so
  // upper-tail quantiles keep their relative accuracy.
  const bool lower_tail = p <= 0.5;
  const double tail_target = lower_tail ? p : 1.0 - p;
  // Increasing in x, zero at the root.
  auto residual = [&](double x) {
    const IncompleteGamma g = RegularizedIncompleteGamma(a, x);
    return lower_tail ? g.p - tail_target : tail_target - g.q;
  };

  // Lower bracket: P(a, x) <= x^a / Γ(a + 1) (drop e^{-x} <= 1 from the
  // integrand), so x_low = (p Γ(a + 1))^{1/a} has P(a, x_low) <= p. It is also
  // the asymptotically exact root for small p.
  double lo = std::exp((std::log(p) + std::lgamma(a + 1.0)) / a);
  if (!(lo > 0.0) || !std::isfinite(lo)) lo = std::numeric_limits<double>::min();
  double f_lo = residual(lo);
  // Guard the bound against rounding in P near the root.
  while (f_lo > 0.0 && lo > std::numeric_limits<double>::min()) {
    lo *= 0.5;
    f_lo = residual(lo);
  }
  // Only reachable when the root is below the smallest normal double (e.g.
  // p = 1e-300 with dof = 1, whose quantile is ~1e-600): return that floor
  // rather than a denormal or zero, which callers may divide by.
  if (f_lo >= 0.0) return 2.0 * lo;

  // Starting point: Wilson–Hilferty (χ²/k)^{1/3} ≈ N(1 - 2/(9k), 2/(9k)),
  // good to a few parts in 1e3 except in the far lower tail of small k, where
  // the lower bound above is better.
  const double h = 2.0 / (9.0 * dof);
  const double cube = 1.0 - h + ApproximateNormalQuantile(p) * std::sqrt(h);
  double x = cube > 0.0 ? 0.5 * dof * cube * cube * cube : lo;
  if (!(x > lo) || !std::isfinite(x)) x = lo;

  // Upper bracket: double until the residual changes sign.
  double hi = std::max(x, std::max(lo, a + 1.0));
  double f_hi = residual(hi);
  for (int i = 0; i < 2100 && f_hi <= 0.0; ++i) {
    lo = hi;
    f_lo = f_hi;
    hi *= 2.0;
    f_hi = residual(hi);
  }
  if (f_hi <= 0.0) return kInf;
  if (!(x > lo && x < hi)) x = 0.5 * (lo + hi);

  // Safeguarded Newton in t = ln x: df/dt = x · pdf(x) = e^{-x} x^a / Γ(a),
  // which keeps the steps well scaled across the many decades the quantile
  // can span (1e-20 for p = 1e-10, k = 1). A step that leaves the bracket,
  // or that fails to be finite, is replaced by bisection (in t for wide
  // brackets, in x once it is within a factor of two), so the bracket
  // always shrinks and convergence is guaranteed.
  constexpr double kRelativeTolerance = 1e-13;
  for (int iteration = 0; iteration < 300; ++iteration) {
    const double f = residual(x);
    if (f == 0.0) break;
    if (f < 0.0) {
      lo = x;
    } else {
      hi = x;
    }
    const double slope = std::exp(LogGammaPrefactor(a, x));
    double next = x * std::exp(-f / slope);
    const bool newton_ok = std::isfinite(next) && next > lo && next < hi && slope > 0.0;
    if (!newton_ok) next = hi < 2.0 * lo ? 0.5 * (lo + hi) : std::sqrt(lo) * std::sqrt(hi);
    const double change = std::fabs(next - x);
    x = next;
    if (newton_ok && change <= kRelativeTolerance * x) break;
    if (hi - lo <= kRelativeTolerance * lo) {
      x = 0.5 * (lo + hi);
      break;
    }
  }
  return 2.0 * x;
}

ChiSquareBounds AverageNeesBounds(int dim, int runs, double confidence) {
  ChiSquareBounds bounds;
  if (dim <= 0 || runs <= 0 || !(confidence > 0.0 && confidence < 1.0)) {
    bounds.lower = kNaN;
    bounds.upper = kNaN;
    return bounds;
  }
  // runs · average ~ χ²(runs · dim); the equal-tailed interval of that sum,
  // divided by runs, bounds the average.
  const double dof = static_cast<double>(dim) * static_cast<double>(runs);
  const double alpha = 1.0 - confidence;
  bounds.lower = ChiSquareQuantile(0.5 * alpha, dof) / runs;
  bounds.upper = ChiSquareQuantile(1.0 - 0.5 * alpha, dof) / runs;
  return bounds;
}

}  // namespace rbplan
