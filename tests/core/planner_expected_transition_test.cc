// E[G(p, a)] of the Rao-Blackwellized planners against closed forms computed
// here from the model equations of docs/ARCHITECTURE.md, The canonical scenario
// (not from the model code).

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <memory>
#include <string>

#include "core/math/angles.h"
#include "core/math/rng.h"
#include "core/models/localization/localization_model.h"
#include "core/planners/expected_transition.h"
#include "core/planners/quadrature_source.h"
#include "core/quadrature/quadrature_rule.h"

namespace rbplan {
namespace {

constexpr int kForwardLeft = 4;  // (v, ω) = (1, π/8) in the default action list

// The canonical scenario with the goal and the obstacle shrunk to points, so
// that the reward is the quadratic running reward only (a point is hit with
// probability zero, and no quadrature node lands on one here).
LocalizationModel QuadraticRewardModel() {
  LocalizationOptions options;
  options.goal.radius = 0.0;
  options.obstacles.clear();
  absl::StatusOr<LocalizationModel> model = LocalizationModel::Create(options);
  EXPECT_TRUE(model.ok()) << model.status();
  return *model;
}

RbParticle<LocalizationModel> SomeParticle() {
  RbParticle<LocalizationModel> p;
  p.pi(0) = 0.3;
  p.mean = Eigen::Vector2d(-3.0, 2.0);
  p.covariance << 0.5, 0.1, 0.1, 0.3;
  return p;
}

FixedQuadratureRule<2> Rule(const QuadratureSpec& spec) {
  absl::StatusOr<QuadratureRule> rule = BuildQuadratureRule(2, spec);
  EXPECT_TRUE(rule.ok()) << rule.status();
  return ToFixedQuadratureRule<2>(*rule);
}

// The Kalman-predicted moments from the model equations: given θ,
// ξ' = ξ + dt v w_v cos θ, η' = η + dt v w_v sin θ with w_v ~ N(1, 0.1), so
// b = dt v E[w_v] (cos θ, sin θ), Q = dt² v² Var[w_v] c cᵀ + floor I.
struct Moments {
  Eigen::Vector2d mean;
  Eigen::Matrix2d covariance;
};
Moments PredictedMoments(const RbParticle<LocalizationModel>& p, double speed) {
  const double dt = 1.0, mean_wv = 1.0, var_wv = 0.1, floor = 1e-6;
  const Eigen::Vector2d c(std::cos(p.pi(0)), std::sin(p.pi(0)));
  Moments m;
  m.mean = p.mean + dt * speed * mean_wv * c;
  m.covariance = p.covariance + dt * dt * speed * speed * var_wv * c * c.transpose() +
                 floor * Eigen::Matrix2d::Identity();
  return m;
}

// −(μ'ᵀΨμ' + tr(ΨΣ') + aᵀΦa) with Ψ = diag(0.01, 0.01) on position (the
// heading weight is 0), Φ = diag(0.01, 0.01).
double ClosedFormExpectedReward(const Moments& m, double speed, double turn_rate) {
  const Eigen::Matrix2d psi = 0.01 * Eigen::Matrix2d::Identity();
  return -(m.mean.dot(psi * m.mean) + (psi * m.covariance).trace() + 0.01 * speed * speed +
           0.01 * turn_rate * turn_rate);
}

std::string RuleTestName(const ::testing::TestParamInfo<QuadratureSpec>& param_info) {
  return std::string(param_info.param.kind == QuadratureKind::kSmolyak ? "smolyak" : "gh") +
         std::to_string(param_info.param.order);
}

class ExpectedRewardTest : public ::testing::TestWithParam<QuadratureSpec> {};

TEST_P(ExpectedRewardTest, IntegratesTheQuadraticRewardExactly) {
  const LocalizationModel model = QuadraticRewardModel();
  const RbParticle<LocalizationModel> particle = SomeParticle();
  const double speed = 1.0, turn_rate = kPi / 8.0;
  Rng rng(3);
  const ExpectedTransition<LocalizationModel> expected =
      SampleExpectedTransition(model, particle, kForwardLeft, Rule(GetParam()), rng);
  const Moments m = PredictedMoments(particle, speed);
  EXPECT_TRUE(expected.predicted.mean.isApprox(m.mean, 1e-12));
  EXPECT_TRUE(expected.predicted.covariance.isApprox(m.covariance, 1e-12));
  EXPECT_NEAR(expected.reward, ClosedFormExpectedReward(m, speed, turn_rate), 1e-9);
  EXPECT_EQ(expected.termination_probability, 0.0);
}

INSTANTIATE_TEST_SUITE_P(ExactForQuadratics, ExpectedRewardTest,
                         ::testing::Values(QuadratureSpec{QuadratureKind::kGaussHermite, 2},
                                           QuadratureSpec{QuadratureKind::kGaussHermite, 3},
                                           QuadratureSpec{QuadratureKind::kGaussHermite, 5},
                                           QuadratureSpec{QuadratureKind::kSmolyak, 2},
                                           QuadratureSpec{QuadratureKind::kSmolyak, 3},
                                           QuadratureSpec{QuadratureKind::kSmolyak, 4}),
                         RuleTestName);

TEST(ExpectedRewardTest, MeanRuleMissesExactlyTheCovarianceTerm) {
  const LocalizationModel model = QuadraticRewardModel();
  const RbParticle<LocalizationModel> particle = SomeParticle();
  const double speed = 1.0, turn_rate = kPi / 8.0;
  Rng rng(3);
  const ExpectedTransition<LocalizationModel> expected = SampleExpectedTransition(
      model, particle, kForwardLeft, Rule({QuadratureKind::kMean, 1}), rng);
  const Moments m = PredictedMoments(particle, speed);
  const double missed = 0.01 * m.covariance.trace();  // tr(ΨΣ')
  EXPECT_GT(missed, 1e-3);
  EXPECT_NEAR(expected.reward - ClosedFormExpectedReward(m, speed, turn_rate), missed, 1e-12);
}

TEST(ExpectedRewardTest, MonteCarloRuleConvergesToTheClosedForm) {
  const LocalizationModel model = QuadraticRewardModel();
  const RbParticle<LocalizationModel> particle = SomeParticle();
  absl::StatusOr<QuadratureSource<2>> source = [] {
    QuadratureRuleCache cache;
    return QuadratureSource<2>::Create({QuadratureKind::kMonteCarlo, 20000}, cache);
  }();
  ASSERT_TRUE(source.ok()) << source.status();
  Rng rng(5);
  const ExpectedTransition<LocalizationModel> first =
      SampleExpectedTransition(model, particle, kForwardLeft, source->Draw(rng), rng);
  const ExpectedTransition<LocalizationModel> second =
      SampleExpectedTransition(model, particle, kForwardLeft, source->Draw(rng), rng);
  const double exact = ClosedFormExpectedReward(PredictedMoments(particle, 1.0), 1.0, kPi / 8.0);
  // Standard error ≈ 0.01 · sd(|x|²) / sqrt(n) ≈ 3e-4 here.
  EXPECT_NEAR(first.reward, exact, 2e-3);
  EXPECT_NEAR(second.reward, exact, 2e-3);
  // A fresh draw per use: the two estimates differ.
  EXPECT_NE(first.reward, second.reward);
}

TEST(ExpectedTransitionTest, ExpectedObservationAveragesBearingsAcrossTheBranchCut) {
  // The particle sits so that the bearing to the landmark at (−10, 0) is
  // ±π: a plain average of wrapped bearings would give about 0; the
  // residual average about h(μ') stays near ±π.
  LocalizationOptions options;
  options.landmarks = {Eigen::Vector2d(-10.0, 0.0)};
  // Nothing ends the episode near the particle (a goal of radius 0 at the
  // origin would be hit by the rule's centre point exactly).
  options.goal.center = Eigen::Vector2d(1000.0, 1000.0);
  options.goal.radius = 0.0;
  options.obstacles.clear();
  absl::StatusOr<LocalizationModel> model = LocalizationModel::Create(options);
  ASSERT_TRUE(model.ok()) << model.status();
  RbParticle<LocalizationModel> particle;
  particle.pi(0) = 0.0;
  particle.mean = Eigen::Vector2d(0.0, 0.0);
  particle.covariance = 0.5 * Eigen::Matrix2d::Identity();
  constexpr int kLeft = 2;  // v = 0: the position does not move
  const ExpectedTransition<LocalizationModel> expected =
      ComputeExpectedTransition(*model, particle, kLeft, LocalizationModel::PiState(0.0),
                                Rule({QuadratureKind::kGaussHermite, 5}));
  // By symmetry in η the expected bearing is exactly π (up to the branch).
  EXPECT_NEAR(std::abs(expected.observation(1)), kPi, 1e-9);
  // The expected range E|x − ℓ| for x ~ N(0, 0.5 I), ℓ at distance 10:
  // ≈ 10 + σ²/(2·10) = 10.025 (second order), from a Monte Carlo reference.
  Rng rng(9);
  double range_sum = 0.0;
  constexpr int kSamples = 400000;
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Vector2d x(std::sqrt(0.5) * rng.Normal(), std::sqrt(0.5) * rng.Normal());
    range_sum += (Eigen::Vector2d(-10.0, 0.0) - x).norm();
  }
  EXPECT_NEAR(expected.observation(0), range_sum / kSamples, 5e-3);
}

TEST(ExpectedTransitionTest, CertainTerminationGivesProbabilityOneAndTheTerminalReward) {
  LocalizationOptions options;
  options.goal.radius = 1000.0;  // every reachable point is in the goal
  options.obstacles.clear();
  absl::StatusOr<LocalizationModel> model = LocalizationModel::Create(options);
  ASSERT_TRUE(model.ok()) << model.status();
  const RbParticle<LocalizationModel> particle = SomeParticle();
  const Moments m = PredictedMoments(particle, 1.0);
  Rng rng(3);
  const ExpectedTransition<LocalizationModel> expected = SampleExpectedTransition(
      *model, particle, kForwardLeft, Rule({QuadratureKind::kSmolyak, 3}), rng);
  EXPECT_NEAR(expected.termination_probability, 1.0, 1e-12);
  EXPECT_LT(expected.continuation(), kMinContinuation);
  EXPECT_NEAR(expected.reward, 100.0 + ClosedFormExpectedReward(m, 1.0, kPi / 8.0), 1e-9);
}

TEST(ExpectedTransitionTest, PartialTerminationIsTheProbabilityMassInTheDisc) {
  // A goal disc centred on μ' with Σ' ≈ σ² I: P(|x − μ'| ≤ r) = 1 − exp(−r²/2σ²).
  // Deterministic rules integrate an indicator poorly (Gauss–Hermite assumes
  // smoothness), so the rule here is Monte Carlo with many samples.
  RbParticle<LocalizationModel> particle;
  particle.pi(0) = 0.0;
  particle.mean = Eigen::Vector2d(3.0, 4.0);
  particle.covariance = Eigen::Matrix2d::Identity();
  LocalizationOptions options;
  options.goal.center = particle.mean;                   // v = 0 below: μ' = μ
  options.goal.radius = std::sqrt(2.0 * std::log(2.0));  // half the mass inside
  options.obstacles.clear();
  absl::StatusOr<LocalizationModel> model = LocalizationModel::Create(options);
  ASSERT_TRUE(model.ok()) << model.status();
  QuadratureRuleCache cache;
  absl::StatusOr<QuadratureSource<2>> source =
      QuadratureSource<2>::Create({QuadratureKind::kMonteCarlo, 100000}, cache);
  ASSERT_TRUE(source.ok()) << source.status();
  Rng rng(6);
  constexpr int kLeft = 2;
  const ExpectedTransition<LocalizationModel> expected = ComputeExpectedTransition(
      *model, particle, kLeft, LocalizationModel::PiState(0.0), source->Draw(rng));
  // Binomial standard error sqrt(0.25 / 1e5) ≈ 1.6e-3.
  EXPECT_NEAR(expected.termination_probability, 0.5, 0.01);
  // The reward mixes the goal bonus with that probability.
  EXPECT_GT(expected.reward, 40.0);
  EXPECT_LT(expected.reward, 60.0);
}

TEST(AnalyticalUpdateTest, FromPredictionEqualsTheFilterUpdate) {
  const LocalizationModel model = QuadraticRewardModel();
  const UnscentedKalmanFilter<2> ukf;
  RbParticle<LocalizationModel> predicted = SomeParticle();
  Rng rng(4);
  const ObservationVector o =
      model.SampleObservation(LocalizationModel::Compose(predicted.pi, predicted.mean), rng);
  const RbParticle<LocalizationModel> direct = AnalyticalUpdate(model, ukf, predicted, o);
  const auto reference = CorrectRbParticle(model, ukf, predicted, o);
  EXPECT_TRUE(direct.mean.isApprox(reference.mean, 1e-12));
  EXPECT_TRUE(direct.covariance.isApprox(reference.covariance, 1e-12));
  // The weight is the filter's innovation likelihood Λ.
  RbParticle<LocalizationModel> copy = predicted;
  const auto prediction = PredictParticleMeasurement(model, ukf, copy);
  EXPECT_NEAR(ObservationLogWeight(model, prediction, o), reference.log_likelihood, 1e-9);
}

}  // namespace
}  // namespace rbplan
