// Circular statistics against closed forms (the wrapped normal's resultant
// length, hand-summed sets straddling ±π) and Monte Carlo.

#include "core/math/circular_statistics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/math/angles.h"
#include "core/math/rng.h"

namespace rbplan {
namespace {

std::vector<double> Uniform(size_t n) { return std::vector<double>(n, 1.0 / n); }

// For a wrapped normal N(μ, σ²), E[e^{iθ}] = e^{iμ − σ²/2}: the circular
// mean is μ and R = e^{−σ²/2}, so √(−2 ln R) = σ exactly. Samples drawn
// unwrapped and wrapped must give the same statistics.
TEST(CircularStatisticsTest, WrappedNormalMatchesItsClosedFormAcrossPi) {
  constexpr double kMean = kPi - 0.05;
  constexpr double kSigma = 0.3;
  constexpr int kSamples = 200000;
  Rng rng(5);
  std::vector<double> unwrapped(kSamples);
  std::vector<double> wrapped(kSamples);
  for (int i = 0; i < kSamples; ++i) {
    unwrapped[i] = rng.Normal(kMean, kSigma);
    wrapped[i] = WrapAngle(unwrapped[i]);
  }
  const std::vector<double> weights = Uniform(kSamples);
  const CircularMoments moments = WeightedCircularMoments(wrapped, weights);
  // Standard error of the mean direction ≈ σ / √n ≈ 7e-4.
  EXPECT_NEAR(WrapAngle(moments.mean - kMean), 0.0, 5 * kSigma / std::sqrt(kSamples));
  EXPECT_NEAR(moments.mean_resultant_length, std::exp(-kSigma * kSigma / 2), 2e-3);
  EXPECT_NEAR(moments.stddev, kSigma, 5e-3);
  const CircularMoments same = WeightedCircularMoments(unwrapped, weights);
  EXPECT_NEAR(same.mean, moments.mean, 1e-9);
  EXPECT_NEAR(same.mean_resultant_length, moments.mean_resultant_length, 1e-9);
  // The linear mean of the wrapped samples is nowhere near: about a third of
  // them sit just above −π.
  double linear = 0.0;
  for (const double angle : wrapped) linear += angle / kSamples;
  EXPECT_GT(std::abs(linear - kMean), 1.0);
}

TEST(CircularStatisticsTest, ThreeAnglesStraddlingPiByHand) {
  const std::vector<double> angles = {kPi - 0.1, kPi, -kPi + 0.1};
  const CircularMoments moments = WeightedCircularMoments(angles, Uniform(3));
  EXPECT_NEAR(WrapAngle(moments.mean - kPi), 0.0, 1e-12);
  EXPECT_GT(moments.mean, 0.0);  // reported as π, inside (−π, π]
  const double r = (1.0 + 2.0 * std::cos(0.1)) / 3.0;
  EXPECT_NEAR(moments.mean_resultant_length, r, 1e-12);
  EXPECT_NEAR(moments.stddev, std::sqrt(-2.0 * std::log(r)), 1e-9);
}

TEST(CircularStatisticsTest, WeightsCountAndIdenticalAnglesHaveNoSpread) {
  // Weights 0.75 / 0.25 on 0 and π/2: mean atan2(0.25, 0.75).
  const CircularMoments weighted =
      WeightedCircularMoments(std::vector<double>{0.0, kPi / 2}, std::vector<double>{0.75, 0.25});
  EXPECT_NEAR(weighted.mean, std::atan2(0.25, 0.75), 1e-12);
  EXPECT_NEAR(weighted.mean_resultant_length, std::hypot(0.75, 0.25), 1e-12);
  const CircularMoments identical =
      WeightedCircularMoments(std::vector<double>(7, -2.5), Uniform(7));
  EXPECT_NEAR(identical.mean, -2.5, 1e-12);
  EXPECT_LE(identical.mean_resultant_length, 1.0);
  EXPECT_NEAR(identical.stddev, 0.0, 1e-6);
}

TEST(CircularStatisticsTest, AnglesAllRoundTheCircleHaveNoResultant) {
  std::vector<double> angles;
  for (int i = 0; i < 8; ++i) angles.push_back(-kPi + kPi / 4 * (i + 1));
  const CircularMoments moments = WeightedCircularMoments(angles, Uniform(8));
  EXPECT_LT(moments.mean_resultant_length, 1e-12);
  EXPECT_GT(moments.stddev, 5.0);
}

// The full-state moments of a set straddling ±π equal the linear moments of
// the same set with its angles unrolled onto [0, 2π) (where it does not
// straddle), the mean wrapped back: an independent computation.
TEST(CircularStatisticsTest, BeliefMomentsEqualTheLinearMomentsOfTheUnrolledSet) {
  using State = Eigen::Vector3d;
  Rng rng(9);
  std::vector<State> states;
  std::vector<State> unrolled;
  std::vector<double> weights;
  double total = 0.0;
  for (int i = 0; i < 500; ++i) {
    const double heading = WrapAngle(rng.Normal(kPi + 0.02, 0.15));
    const State state(rng.Normal(-3.0, 1.0), rng.Normal(2.0, 0.5) + 0.3 * heading, heading);
    states.push_back(state);
    unrolled.push_back(State(state(0), state(1), heading < 0 ? heading + 2 * kPi : heading));
    weights.push_back(0.5 + rng.Uniform());
    total += weights.back();
  }
  for (double& w : weights) w /= total;
  Eigen::Matrix3d within = Eigen::Matrix3d::Zero();
  within.topLeftCorner<2, 2>() << 0.2, 0.05, 0.05, 0.3;

  const AngleAwareMoments<3> moments =
      AngleAwareBeliefMoments<3>(states, weights, within, std::vector<int>{2});

  State linear_mean = State::Zero();
  for (size_t i = 0; i < unrolled.size(); ++i) linear_mean += weights[i] * unrolled[i];
  Eigen::Matrix3d linear_covariance = within;
  for (size_t i = 0; i < unrolled.size(); ++i) {
    const State d = unrolled[i] - linear_mean;
    linear_covariance += weights[i] * d * d.transpose();
  }
  EXPECT_NEAR(moments.mean(0), linear_mean(0), 1e-12);
  EXPECT_NEAR(moments.mean(1), linear_mean(1), 1e-12);
  // The circular and linear means of a concentrated set differ by O(σ³).
  EXPECT_NEAR(WrapAngle(moments.mean(2) - linear_mean(2)), 0.0, 1e-3);
  EXPECT_GT(moments.mean(2), -kPi);
  EXPECT_LE(moments.mean(2), kPi);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(moments.covariance(r, c), linear_covariance(r, c), 1e-4) << r << "," << c;
    }
  }
  ASSERT_EQ(moments.angles.size(), 1u);
  EXPECT_EQ(moments.angles[0].mean, moments.mean(2));
  EXPECT_NEAR(moments.angles[0].stddev, 0.15, 0.02);
}

}  // namespace
}  // namespace rbplan
