#include "core/filters/diagnostics.h"

#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "gtest/gtest.h"

namespace rbplan {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------
// NormalizeLogWeights

TEST(NormalizeLogWeightsTest, MatchesDirectComputationOnModerateValues) {
  const std::vector<double> log_weights = {-3.2, 0.7, 1.9, -0.4, 4.1, -5.0, 2.2};
  double direct_sum = 0.0;
  for (double lw : log_weights) direct_sum += std::exp(lw);
  std::vector<double> weights;
  const double log_total = NormalizeLogWeights(log_weights, &weights);
  EXPECT_NEAR(log_total, std::log(direct_sum), 1e-14);
  ASSERT_EQ(weights.size(), log_weights.size());
  for (size_t i = 0; i < log_weights.size(); ++i) {
    EXPECT_NEAR(weights[i], std::exp(log_weights[i]) / direct_sum, 1e-15);
  }
}

TEST(NormalizeLogWeightsTest, HugeNegativeLogsDoNotUnderflow) {
  // exp(-1e6) is 0 in double precision; a naive normalization would divide
  // 0 by 0. Only the differences matter: weights ∝ 1, e^-1, e^-2, e^-0.5.
  const std::vector<double> log_weights = {-1e6, -1e6 - 1.0, -1e6 - 2.0, -1e6 - 0.5};
  const std::vector<double> relative = {1.0, std::exp(-1.0), std::exp(-2.0), std::exp(-0.5)};
  double relative_sum = 0.0;
  for (double r : relative) relative_sum += r;
  std::vector<double> weights;
  const double log_total = NormalizeLogWeights(log_weights, &weights);
  // The log of the total is -1e6 + log(Σ relative); its absolute accuracy is
  // limited by the ulp of 1e6 (~1.2e-10).
  EXPECT_NEAR(log_total, -1e6 + std::log(relative_sum), 1e-9);
  double sum = 0.0;
  for (size_t i = 0; i < weights.size(); ++i) {
    EXPECT_NEAR(weights[i], relative[i] / relative_sum, 1e-15);
    sum += weights[i];
  }
  EXPECT_NEAR(sum, 1.0, 1e-15);
}

TEST(NormalizeLogWeightsTest, HugePositiveLogsDoNotOverflow) {
  // exp(1e6) overflows. 1e6 + ln 3 is rounded to the ulp of 1e6 (~1.2e-10),
  // so the reference uses the difference actually stored (exact by Sterbenz).
  const std::vector<double> log_weights = {1e6, 1e6 + std::log(3.0)};
  const double ratio = std::exp(log_weights[1] - log_weights[0]);  // ≈ 3
  std::vector<double> weights;
  const double log_total = NormalizeLogWeights(log_weights, &weights);
  EXPECT_NEAR(log_total, 1e6 + std::log(4.0), 1e-9);
  EXPECT_NEAR(weights[0], 1.0 / (1.0 + ratio), 1e-15);
  EXPECT_NEAR(weights[1], ratio / (1.0 + ratio), 1e-15);
  EXPECT_NEAR(weights[0], 0.25, 1e-10);
}

TEST(NormalizeLogWeightsTest, AllMinusInfinityOrNaNGivesMinusInfinityAndZeros) {
  for (const std::vector<double>& log_weights :
       {std::vector<double>{-kInf, -kInf, -kInf}, std::vector<double>{kNaN, -kInf, kNaN},
        std::vector<double>{kNaN}}) {
    std::vector<double> weights = {0.3, 0.3};  // stale content must go
    const double log_total = NormalizeLogWeights(log_weights, &weights);
    EXPECT_EQ(log_total, -kInf);
    ASSERT_EQ(weights.size(), log_weights.size());
    for (double w : weights) EXPECT_EQ(w, 0.0);
  }
}

TEST(NormalizeLogWeightsTest, EmptyInputGivesMinusInfinity) {
  std::vector<double> weights = {1.0};
  EXPECT_EQ(NormalizeLogWeights(std::vector<double>{}, &weights), -kInf);
  EXPECT_TRUE(weights.empty());
}

TEST(NormalizeLogWeightsTest, NaNEntriesAreTreatedAsMinusInfinity) {
  const std::vector<double> log_weights = {kNaN, 0.0, std::log(3.0), -kInf};
  std::vector<double> weights;
  const double log_total = NormalizeLogWeights(log_weights, &weights);
  EXPECT_NEAR(log_total, std::log(4.0), 1e-15);
  EXPECT_EQ(weights[0], 0.0);
  EXPECT_NEAR(weights[1], 0.25, 1e-15);
  EXPECT_NEAR(weights[2], 0.75, 1e-15);
  EXPECT_EQ(weights[3], 0.0);
}

TEST(NormalizeLogWeightsTest, PlusInfinityEntriesShareTheMass) {
  const std::vector<double> log_weights = {kInf, 5.0, kInf, kNaN};
  std::vector<double> weights;
  EXPECT_EQ(NormalizeLogWeights(log_weights, &weights), kInf);
  EXPECT_EQ(weights, (std::vector<double>{0.5, 0.0, 0.5, 0.0}));
}

// ---------------------------------------------------------------------------
// NormalizedEss

TEST(NormalizedEssTest, UniformIsOne) {
  for (int n : {1, 3, 7, 1000}) {
    const std::vector<double> weights(n, 1.0 / n);
    // Summing N rounded copies of 1/N accumulates ~N ulp.
    EXPECT_NEAR(NormalizedEss(weights), 1.0, 1e-15 * n + 1e-15) << n;
  }
}

TEST(NormalizedEssTest, OneHotIsOneOverN) {
  std::vector<double> weights(8, 0.0);
  weights[5] = 1.0;
  EXPECT_DOUBLE_EQ(NormalizedEss(weights), 1.0 / 8.0);
}

TEST(NormalizedEssTest, HandComputedCase) {
  // Σ w² = 1/4 + 1/16 + 1/16 = 3/8, ESS = 8/3, normalized by N = 3: 8/9.
  EXPECT_DOUBLE_EQ(NormalizedEss(std::vector<double>{0.5, 0.25, 0.25}), 8.0 / 9.0);
  // Two equal weights and two zeros: ESS = 2 of 4.
  EXPECT_DOUBLE_EQ(NormalizedEss(std::vector<double>{0.0, 0.5, 0.0, 0.5}), 0.5);
}

TEST(NormalizedEssTest, ScaleInvariantAndSafeOnEmptyOrZero) {
  EXPECT_DOUBLE_EQ(NormalizedEss(std::vector<double>{2.0, 1.0, 1.0}), 8.0 / 9.0);
  EXPECT_EQ(NormalizedEss(std::vector<double>{}), 0.0);
  EXPECT_EQ(NormalizedEss(std::vector<double>{0.0, 0.0}), 0.0);
}

// ---------------------------------------------------------------------------
// NormalizedErrorSquared

TEST(NormalizedErrorSquaredTest, MatchesHandComputationWith2x2Covariance) {
  // P = [[4, 1], [1, 2]], det 7, P⁻¹ = [[2, -1], [-1, 4]] / 7.
  Eigen::MatrixXd covariance(2, 2);
  covariance << 4.0, 1.0, 1.0, 2.0;
  Eigen::VectorXd error(2);
  error << 1.0, 2.0;
  // (2·1 - 2·1·2 + 4·4) / 7 = 14 / 7.
  EXPECT_NEAR(NormalizedErrorSquared(error, covariance), 2.0, 1e-14);
  error << 3.0, -1.0;
  // P⁻¹ e = [7, -7] / 7 = [1, -1]; eᵀ P⁻¹ e = 3 + 1.
  EXPECT_NEAR(NormalizedErrorSquared(error, covariance), 4.0, 1e-14);
}

TEST(NormalizedErrorSquaredTest, IdentityCovarianceGivesSquaredNorm) {
  Eigen::VectorXd error(3);
  error << 1.0, -2.0, 0.5;
  EXPECT_NEAR(NormalizedErrorSquared(error, Eigen::MatrixXd::Identity(3, 3)), 5.25, 1e-14);
}

TEST(NormalizedErrorSquaredTest, SemiDefiniteUsesPseudoInverseAndBadInputsAreNaN) {
  Eigen::MatrixXd semi(2, 2);
  semi << 4.0, 0.0, 0.0, 0.0;
  Eigen::VectorXd error(2);
  error << 2.0, 0.0;
  EXPECT_NEAR(NormalizedErrorSquared(error, semi), 1.0, 1e-14);

  Eigen::MatrixXd indefinite(2, 2);
  indefinite << 1.0, 0.0, 0.0, -1.0;
  EXPECT_TRUE(std::isnan(NormalizedErrorSquared(error, indefinite)));
  EXPECT_TRUE(std::isnan(NormalizedErrorSquared(error, Eigen::MatrixXd::Identity(3, 3))));
}

// ---------------------------------------------------------------------------
// ChiSquareQuantile
//
// References: published table values (cross-checked with 40-digit mpmath,
// gammainc + bisection), and closed forms of the χ² CDF that do not go through
// the incomplete gamma function: dof 1: erf(√(q/2)); dof 2: 1 - e^{-q/2};
// dof 3: erf(√x) - 2√(x/π) e^{-x}; even dof 2m: 1 - e^{-x} Σ_{j<m} x^j/j!
// (x = q/2).

TEST(ChiSquareQuantileTest, MatchesTableValues) {
  EXPECT_NEAR(ChiSquareQuantile(0.975, 1), 5.0238861873148874, 1e-12 * 5.02);
  EXPECT_NEAR(ChiSquareQuantile(0.025, 2), 0.050635615968579754, 1e-12 * 0.0506);
  EXPECT_NEAR(ChiSquareQuantile(0.95, 10), 18.307038053275144, 1e-12 * 18.3);
  EXPECT_NEAR(ChiSquareQuantile(0.05, 3), 0.35184631774927141, 1e-12 * 0.352);
  EXPECT_NEAR(ChiSquareQuantile(0.025, 100), 74.221927474923726, 1e-12 * 74.2);
  EXPECT_NEAR(ChiSquareQuantile(0.975, 100), 129.56119718583659, 1e-12 * 129.6);
  EXPECT_NEAR(ChiSquareQuantile(0.9, 1000), 1057.723901381614, 1e-11 * 1058);
  // Far tails: relative accuracy must survive there too.
  EXPECT_NEAR(ChiSquareQuantile(1e-10, 1), 1.5707963267948967e-20, 1e-12 * 1.57e-20);
  EXPECT_NEAR(ChiSquareQuantile(1.0 - 1e-10, 4), 52.66796303929708, 1e-11 * 52.7);
}

TEST(ChiSquareQuantileTest, MedianOfTwoDofIsTwoLogTwo) {
  // χ²(2) is exponential with mean 2, whose median is 2 ln 2.
  EXPECT_NEAR(ChiSquareQuantile(0.5, 2), 2.0 * std::log(2.0), 1e-14);
}

TEST(ChiSquareQuantileTest, TwoDofMatchesClosedForm) {
  for (double p : {1e-12, 1e-6, 0.001, 0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99, 0.999, 1 - 1e-9}) {
    const double expected = -2.0 * std::log1p(-p);
    EXPECT_NEAR(ChiSquareQuantile(p, 2), expected, 1e-12 * expected) << "p = " << p;
  }
}

TEST(ChiSquareQuantileTest, OneDofInvertsErf) {
  for (double p : {1e-8, 0.001, 0.05, 0.3, 0.5, 0.8, 0.95, 0.999}) {
    const double q = ChiSquareQuantile(p, 1);
    const double root = std::sqrt(0.5 * q);
    // Compare the smaller tail, with a relative tolerance.
    if (p < 0.5) {
      EXPECT_NEAR(std::erf(root), p, 1e-12 * p) << "p = " << p;
    } else {
      EXPECT_NEAR(std::erfc(root), 1.0 - p, 1e-12 * (1.0 - p)) << "p = " << p;
    }
  }
}

TEST(ChiSquareQuantileTest, ThreeDofInvertsClosedForm) {
  for (double p : {0.01, 0.2, 0.5, 0.9, 0.99}) {
    const double x = 0.5 * ChiSquareQuantile(p, 3);
    const double cdf = std::erf(std::sqrt(x)) - 2.0 * std::sqrt(x / kPi) * std::exp(-x);
    EXPECT_NEAR(cdf, p, 1e-13) << "p = " << p;
  }
}

TEST(ChiSquareQuantileTest, TenDofInvertsPoissonSum) {
  for (double p : {0.001, 0.05, 0.5, 0.95, 0.999}) {
    const double x = 0.5 * ChiSquareQuantile(p, 10);
    double term = 1.0, sum = 1.0;
    for (int j = 1; j < 5; ++j) {
      term *= x / j;
      sum += term;
    }
    const double upper = std::exp(-x) * sum;
    EXPECT_NEAR(upper, 1.0 - p, 1e-13) << "p = " << p;
  }
}

TEST(ChiSquareQuantileTest, LargeDofAgreesWithWilsonHilferty) {
  // (χ²/k)^{1/3} ≈ N(1 - 2/(9k), 2/(9k)); its relative error in the quantile
  // is O(1/k) at most, so 2e-3 is loose for k >= 200.
  const double p_values[] = {0.05, 0.5, 0.9, 0.975};
  const double z_values[] = {-1.6448536269514722, 0.0, 1.2815515655446004, 1.959963984540054};
  for (double k : {200.0, 1000.0, 1e4, 1e5}) {
    for (int i = 0; i < 4; ++i) {
      const double h = 2.0 / (9.0 * k);
      const double c = 1.0 - h + z_values[i] * std::sqrt(h);
      const double approximation = k * c * c * c;
      EXPECT_NEAR(ChiSquareQuantile(p_values[i], k), approximation, 2e-3 * approximation)
          << "k = " << k << " p = " << p_values[i];
    }
  }
}

TEST(ChiSquareQuantileTest, MonotoneInPAndNonIntegerDof) {
  for (double dof : {0.3, 1.0, 2.5, 7.3, 50.0}) {
    double previous = 0.0;
    for (double p = 0.01; p < 1.0; p += 0.01) {
      const double q = ChiSquareQuantile(p, dof);
      ASSERT_TRUE(std::isfinite(q));
      EXPECT_GT(q, previous) << "dof " << dof << " p " << p;
      previous = q;
    }
  }
}

TEST(ChiSquareQuantileTest, EdgesAndInvalidArguments) {
  EXPECT_EQ(ChiSquareQuantile(0.0, 3), 0.0);
  EXPECT_EQ(ChiSquareQuantile(1.0, 3), kInf);
  EXPECT_TRUE(std::isnan(ChiSquareQuantile(-0.1, 3)));
  EXPECT_TRUE(std::isnan(ChiSquareQuantile(1.1, 3)));
  EXPECT_TRUE(std::isnan(ChiSquareQuantile(0.5, 0)));
  EXPECT_TRUE(std::isnan(ChiSquareQuantile(0.5, -2)));
  EXPECT_TRUE(std::isnan(ChiSquareQuantile(kNaN, 2)));
}

// ---------------------------------------------------------------------------
// AverageNeesBounds

TEST(AverageNeesBoundsTest, TwoDimensionsFiftyRuns) {
  // 50 · average ~ χ²(100). Independent values (mpmath, 40 digits):
  // χ²_{0.025}(100) = 74.2219274749..., χ²_{0.975}(100) = 129.561197185...
  const ChiSquareBounds bounds = AverageNeesBounds(2, 50);
  EXPECT_NEAR(bounds.lower, 74.221927474923726 / 50.0, 1e-11);
  EXPECT_NEAR(bounds.upper, 129.56119718583659 / 50.0, 1e-11);
  EXPECT_NEAR(bounds.lower, 1.4844385495, 1e-9);
  EXPECT_NEAR(bounds.upper, 2.5912239437, 1e-9);
  EXPECT_DOUBLE_EQ(bounds.lower, ChiSquareQuantile(0.025, 100) / 50.0);
  EXPECT_DOUBLE_EQ(bounds.upper, ChiSquareQuantile(0.975, 100) / 50.0);
}

TEST(AverageNeesBoundsTest, ConfidenceAndInvalidArguments) {
  const ChiSquareBounds wide = AverageNeesBounds(3, 10, 0.99);
  const ChiSquareBounds narrow = AverageNeesBounds(3, 10, 0.5);
  EXPECT_LT(wide.lower, narrow.lower);
  EXPECT_GT(wide.upper, narrow.upper);
  // Single run, dim 2, 95%: χ²(2) quantiles in closed form.
  const ChiSquareBounds single = AverageNeesBounds(2, 1);
  EXPECT_NEAR(single.lower, -2.0 * std::log(0.975), 1e-13);
  EXPECT_NEAR(single.upper, -2.0 * std::log(0.025), 1e-12);
  for (const ChiSquareBounds& bad :
       {AverageNeesBounds(0, 10), AverageNeesBounds(2, 0), AverageNeesBounds(2, 10, 1.0),
        AverageNeesBounds(2, 10, 0.0)}) {
    EXPECT_TRUE(std::isnan(bad.lower));
    EXPECT_TRUE(std::isnan(bad.upper));
  }
}

}  // namespace
}  // namespace rbplan
