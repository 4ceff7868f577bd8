// Tests for core/quadrature (docs/ARCHITECTURE.md, Quadrature). Every expected value here comes
// from an independent source: closed forms of Hermite roots, the Gaussian
// moments E[z^k] = (k−1)!!, the Gauss–Hermite error identity
// Q_n[x^{2n}] = (2n−1)!! − n! (x^{2n} = He_n(x)² + a polynomial of degree
// < 2n, and Q_n[He_n²] = 0 while E[He_n²] = n!), or grids worked out by hand.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "absl/status/status.h"
#include "core/math/rng.h"
#include "core/quadrature/quadrature_rule.h"
#include "core/quadrature/rule_cache.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace rbplan {
namespace {

using ::testing::HasSubstr;

// (k − 1)!! for even k ≥ 0: E[z^k] for z ~ N(0, 1). 0 for odd k.
double GaussianMoment(int k) {
  if (k % 2 == 1) return 0.0;
  double result = 1.0;
  for (int j = k - 1; j > 1; j -= 2) result *= j;
  return result;
}

double Factorial(int n) {
  double result = 1.0;
  for (int j = 2; j <= n; ++j) result *= j;
  return result;
}

// E[Π_j z_j^{a_j}] for z ~ N(0, I).
double GaussianMoment(const std::vector<int>& exponents) {
  double result = 1.0;
  for (const int a : exponents) result *= GaussianMoment(a);
  return result;
}

struct Integral {
  double value = 0.0;
  double magnitude = 0.0;  // Σ |w f|: the scale of the rounding error
};

Integral Integrate(const QuadratureRule& rule, const std::vector<int>& exponents) {
  Integral integral;
  for (int k = 0; k < rule.size(); ++k) {
    double f = rule.weights(k);
    for (int j = 0; j < rule.dimension(); ++j) f *= std::pow(rule.points(j, k), exponents[j]);
    integral.value += f;
    integral.magnitude += std::abs(f);
  }
  return integral;
}

// Rounding tolerance for a quadrature sum: relative to the sum of magnitudes
// (Smolyak weights have both signs, so the sum can cancel).
double Tolerance(const Integral& integral) { return 1e-12 * (1.0 + integral.magnitude); }

// All exponent vectors in `dimension` coordinates with total degree ≤ max.
std::vector<std::vector<int>> MonomialsUpToDegree(int dimension, int max_degree) {
  std::vector<std::vector<int>> result;
  std::vector<int> exponents(dimension, 0);
  std::function<void(int, int)> recurse = [&](int j, int remaining) {
    if (j == dimension) {
      result.push_back(exponents);
      return;
    }
    for (int a = 0; a <= remaining; ++a) {
      exponents[j] = a;
      recurse(j + 1, remaining - a);
    }
    exponents[j] = 0;
  };
  recurse(0, max_degree);
  return result;
}

// The probabilists' Hermite polynomials He_0..He_5 from their explicit
// coefficients (not from a recurrence shared with the code under test).
double Hermite(int n, double x) {
  const double x2 = x * x;
  switch (n) {
    case 0:
      return 1.0;
    case 1:
      return x;
    case 2:
      return x2 - 1.0;
    case 3:
      return x * (x2 - 3.0);
    case 4:
      return x2 * x2 - 6.0 * x2 + 3.0;
    case 5:
      return x * (x2 * x2 - 10.0 * x2 + 15.0);
  }
  ADD_FAILURE() << "no explicit He_" << n;
  return 0.0;
}

// w_i = n! / (n² He_{n−1}(x_i)²): the Christoffel weights of the
// probabilists' Gauss–Hermite rule.
double HermiteWeight(int n, double x) {
  const double he = Hermite(n - 1, x);
  return Factorial(n) / (n * n * he * he);
}

// Closed-form roots of He_n, ascending.
std::vector<double> HermiteRoots(int n) {
  const double s3 = std::sqrt(3.0), s6 = std::sqrt(6.0), s10 = std::sqrt(10.0);
  switch (n) {
    case 2:
      return {-1.0, 1.0};
    case 3:
      return {-s3, 0.0, s3};
    case 4:
      return {-std::sqrt(3.0 + s6), -std::sqrt(3.0 - s6), std::sqrt(3.0 - s6), std::sqrt(3.0 + s6)};
    case 5:
      return {-std::sqrt(5.0 + s10), -std::sqrt(5.0 - s10), 0.0, std::sqrt(5.0 - s10),
              std::sqrt(5.0 + s10)};
  }
  ADD_FAILURE() << "no closed-form roots for n = " << n;
  return {};
}

// ---------------------------------------------------------------- Gauss–Hermite

TEST(GaussHermiteRuleTest, OnePointIsTheMean) {
  const QuadratureRule rule = GaussHermiteRule(1);
  ASSERT_EQ(rule.dimension(), 1);
  ASSERT_EQ(rule.size(), 1);
  EXPECT_EQ(rule.points(0, 0), 0.0);
  EXPECT_EQ(rule.weights(0), 1.0);
}

class GaussHermiteClosedFormTest : public ::testing::TestWithParam<int> {};

TEST_P(GaussHermiteClosedFormTest, NodesAreHermiteRootsAndWeightsChristoffelNumbers) {
  const int n = GetParam();
  const QuadratureRule rule = GaussHermiteRule(n);
  const std::vector<double> roots = HermiteRoots(n);
  ASSERT_EQ(rule.dimension(), 1);
  ASSERT_EQ(rule.size(), n);
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(rule.points(0, i), roots[i], 1e-14) << "node " << i;
    EXPECT_NEAR(Hermite(n, rule.points(0, i)), 0.0, 1e-13) << "node " << i;
    EXPECT_NEAR(rule.weights(i), HermiteWeight(n, roots[i]), 1e-14) << "weight " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(SmallRules, GaussHermiteClosedFormTest, ::testing::Values(2, 3, 4, 5));

TEST(GaussHermiteRuleTest, ExplicitWeights) {
  const double s6 = std::sqrt(6.0);
  {
    const QuadratureRule rule = GaussHermiteRule(2);
    EXPECT_NEAR(rule.weights(0), 0.5, 1e-15);
    EXPECT_NEAR(rule.weights(1), 0.5, 1e-15);
  }
  {
    // docs/ARCHITECTURE.md, Quadrature: nodes 0, ±√3, weights 2/3, 1/6.
    const QuadratureRule rule = GaussHermiteRule(3);
    EXPECT_EQ(rule.points(0, 1), 0.0);  // exactly: Smolyak merging relies on it
    EXPECT_NEAR(rule.points(0, 2), std::sqrt(3.0), 1e-15);
    EXPECT_NEAR(rule.weights(0), 1.0 / 6.0, 1e-15);
    EXPECT_NEAR(rule.weights(1), 2.0 / 3.0, 1e-15);
    EXPECT_NEAR(rule.weights(2), 1.0 / 6.0, 1e-15);
  }
  {
    // He_4: the outer nodes ±sqrt(3 + √6) carry 1/(4(3 + √6)) = (3 − √6)/12,
    // the inner ones ±sqrt(3 − √6) carry (3 + √6)/12.
    const QuadratureRule rule = GaussHermiteRule(4);
    EXPECT_NEAR(rule.weights(0), (3.0 - s6) / 12.0, 1e-15);
    EXPECT_NEAR(rule.weights(1), (3.0 + s6) / 12.0, 1e-15);
    EXPECT_NEAR(rule.weights(2), (3.0 + s6) / 12.0, 1e-15);
    EXPECT_NEAR(rule.weights(3), (3.0 - s6) / 12.0, 1e-15);
  }
  {
    // He_5: 120/(25 He_4(0)²) = 8/15 at 0; at x² = 5 ∓ √10, He_4 = 8 ∓ 4√10,
    // so the weight is 120/(25 (8 ∓ 4√10)²) = 3/(10 (2 ∓ √10)²).
    const double s10 = std::sqrt(10.0);
    const QuadratureRule rule = GaussHermiteRule(5);
    EXPECT_NEAR(rule.weights(2), 8.0 / 15.0, 1e-15);
    EXPECT_NEAR(rule.weights(1), 3.0 / (10.0 * (2.0 - s10) * (2.0 - s10)), 1e-15);
    EXPECT_NEAR(rule.weights(0), 3.0 / (10.0 * (2.0 + s10) * (2.0 + s10)), 1e-15);
  }
}

TEST(GaussHermiteRuleTest, NodesAscendingSymmetricWeightsPositiveSumToOne) {
  for (int n = 1; n <= 40; ++n) {
    SCOPED_TRACE(n);
    const QuadratureRule rule = GaussHermiteRule(n);
    ASSERT_EQ(rule.size(), n);
    EXPECT_NEAR(rule.weights.sum(), 1.0, 1e-14);
    for (int i = 0; i < n; ++i) {
      EXPECT_GT(rule.weights(i), 0.0);
      EXPECT_EQ(rule.points(0, i), -rule.points(0, n - 1 - i));
      EXPECT_EQ(rule.weights(i), rule.weights(n - 1 - i));
      if (i > 0) {
        EXPECT_LT(rule.points(0, i - 1), rule.points(0, i));
      }
    }
  }
}

TEST(GaussHermiteRuleTest, ExactUpToDegreeTwoNMinusOne) {
  for (int n = 1; n <= 40; ++n) {
    SCOPED_TRACE(n);
    const QuadratureRule rule = GaussHermiteRule(n);
    for (int k = 0; k <= 2 * n - 1; ++k) {
      const Integral integral = Integrate(rule, {k});
      if (k % 2 == 0) {
        EXPECT_NEAR(integral.value / GaussianMoment(k), 1.0, 1e-13) << "E[x^" << k << "]";
      } else {
        EXPECT_NEAR(integral.value, 0.0, Tolerance(integral)) << "E[x^" << k << "]";
      }
    }
  }
}

TEST(GaussHermiteRuleTest, DegreeTwoNHasTheKnownError) {
  // Q_n[x^{2n}] = (2n−1)!! − n!, so the rule is not exact at degree 2n.
  for (int n = 1; n <= 20; ++n) {
    SCOPED_TRACE(n);
    const double truth = GaussianMoment(2 * n);
    const double value = Integrate(GaussHermiteRule(n), {2 * n}).value;
    EXPECT_NEAR(value, truth - Factorial(n), 1e-12 * truth);
    EXPECT_GT(std::abs(value - truth), 1e-3 * Factorial(n));
  }
}

// ------------------------------------------------------------------ tensor rule

TEST(TensorGaussHermiteRuleTest, IsTheProductOfOneDimensionalRules) {
  const QuadratureRule line = GaussHermiteRule(3);
  const QuadratureRule rule = TensorGaussHermiteRule(2, 3);
  ASSERT_EQ(rule.dimension(), 2);
  ASSERT_EQ(rule.size(), 9);
  // Every pair of 1-D nodes occurs once with the product weight.
  std::set<std::pair<int, int>> seen;
  for (int k = 0; k < rule.size(); ++k) {
    int a = -1, b = -1;
    for (int i = 0; i < 3; ++i) {
      if (rule.points(0, k) == line.points(0, i)) a = i;
      if (rule.points(1, k) == line.points(0, i)) b = i;
    }
    ASSERT_GE(a, 0);
    ASSERT_GE(b, 0);
    EXPECT_TRUE(seen.insert({a, b}).second);
    EXPECT_DOUBLE_EQ(rule.weights(k), line.weights(a) * line.weights(b));
  }
}

TEST(TensorGaussHermiteRuleTest, SizeAndExactnessPerCoordinate) {
  for (const auto& [d, n] : std::vector<std::pair<int, int>>{
           {1, 4}, {2, 1}, {2, 2}, {2, 3}, {2, 5}, {3, 2}, {3, 3}, {4, 2}}) {
    SCOPED_TRACE(testing::Message() << "d = " << d << ", n = " << n);
    const QuadratureRule rule = TensorGaussHermiteRule(d, n);
    ASSERT_EQ(rule.dimension(), d);
    ASSERT_EQ(rule.size(), static_cast<int>(std::lround(std::pow(n, d))));
    EXPECT_NEAR(rule.weights.sum(), 1.0, 1e-14);
    // Every monomial with each exponent ≤ 2n − 1 (total degree up to
    // d(2n − 1), well past what a Smolyak grid of the same cost reaches).
    std::vector<int> exponents(d, 0);
    while (true) {
      const Integral integral = Integrate(rule, exponents);
      EXPECT_NEAR(integral.value, GaussianMoment(exponents), Tolerance(integral))
          << "exponents " << testing::PrintToString(exponents);
      int j = 0;
      while (j < d && ++exponents[j] > 2 * n - 1) exponents[j++] = 0;
      if (j == d) break;
    }
    // And not exponent 2n in one coordinate.
    std::vector<int> too_high(d, 0);
    too_high[d - 1] = 2 * n;
    EXPECT_NEAR(Integrate(rule, too_high).value, GaussianMoment(2 * n) - Factorial(n), 1e-9);
  }
}

// --------------------------------------------------------------------- Smolyak

TEST(SmolyakRuleTest, UniquePointCounts) {
  // docs/ARCHITECTURE.md, Quadrature.
  const std::vector<int> d2 = {1, 5, 13, 29, 53};
  const std::vector<int> d3 = {1, 7, 25, 69, 165};
  for (int q = 1; q <= 5; ++q) {
    EXPECT_EQ(SmolyakRule(2, q).size(), d2[q - 1]) << "d = 2, q = " << q;
    EXPECT_EQ(SmolyakRule(3, q).size(), d3[q - 1]) << "d = 3, q = " << q;
  }
}

TEST(SmolyakRuleTest, LevelOneIsTheMean) {
  for (int d = 1; d <= 6; ++d) {
    const QuadratureRule rule = SmolyakRule(d, 1);
    ASSERT_EQ(rule.size(), 1);
    EXPECT_TRUE(rule.points.isZero(0.0));
    EXPECT_EQ(rule.weights(0), 1.0);
  }
}

TEST(SmolyakRuleTest, OneDimensionIsGaussHermite) {
  for (int q = 1; q <= 8; ++q) {
    const QuadratureRule smolyak = SmolyakRule(1, q);
    const QuadratureRule line = GaussHermiteRule(q);
    ASSERT_EQ(smolyak.size(), q);
    for (int i = 0; i < q; ++i) {
      EXPECT_NEAR(smolyak.points(0, i), line.points(0, i), 1e-15);
      EXPECT_NEAR(smolyak.weights(i), line.weights(i), 1e-15);
    }
  }
}

// Looks a point up in a rule; −1 if absent.
int FindPoint(const QuadratureRule& rule, const Eigen::VectorXd& point) {
  for (int k = 0; k < rule.size(); ++k) {
    if ((rule.points.col(k) - point).norm() < 1e-12) return k;
  }
  return -1;
}

TEST(SmolyakRuleTest, TwoDimensionsLevelTwoGrid) {
  // docs/ARCHITECTURE.md, Quadrature: (±1, 0), (0, ±1) with weight 1/2 and the origin
  // with −1.
  const QuadratureRule rule = SmolyakRule(2, 2);
  ASSERT_EQ(rule.size(), 5);
  const std::vector<std::pair<Eigen::Vector2d, double>> expected = {{Eigen::Vector2d(0, 0), -1.0},
                                                                    {Eigen::Vector2d(1, 0), 0.5},
                                                                    {Eigen::Vector2d(-1, 0), 0.5},
                                                                    {Eigen::Vector2d(0, 1), 0.5},
                                                                    {Eigen::Vector2d(0, -1), 0.5}};
  for (const auto& [point, weight] : expected) {
    const int k = FindPoint(rule, point);
    ASSERT_GE(k, 0) << point.transpose();
    EXPECT_NEAR(rule.weights(k), weight, 1e-15) << point.transpose();
  }
}

TEST(SmolyakRuleTest, TwoDimensionsLevelThreeGrid) {
  // By hand: terms +Q1⊗Q3, +Q2⊗Q2, +Q3⊗Q1, −Q1⊗Q2, −Q2⊗Q1. The origin gets
  // 2/3 + 2/3; (0, ±√3) and (±√3, 0) get 1/6; (0, ±1) and (±1, 0) get −1/2;
  // (±1, ±1) get 1/4.
  const double r3 = std::sqrt(3.0);
  const QuadratureRule rule = SmolyakRule(2, 3);
  ASSERT_EQ(rule.size(), 13);
  std::vector<std::pair<Eigen::Vector2d, double>> expected = {{Eigen::Vector2d(0, 0), 4.0 / 3.0}};
  for (const double s : {-1.0, 1.0}) {
    expected.push_back({Eigen::Vector2d(s * r3, 0), 1.0 / 6.0});
    expected.push_back({Eigen::Vector2d(0, s * r3), 1.0 / 6.0});
    expected.push_back({Eigen::Vector2d(s, 0), -0.5});
    expected.push_back({Eigen::Vector2d(0, s), -0.5});
    for (const double t : {-1.0, 1.0}) expected.push_back({Eigen::Vector2d(s, t), 0.25});
  }
  for (const auto& [point, weight] : expected) {
    const int k = FindPoint(rule, point);
    ASSERT_GE(k, 0) << point.transpose();
    EXPECT_NEAR(rule.weights(k), weight, 1e-15) << point.transpose();
  }
}

TEST(SmolyakRuleTest, ThreeDimensionsLevelTwoGrid) {
  // Terms +Q2⊗Q1⊗Q1 (three ways) and −C(2, 1) Q1⊗Q1⊗Q1: ±e_j with 1/2, the
  // origin with −2.
  const QuadratureRule rule = SmolyakRule(3, 2);
  ASSERT_EQ(rule.size(), 7);
  EXPECT_NEAR(rule.weights(FindPoint(rule, Eigen::Vector3d::Zero())), -2.0, 1e-15);
  for (int j = 0; j < 3; ++j) {
    for (const double s : {-1.0, 1.0}) {
      const Eigen::Vector3d point = s * Eigen::Vector3d::Unit(j);
      const int k = FindPoint(rule, point);
      ASSERT_GE(k, 0) << point.transpose();
      EXPECT_NEAR(rule.weights(k), 0.5, 1e-15);
    }
  }
}

TEST(SmolyakRuleTest, PointsAreUniqueZerosExactAndNoWeightVanishes) {
  for (int d = 1; d <= 3; ++d) {
    for (int q = 1; q <= 8; ++q) {
      SCOPED_TRACE(testing::Message() << "d = " << d << ", q = " << q);
      const QuadratureRule rule = SmolyakRule(d, q);
      for (int k = 0; k < rule.size(); ++k) {
        EXPECT_GT(std::abs(rule.weights(k)), 1e-8) << "point " << k;
        for (int j = 0; j < d; ++j) {
          const double x = rule.points(j, k);
          EXPECT_TRUE(x == 0.0 || std::abs(x) > 1e-3) << "coordinate " << x;
        }
        for (int l = 0; l < k; ++l) {
          EXPECT_GT((rule.points.col(k) - rule.points.col(l)).norm(), 1e-3)
              << "points " << l << " and " << k;
        }
      }
    }
  }
}

TEST(SmolyakRuleTest, WeightsSumToOne) {
  for (int d = 1; d <= 6; ++d) {
    for (int q = 1; q <= 5; ++q) {
      EXPECT_NEAR(SmolyakRule(d, q).weights.sum(), 1.0, 1e-12) << "d = " << d << ", q = " << q;
    }
  }
}

TEST(SmolyakRuleTest, ExactForTotalDegreeUpToTwoQMinusOne) {
  for (const auto& [d, max_level] :
       std::vector<std::pair<int, int>>{{2, 6}, {3, 5}, {4, 4}, {5, 3}}) {
    for (int q = 1; q <= max_level; ++q) {
      SCOPED_TRACE(testing::Message() << "d = " << d << ", q = " << q);
      const QuadratureRule rule = SmolyakRule(d, q);
      for (const std::vector<int>& exponents : MonomialsUpToDegree(d, 2 * q - 1)) {
        const Integral integral = Integrate(rule, exponents);
        EXPECT_NEAR(integral.value, GaussianMoment(exponents), Tolerance(integral))
            << "exponents " << testing::PrintToString(exponents);
      }
    }
  }
}

TEST(SmolyakRuleTest, NotExactAtDegreeTwoQ) {
  // A function of one coordinate sees only the q-point rule (the Smolyak sum
  // telescopes), so E[x_j^{2q}] comes out as (2q−1)!! − q!.
  for (int d = 2; d <= 4; ++d) {
    for (int q = 1; q <= 5; ++q) {
      SCOPED_TRACE(testing::Message() << "d = " << d << ", q = " << q);
      const QuadratureRule rule = SmolyakRule(d, q);
      for (int j = 0; j < d; ++j) {
        std::vector<int> exponents(d, 0);
        exponents[j] = 2 * q;
        const Integral integral = Integrate(rule, exponents);
        EXPECT_NEAR(integral.value, GaussianMoment(2 * q) - Factorial(q), Tolerance(integral));
      }
    }
  }
  std::vector<int> x4 = {4, 0};
  std::vector<int> x6 = {6, 0};
  EXPECT_NEAR(Integrate(SmolyakRule(2, 2), x4).value, 1.0, 1e-13);  // truth 3
  EXPECT_NEAR(Integrate(SmolyakRule(2, 3), x6).value, 9.0, 1e-12);  // truth 15
}

// -------------------------------------------------------------------- cubature

TEST(CubatureRuleTest, ExactToDegreeThreeWithPositiveWeights) {
  for (int d = 1; d <= 12; ++d) {
    SCOPED_TRACE(testing::Message() << "d = " << d);
    const QuadratureRule rule = CubatureRule(d);
    ASSERT_EQ(rule.dimension(), d);
    ASSERT_EQ(rule.size(), 2 * d);
    EXPECT_GT(rule.weights.minCoeff(), 0.0);
    EXPECT_NEAR(rule.weights.sum(), 1.0, 1e-15);
    for (const std::vector<int>& exponents : MonomialsUpToDegree(d, 3)) {
      const Integral integral = Integrate(rule, exponents);
      EXPECT_NEAR(integral.value, GaussianMoment(exponents), Tolerance(integral))
          << "exponents " << testing::PrintToString(exponents);
    }
  }
}

TEST(CubatureRuleTest, DegreeFourHasTheKnownError) {
  // Every point lies on an axis at radius √d: E[z_1^4] comes out as d (truth
  // 3), and E[z_1^2 z_2^2] as 0 (truth 1).
  for (int d = 2; d <= 6; ++d) {
    SCOPED_TRACE(testing::Message() << "d = " << d);
    const QuadratureRule rule = CubatureRule(d);
    std::vector<int> fourth(d, 0);
    fourth[0] = 4;
    EXPECT_NEAR(Integrate(rule, fourth).value, static_cast<double>(d), 1e-12);
    std::vector<int> mixed(d, 0);
    mixed[0] = 2;
    mixed[1] = 2;
    EXPECT_NEAR(Integrate(rule, mixed).value, 0.0, 1e-12);
  }
}

TEST(CubatureRuleTest, IndicatorIntegratesToAProbabilityWhereAGridDoesNot) {
  // P(|z| < r) by a positive-weight rule is in [0, 1] (up to the rounding of
  // the weights' sum); a Smolyak grid's origin has a negative weight (d = 2,
  // q = 2: −1), so a region holding only the origin gets a probability < 0.
  const auto probability = [](const QuadratureRule& rule, double r) {
    double p = 0.0;
    for (int k = 0; k < rule.size(); ++k) p += rule.weights(k) * (rule.points.col(k).norm() < r);
    return p;
  };
  EXPECT_NEAR(probability(SmolyakRule(2, 2), 0.5), -1.0, 1e-12);
  for (int d = 2; d <= 12; d += 2) {
    const QuadratureRule rule = CubatureRule(d);
    for (const double r : {0.5, 1.0, 2.0, 4.0}) {
      SCOPED_TRACE(testing::Message() << "d = " << d << ", r = " << r);
      const double p = probability(rule, r);
      EXPECT_GE(p, 0.0);
      EXPECT_LE(p, 1.0 + 1e-12);
      // Every point is at radius √d: all inside or all outside.
      EXPECT_NEAR(p, r > std::sqrt(static_cast<double>(d)) ? 1.0 : 0.0, 1e-12);
    }
  }
}

TEST(AutoQuadratureTest, TensorUpToEightyOnePointsThenCubature) {
  // Gauss–Hermite 3 while 3^d ≤ 81 (d ≤ 4), 2 while 2^d ≤ 81 (d ≤ 6).
  for (int d = 1; d <= 12; ++d) {
    SCOPED_TRACE(testing::Message() << "d = " << d);
    const QuadratureSpec three = ResolveAutoQuadrature(d, {QuadratureKind::kAuto, 3});
    EXPECT_EQ(three.kind, d <= 4 ? QuadratureKind::kGaussHermite : QuadratureKind::kCubature);
    const QuadratureSpec two = ResolveAutoQuadrature(d, {QuadratureKind::kAuto, 2});
    EXPECT_EQ(two.kind, d <= 6 ? QuadratureKind::kGaussHermite : QuadratureKind::kCubature);
    auto built = BuildQuadratureRule(d, {QuadratureKind::kAuto, 3});
    ASSERT_TRUE(built.ok()) << built.status();
    const QuadratureRule expected = d <= 4 ? TensorGaussHermiteRule(d, 3) : CubatureRule(d);
    // Bit for bit the rule it resolves to (the built-in models' d = 2).
    EXPECT_EQ(built->points, expected.points);
    EXPECT_EQ(built->weights, expected.weights);
  }
  // Other kinds pass through unchanged.
  const QuadratureSpec smolyak = ResolveAutoQuadrature(9, {QuadratureKind::kSmolyak, 3});
  EXPECT_EQ(smolyak.kind, QuadratureKind::kSmolyak);
  EXPECT_EQ(smolyak.order, 3);
}

TEST(AutoQuadratureTest, CacheKeysTheResolvedRule) {
  QuadratureRuleCache cache;
  auto auto_rule = cache.Get(2, {QuadratureKind::kAuto, 3});
  auto tensor_rule = cache.Get(2, {QuadratureKind::kGaussHermite, 3});
  ASSERT_TRUE(auto_rule.ok() && tensor_rule.ok());
  EXPECT_EQ(auto_rule->get(), tensor_rule->get());
  auto auto_high = cache.Get(8, {QuadratureKind::kAuto, 3});
  auto cubature = cache.Get(8, {QuadratureKind::kCubature, 1});
  ASSERT_TRUE(auto_high.ok() && cubature.ok());
  EXPECT_EQ(auto_high->get(), cubature->get());
  EXPECT_EQ((*cubature)->size(), 16);
  EXPECT_EQ(cache.size(), 2u);
}

// --------------------------------------------------------------------- mapping

TEST(QuadratureMappingTest, QuadraticFormThroughCholeskyFactor) {
  // E[xᵀΨx] = μᵀΨμ + tr(ΨΣ) for x ~ N(μ, Σ); x_k = μ + L z_k (docs/ARCHITECTURE.md,
  // Quadrature).
  Eigen::Vector3d mu(1.5, -2.0, 0.25);
  Eigen::Matrix3d a;
  a << 1.0, 0.3, -0.2, 0.0, 0.8, 0.5, 0.4, -0.1, 1.2;
  const Eigen::Matrix3d sigma = a * a.transpose() + 0.1 * Eigen::Matrix3d::Identity();
  Eigen::Matrix3d psi;  // not symmetric: the identity holds regardless
  psi << 2.0, 0.5, 0.0, -0.3, 1.0, 0.7, 0.1, 0.2, 0.5;
  const Eigen::Matrix3d l = sigma.llt().matrixL();

  const QuadratureRule rule = SmolyakRule(3, 2);
  double value = 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (int k = 0; k < rule.size(); ++k) {
    const Eigen::Vector3d x = mu + l * rule.points.col(k);
    value += rule.weights(k) * x.dot(psi * x);
    mean += rule.weights(k) * x;
  }
  for (int k = 0; k < rule.size(); ++k) {
    const Eigen::Vector3d x = mu + l * rule.points.col(k);
    covariance += rule.weights(k) * (x - mean) * (x - mean).transpose();
  }
  const double truth = mu.dot(psi * mu) + (psi * sigma).trace();
  EXPECT_NEAR(value, truth, 1e-12);
  EXPECT_LT((mean - mu).norm(), 1e-14);
  EXPECT_LT((covariance - sigma).norm(), 1e-13);
}

// ----------------------------------------------------------------- Monte Carlo

TEST(MonteCarloRuleTest, DeterministicForASeed) {
  Rng first(42), second(42), other(43);
  const QuadratureRule a = MonteCarloRule(3, 100, first);
  const QuadratureRule b = MonteCarloRule(3, 100, second);
  const QuadratureRule c = MonteCarloRule(3, 100, other);
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.weights, b.weights);
  EXPECT_NE(a.points, c.points);
  // A second draw from the same generator is fresh.
  EXPECT_NE(MonteCarloRule(3, 100, first).points, a.points);
}

TEST(MonteCarloRuleTest, DrawsColumnByColumn) {
  Rng rng(7), reference(7);
  const QuadratureRule rule = MonteCarloRule(2, 3, rng);
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < 2; ++j) EXPECT_EQ(rule.points(j, k), reference.Normal());
  }
}

TEST(MonteCarloRuleTest, WeightsAndMoments) {
  constexpr int kSamples = 200000;
  Rng rng(2024);
  const QuadratureRule rule = MonteCarloRule(2, kSamples, rng);
  ASSERT_EQ(rule.dimension(), 2);
  ASSERT_EQ(rule.size(), kSamples);
  EXPECT_TRUE((rule.weights.array() == 1.0 / kSamples).all());
  EXPECT_NEAR(rule.weights.sum(), 1.0, 1e-9);
  // Five standard errors: mean sd 1/√n, variance sd √(2/n), covariance 1/√n.
  const double se = 1.0 / std::sqrt(static_cast<double>(kSamples));
  const Eigen::Vector2d mean = rule.points * rule.weights;
  const Eigen::Matrix2d second = rule.points * rule.weights.asDiagonal() * rule.points.transpose();
  EXPECT_LT(mean.cwiseAbs().maxCoeff(), 5.0 * se);
  EXPECT_NEAR(second(0, 0), 1.0, 5.0 * std::sqrt(2.0) * se);
  EXPECT_NEAR(second(1, 1), 1.0, 5.0 * std::sqrt(2.0) * se);
  EXPECT_NEAR(second(0, 1), 0.0, 5.0 * se);
}

// --------------------------------------------------------------- mean & build

TEST(MeanRuleTest, SinglePointAtZero) {
  const QuadratureRule rule = MeanRule(4);
  ASSERT_EQ(rule.dimension(), 4);
  ASSERT_EQ(rule.size(), 1);
  EXPECT_TRUE(rule.points.isZero(0.0));
  EXPECT_EQ(rule.weights(0), 1.0);
}

TEST(BuildQuadratureRuleTest, BuildsEachDeterministicKind) {
  {
    auto rule = BuildQuadratureRule(3, {QuadratureKind::kMean, 7});
    ASSERT_TRUE(rule.ok()) << rule.status();
    EXPECT_EQ(rule->size(), 1);
    EXPECT_EQ(rule->dimension(), 3);
  }
  {
    auto rule = BuildQuadratureRule(2, {QuadratureKind::kGaussHermite, 3});
    ASSERT_TRUE(rule.ok()) << rule.status();
    EXPECT_EQ(rule->points, TensorGaussHermiteRule(2, 3).points);
  }
  {
    auto rule = BuildQuadratureRule(3, {QuadratureKind::kSmolyak, 4});
    ASSERT_TRUE(rule.ok()) << rule.status();
    EXPECT_EQ(rule->size(), 69);
  }
  {
    auto rule = BuildQuadratureRule(2, {QuadratureKind::kSmolyak, 12});  // the cap
    ASSERT_TRUE(rule.ok()) << rule.status();
    EXPECT_NEAR(rule->weights.sum(), 1.0, 1e-10);
  }
}

TEST(BuildQuadratureRuleTest, RejectsMonteCarloBadDimensionAndHugeRules) {
  const auto expect_invalid = [](int d, QuadratureSpec spec, const std::string& fragment) {
    auto rule = BuildQuadratureRule(d, spec);
    ASSERT_FALSE(rule.ok()) << spec.ToString() << " in dimension " << d;
    EXPECT_EQ(rule.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(std::string(rule.status().message()), HasSubstr(fragment));
  };
  expect_invalid(2, {QuadratureKind::kMonteCarlo, 100}, "drawn per use");
  expect_invalid(0, {QuadratureKind::kSmolyak, 2}, "dimension");
  expect_invalid(17, {QuadratureKind::kSmolyak, 2}, "dimension");
  expect_invalid(-1, {QuadratureKind::kMean, 1}, "dimension");
  expect_invalid(2, {QuadratureKind::kGaussHermite, 0}, "Gauss-Hermite");
  expect_invalid(2, {QuadratureKind::kSmolyak, 13}, "Smolyak level");
  expect_invalid(4, {QuadratureKind::kGaussHermite, 40}, "limit");  // 2.56e6 points
  expect_invalid(16, {QuadratureKind::kSmolyak, 12}, "limit");
}

// -------------------------------------------------------------------- specs

TEST(QuadratureSpecTest, ValidateRanges) {
  EXPECT_TRUE(QuadratureSpec{}.Validate().ok());  // smolyak(3)
  struct Case {
    QuadratureKind kind;
    int max;
    const char* field;
  };
  for (const Case& c : {Case{QuadratureKind::kMonteCarlo, 1000000, "Monte Carlo samples"},
                        Case{QuadratureKind::kGaussHermite, 40, "Gauss-Hermite points"},
                        Case{QuadratureKind::kSmolyak, 12, "Smolyak level"},
                        Case{QuadratureKind::kAuto, 40, "auto: Gauss-Hermite points"}}) {
    SCOPED_TRACE(c.field);
    EXPECT_TRUE((QuadratureSpec{c.kind, 1}.Validate().ok()));
    EXPECT_TRUE((QuadratureSpec{c.kind, c.max}.Validate().ok()));
    for (const int bad : {0, -3, c.max + 1}) {
      const absl::Status status = QuadratureSpec{c.kind, bad}.Validate();
      EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << bad;
      EXPECT_THAT(std::string(status.message()), HasSubstr(c.field));
      EXPECT_THAT(std::string(status.message()), HasSubstr(std::to_string(bad)));
    }
  }
  // The mean and the cubature ignore their order.
  EXPECT_TRUE((QuadratureSpec{QuadratureKind::kMean, -5}.Validate().ok()));
  EXPECT_TRUE((QuadratureSpec{QuadratureKind::kCubature, -5}.Validate().ok()));
  const absl::Status bad_kind = QuadratureSpec{static_cast<QuadratureKind>(99), 1}.Validate();
  EXPECT_EQ(bad_kind.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(bad_kind.message()), HasSubstr("kind"));
}

TEST(QuadratureSpecTest, ToString) {
  EXPECT_EQ((QuadratureSpec{QuadratureKind::kMean, 3}.ToString()), "mean");
  EXPECT_EQ((QuadratureSpec{QuadratureKind::kMonteCarlo, 500}.ToString()), "monte-carlo(500)");
  EXPECT_EQ((QuadratureSpec{QuadratureKind::kGaussHermite, 3}.ToString()), "gauss-hermite(3)");
  EXPECT_EQ((QuadratureSpec{QuadratureKind::kSmolyak, 3}.ToString()), "smolyak(3)");
  EXPECT_EQ((QuadratureSpec{QuadratureKind::kCubature, 7}.ToString()), "cubature");
  EXPECT_EQ((QuadratureSpec{QuadratureKind::kAuto, 3}.ToString()), "auto(3)");
}

TEST(ParseQuadratureSpecTest, ShortAndLongForms) {
  struct Case {
    const char* text;
    QuadratureKind kind;
    int order;
  };
  for (const Case& c :
       {Case{"mean", QuadratureKind::kMean, 1}, Case{"mc:250", QuadratureKind::kMonteCarlo, 250},
        Case{"gh:3", QuadratureKind::kGaussHermite, 3},
        Case{"smolyak:4", QuadratureKind::kSmolyak, 4},
        Case{"monte-carlo(250)", QuadratureKind::kMonteCarlo, 250},
        Case{"gauss-hermite(5)", QuadratureKind::kGaussHermite, 5},
        Case{"smolyak(2)", QuadratureKind::kSmolyak, 2},
        Case{"gauss-hermite:5", QuadratureKind::kGaussHermite, 5},
        Case{"gh(5)", QuadratureKind::kGaussHermite, 5},
        Case{"  Smolyak:3 ", QuadratureKind::kSmolyak, 3}, Case{"MEAN", QuadratureKind::kMean, 1},
        Case{"smolyak:12", QuadratureKind::kSmolyak, 12},
        Case{"mc:1000000", QuadratureKind::kMonteCarlo, 1000000},
        Case{"cubature", QuadratureKind::kCubature, 1}, Case{"auto:3", QuadratureKind::kAuto, 3},
        Case{"auto(2)", QuadratureKind::kAuto, 2}, Case{" AUTO:40", QuadratureKind::kAuto, 40}}) {
    SCOPED_TRACE(c.text);
    auto spec = ParseQuadratureSpec(c.text);
    ASSERT_TRUE(spec.ok()) << spec.status();
    EXPECT_EQ(spec->kind, c.kind);
    if (c.kind != QuadratureKind::kMean && c.kind != QuadratureKind::kCubature) {
      EXPECT_EQ(spec->order, c.order);
    }
  }
}

TEST(ParseQuadratureSpecTest, RoundTripsToString) {
  std::vector<QuadratureSpec> specs = {{QuadratureKind::kMean, 1}, {QuadratureKind::kCubature, 1}};
  for (const int order : {1, 2, 3, 7, 12}) {
    specs.push_back({QuadratureKind::kAuto, order});
    specs.push_back({QuadratureKind::kSmolyak, order});
    specs.push_back({QuadratureKind::kGaussHermite, order});
    specs.push_back({QuadratureKind::kMonteCarlo, order * 1000});
  }
  for (const QuadratureSpec& spec : specs) {
    auto parsed = ParseQuadratureSpec(spec.ToString());
    ASSERT_TRUE(parsed.ok()) << spec.ToString() << ": " << parsed.status();
    EXPECT_EQ(parsed->kind, spec.kind);
    EXPECT_EQ(parsed->ToString(), spec.ToString());
    EXPECT_TRUE(parsed->Validate().ok());
    if (spec.kind != QuadratureKind::kMean && spec.kind != QuadratureKind::kCubature) {
      EXPECT_EQ(parsed->order, spec.order);
    }
  }
}

TEST(ParseQuadratureSpecTest, Errors) {
  for (const char* text : {"",
                           " ",
                           "foo",
                           "gh",
                           "gh:",
                           "gh:abc",
                           "gh:-3",
                           "gh:+3",
                           "gh: 3",
                           "gh:3.5",
                           "gh:0",
                           "gh:41",
                           "smolyak:13",
                           "smolyak:0",
                           "mc:1000001",
                           "mc:99999999999",
                           "mean:3",
                           "mean(2)",
                           "cubature:3",
                           "cubature(2)",
                           "auto",
                           "auto:0",
                           "auto:41",
                           "gh(3",
                           "gh3)",
                           "gauss-hermite()",
                           "sparse:3",
                           "smolyak:3:4",
                           ":3"}) {
    SCOPED_TRACE(text);
    auto spec = ParseQuadratureSpec(text);
    ASSERT_FALSE(spec.ok());
    EXPECT_EQ(spec.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(std::string(spec.status().message()), HasSubstr("quadrature spec"));
  }
  // The reason names the field.
  EXPECT_THAT(std::string(ParseQuadratureSpec("gh:41").status().message()),
              HasSubstr("Gauss-Hermite points"));
  EXPECT_THAT(std::string(ParseQuadratureSpec("sparse:3").status().message()),
              HasSubstr("unknown quadrature kind"));
}

// ----------------------------------------------------------------------- cache

TEST(QuadratureRuleCacheTest, SameKeySameRuleDifferentKeyDifferentRule) {
  QuadratureRuleCache cache;
  EXPECT_EQ(cache.size(), 0u);
  auto a = cache.Get(2, {QuadratureKind::kSmolyak, 3});
  auto b = cache.Get(2, {QuadratureKind::kSmolyak, 3});
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(a->get(), b->get());
  EXPECT_EQ(cache.size(), 1u);
  EXPECT_EQ((*a)->size(), 13);

  auto other_level = cache.Get(2, {QuadratureKind::kSmolyak, 4});
  auto other_dimension = cache.Get(3, {QuadratureKind::kSmolyak, 3});
  auto other_kind = cache.Get(2, {QuadratureKind::kGaussHermite, 3});
  ASSERT_TRUE(other_level.ok() && other_dimension.ok() && other_kind.ok());
  EXPECT_NE(other_level->get(), a->get());
  EXPECT_NE(other_dimension->get(), a->get());
  EXPECT_NE(other_kind->get(), a->get());
  EXPECT_EQ((*other_kind)->size(), 9);
  EXPECT_EQ(cache.size(), 4u);

  // The mean ignores its order: one entry.
  auto mean1 = cache.Get(2, {QuadratureKind::kMean, 1});
  auto mean5 = cache.Get(2, {QuadratureKind::kMean, 5});
  ASSERT_TRUE(mean1.ok() && mean5.ok());
  EXPECT_EQ(mean1->get(), mean5->get());
  EXPECT_EQ(cache.size(), 5u);
}

TEST(QuadratureRuleCacheTest, CachedRuleMatchesAFreshBuild) {
  QuadratureRuleCache cache;
  auto cached = cache.Get(3, {QuadratureKind::kSmolyak, 4});
  ASSERT_TRUE(cached.ok());
  const QuadratureRule fresh = SmolyakRule(3, 4);
  EXPECT_EQ((*cached)->points, fresh.points);
  EXPECT_EQ((*cached)->weights, fresh.weights);
}

TEST(QuadratureRuleCacheTest, RejectsMonteCarloAndInvalidSpecsWithoutCaching) {
  QuadratureRuleCache cache;
  for (const auto& [d, spec] :
       std::vector<std::pair<int, QuadratureSpec>>{{2, {QuadratureKind::kMonteCarlo, 100}},
                                                   {2, {QuadratureKind::kSmolyak, 0}},
                                                   {2, {QuadratureKind::kGaussHermite, 41}},
                                                   {0, {QuadratureKind::kSmolyak, 2}},
                                                   {17, {QuadratureKind::kMean, 1}}}) {
    auto rule = cache.Get(d, spec);
    EXPECT_FALSE(rule.ok()) << spec.ToString() << " in dimension " << d;
    EXPECT_EQ(rule.status().code(), absl::StatusCode::kInvalidArgument);
  }
  EXPECT_EQ(cache.size(), 0u);
}

TEST(QuadratureRuleCacheTest, ConcurrentGetsYieldOneRulePerKey) {
  // All threads start together on an empty cache and ask first for a rule
  // that takes long enough to build (27000 points) that several of them miss
  // at once; they must still all get the same object.
  QuadratureRuleCache cache;
  constexpr int kThreads = 8;
  constexpr int kGetsPerThread = 50;
  const QuadratureSpec slow{QuadratureKind::kGaussHermite, 30};
  const QuadratureSpec fast{QuadratureKind::kSmolyak, 5};
  std::vector<std::vector<const QuadratureRule*>> seen(kThreads);
  std::atomic<int> ready{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      ready.fetch_add(1);
      while (ready.load() < kThreads) std::this_thread::yield();
      for (int i = 0; i < kGetsPerThread; ++i) {
        auto rule = cache.Get(3, (i + t) % 2 == 0 ? slow : fast);
        seen[t].push_back(rule.ok() ? rule->get() : nullptr);
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(cache.size(), 2u);
  std::set<const QuadratureRule*> distinct;
  for (const auto& pointers : seen) distinct.insert(pointers.begin(), pointers.end());
  EXPECT_EQ(distinct.count(nullptr), 0u);
  EXPECT_EQ(distinct.size(), 2u);
  auto slow_rule = cache.Get(3, slow);
  auto fast_rule = cache.Get(3, fast);
  ASSERT_TRUE(slow_rule.ok() && fast_rule.ok());
  EXPECT_EQ((*slow_rule)->size(), 27000);
  EXPECT_EQ((*fast_rule)->size(), 165);
  EXPECT_TRUE(distinct.count(slow_rule->get()) == 1 && distinct.count(fast_rule->get()) == 1);
}

// ------------------------------------------------------------ preconditions

TEST(QuadratureRuleDeathTest, RawBuildersRejectBadArguments) {
  EXPECT_DEATH(GaussHermiteRule(0), "n >= 1");
  EXPECT_DEATH(TensorGaussHermiteRule(0, 3), "dimension >= 1");
  EXPECT_DEATH(SmolyakRule(2, 0), "level >= 1");
  EXPECT_DEATH(MeanRule(0), "dimension >= 1");
  Rng rng(1);
  EXPECT_DEATH(MonteCarloRule(2, 0, rng), "n >= 1");
}

}  // namespace
}  // namespace rbplan
