// Terminal events in the expected transition (core/planners/
// expected_transition.h, issue 10 items 1–2): expected rewards and
// termination probabilities that are never impossible whatever the rule, and
// the survival-conditioned continuation, against Monte Carlo references
// computed here from the model's EvaluateStep with 400,000 samples.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

#include "core/math/rng.h"
#include "core/models/localization/localization_model.h"
#include "core/planners/expected_transition.h"
#include "core/planners/quadrature_source.h"
#include "core/quadrature/quadrature_rule.h"

namespace rbplan {
namespace {

constexpr int kLeft = 2;  // (v, ω) = (0, π/4): the position does not move
constexpr int kSamples = 400000;

FixedQuadratureRule<2> Rule(const QuadratureSpec& spec) {
  absl::StatusOr<QuadratureRule> rule = BuildQuadratureRule(2, spec);
  EXPECT_TRUE(rule.ok()) << rule.status();
  return ToFixedQuadratureRule<2>(*rule);
}

LocalizationModel CanonicalModel() {
  absl::StatusOr<LocalizationModel> model = LocalizationModel::Create(LocalizationOptions());
  EXPECT_TRUE(model.ok()) << model.status();
  return *model;
}

RbParticle<LocalizationModel> ParticleAt(const Eigen::Vector2d& mean, double variance) {
  RbParticle<LocalizationModel> p;
  p.pi(0) = 0.7;
  p.mean = mean;
  p.covariance = variance * Eigen::Matrix2d::Identity();
  return p;
}

// Monte Carlo moments of one step of `action` from a particle, with the
// Kalman-predicted Gaussian sampled directly (θ' fixed).
struct Reference {
  double reward = 0.0;
  double termination = 0.0;
  Eigen::Vector2d survivor_mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d survivor_covariance = Eigen::Matrix2d::Zero();
};
Reference MonteCarlo(const LocalizationModel& model, const RbParticle<LocalizationModel>& particle,
                     const LocalizationModel::PiState& pi_next, int action, uint64_t seed) {
  const RbParticle<LocalizationModel> predicted =
      PredictRbParticle(model, particle, pi_next, action);
  const Eigen::Matrix2d l = predicted.covariance.llt().matrixL();
  Rng rng(seed);
  Reference ref;
  double survivors = 0.0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  Eigen::Matrix2d second = Eigen::Matrix2d::Zero();
  for (int i = 0; i < kSamples; ++i) {
    const double z0 = rng.Normal();
    const double z1 = rng.Normal();
    const Eigen::Vector2d x = predicted.mean + l * Eigen::Vector2d(z0, z1);
    const StepOutcome outcome = model.EvaluateStep(pi_next, x, action);
    ref.reward += outcome.reward;
    if (outcome.terminal) {
      ref.termination += 1.0;
    } else {
      survivors += 1.0;
      sum += x;
      second += x * x.transpose();
    }
  }
  ref.reward /= kSamples;
  ref.termination /= kSamples;
  ref.survivor_mean = sum / survivors;
  ref.survivor_covariance = second / survivors - ref.survivor_mean * ref.survivor_mean.transpose();
  return ref;
}

// Positions along the start–goal line, through the obstacle's and the
// goal's edges.
std::vector<Eigen::Vector2d> PointsAlongTheLine() {
  std::vector<Eigen::Vector2d> points;
  for (int i = 0; i <= 38; ++i) {
    const double t = i / 38.0;
    points.push_back(Eigen::Vector2d(-10.0, -10.0) + t * Eigen::Vector2d(10.0, 10.0));
  }
  return points;
}

TEST(TerminalEventsTest, NoRuleGivesAnImpossibleRewardOrProbability) {
  const LocalizationModel model = CanonicalModel();
  const LocalizationModel::PiState pi_next(0.7 + kPi / 4.0);
  const double lowest = std::min(model.options().goal_reward, model.options().obstacle_reward);
  const double highest = std::max(model.options().goal_reward, model.options().obstacle_reward);
  for (const QuadratureSpec spec :
       {QuadratureSpec{QuadratureKind::kSmolyak, 2}, QuadratureSpec{QuadratureKind::kSmolyak, 3},
        QuadratureSpec{QuadratureKind::kSmolyak, 4}, QuadratureSpec{QuadratureKind::kSmolyak, 5},
        QuadratureSpec{QuadratureKind::kGaussHermite, 2},
        QuadratureSpec{QuadratureKind::kGaussHermite, 3}, QuadratureSpec{QuadratureKind::kMean, 1}}) {
    const FixedQuadratureRule<2> rule = Rule(spec);
    for (const Eigen::Vector2d& point : PointsAlongTheLine()) {
      SCOPED_TRACE(spec.ToString() + " at (" + std::to_string(point(0)) + ", " +
                   std::to_string(point(1)) + ")");
      const RbParticle<LocalizationModel> particle = ParticleAt(point, 1.0);
      const ExpectedTransition<LocalizationModel> e =
          ComputeExpectedTransition(model, particle, kLeft, pi_next, rule);
      ASSERT_GE(e.termination_probability, 0.0);
      ASSERT_LE(e.termination_probability, 1.0);
      // r̂ = E[running reward] + Σ_e p_e R_e with Σ_e p_e = p_term: the
      // terminal part lies between p_term · min R_e and p_term · max R_e.
      // The running part, a smooth quadratic, is integrated with the same
      // rule here.
      const RbParticle<LocalizationModel> predicted =
          PredictRbParticle(model, particle, pi_next, kLeft);
      const Eigen::Matrix2d l = predicted.covariance.llt().matrixL();
      double running = 0.0;
      for (int k = 0; k < rule.size(); ++k) {
        running += rule.weights(k) *
                   model.EvaluateStep(pi_next, predicted.mean + l * rule.points.col(k), kLeft)
                       .running_reward;
      }
      const double terminal_part = e.reward - running;
      EXPECT_GE(terminal_part, e.termination_probability * lowest - 1e-9);
      EXPECT_LE(terminal_part, e.termination_probability * highest + 1e-9);
    }
  }
}

TEST(TerminalEventsTest, GaussHermiteTracksMonteCarloAcrossTheDiscEdges) {
  const LocalizationModel model = CanonicalModel();
  const LocalizationModel::PiState pi_next(0.7 + kPi / 4.0);
  const FixedQuadratureRule<2> gh3 = Rule({QuadratureKind::kGaussHermite, 3});
  const FixedQuadratureRule<2> gh5 = Rule({QuadratureKind::kGaussHermite, 5});
  const FixedQuadratureRule<2> mean = Rule({QuadratureKind::kMean, 1});
  double error_gh3 = 0.0, error_gh5 = 0.0, error_mean = 0.0, p_error_gh5 = 0.0;
  const std::vector<Eigen::Vector2d> points = PointsAlongTheLine();
  uint64_t seed = 1;
  for (const Eigen::Vector2d& point : points) {
    const RbParticle<LocalizationModel> particle = ParticleAt(point, 1.0);
    const Reference ref = MonteCarlo(model, particle, pi_next, kLeft, seed++);
    error_gh3 += std::abs(ComputeExpectedTransition(model, particle, kLeft, pi_next, gh3).reward -
                          ref.reward);
    const ExpectedTransition<LocalizationModel> e5 =
        ComputeExpectedTransition(model, particle, kLeft, pi_next, gh5);
    error_gh5 += std::abs(e5.reward - ref.reward);
    p_error_gh5 += std::abs(e5.termination_probability - ref.termination);
    error_mean += std::abs(ComputeExpectedTransition(model, particle, kLeft, pi_next, mean).reward -
                           ref.reward);
  }
  const double n = static_cast<double>(points.size());
  error_gh3 /= n;
  error_gh5 /= n;
  error_mean /= n;
  p_error_gh5 /= n;
  std::printf("mean |E[R] error| along the line: mean rule %.2f, gh3 %.2f, gh5 %.2f; "
              "gh5 |p_term error| %.3f\n",
              error_mean, error_gh3, error_gh5, p_error_gh5);
  // The point estimate at the mean is the certainty-equivalent answer: all
  // or nothing at each edge. Positive-weight rules spread the edge over
  // their nodes, and more nodes follow Monte Carlo more closely.
  EXPECT_LT(error_gh3, 0.5 * error_mean);
  EXPECT_LT(error_gh5, error_gh3);
  // A fixed rule integrates an indicator by counting its nodes in the disc,
  // so the error does not fall smoothly with the order (for one Gaussian
  // 0.3 m off the obstacle's edge, tensor GH gives P = 0.17, 0.23, 0.40,
  // 0.17 at n = 3, 5, 8, 12 against 0.28): along the whole line gh5's mean
  // probability error stays below 0.06 (measured 0.048).
  EXPECT_LT(p_error_gh5, 0.06);
}

TEST(TerminalEventsTest, SurvivalConditionedGaussianMatchesMonteCarlo) {
  const LocalizationModel model = CanonicalModel();
  const LocalizationModel::PiState pi_next(1.0);
  // A Gaussian whose mean is 0.3 m outside the obstacle's edge: about a
  // third of its mass is in the disc.
  const RbParticle<LocalizationModel> particle = ParticleAt(Eigen::Vector2d(-2.7, -5.0), 0.5);
  const Reference ref = MonteCarlo(model, particle, pi_next, kLeft, 77);
  ASSERT_GT(ref.termination, 0.1);
  ASSERT_LT(ref.termination, 0.6);
  ExpectationRequest unconditioned;
  unconditioned.condition_on_survival = false;
  const FixedQuadratureRule<2> rule = Rule({QuadratureKind::kGaussHermite, 8});
  const ExpectedTransition<LocalizationModel> plain =
      ComputeExpectedTransition(model, particle, kLeft, pi_next, rule, unconditioned);
  const ExpectedTransition<LocalizationModel> survived =
      ComputeExpectedTransition(model, particle, kLeft, pi_next, rule);
  // The same reward and termination probability either way.
  EXPECT_DOUBLE_EQ(plain.reward, survived.reward);
  EXPECT_DOUBLE_EQ(plain.termination_probability, survived.termination_probability);
  // (The probability itself is a count of nodes in the disc, 0.40 here for
  // Monte Carlo's 0.28: see GaussHermiteTracksMonteCarloAcrossTheDiscEdges.)
  // The conditioned moments follow Monte Carlo's survivors; the
  // unconditioned ones are off by the truncation.
  const double plain_mean_error = (plain.predicted.mean - ref.survivor_mean).norm();
  const double survived_mean_error = (survived.predicted.mean - ref.survivor_mean).norm();
  const double plain_cov_error = (plain.predicted.covariance - ref.survivor_covariance).norm();
  const double survived_cov_error =
      (survived.predicted.covariance - ref.survivor_covariance).norm();
  std::printf("survivor mean error: unconditioned %.3f, conditioned %.3f; covariance error "
              "%.3f, %.3f\n",
              plain_mean_error, survived_mean_error, plain_cov_error, survived_cov_error);
  // Measured: mean error 0.32 → 0.11 m, covariance error 0.24 → 0.11 (the
  // survivors are a set of nodes, not the truncated Gaussian itself).
  EXPECT_GT(plain_mean_error, 0.2);
  EXPECT_LT(survived_mean_error, 0.5 * plain_mean_error);
  EXPECT_LT(survived_cov_error, 0.6 * plain_cov_error);
  // Positive definite, as the next analytical update needs.
  EXPECT_EQ(Eigen::LLT<Eigen::Matrix2d>(survived.predicted.covariance).info(), Eigen::Success);
}

TEST(TerminalEventsTest, TerminatedMassIsNotCountedAgainAtTheNextStep) {
  // Standing still next to the obstacle: the survivors of the first step
  // are outside the disc and stay there, so the true probability of ending
  // at the second step is 0. The unconditioned Gaussian would end again with
  // about the first step's probability.
  const LocalizationModel model = CanonicalModel();
  const RbParticle<LocalizationModel> particle = ParticleAt(Eigen::Vector2d(-2.7, -5.0), 0.5);
  const FixedQuadratureRule<2> rule = Rule({QuadratureKind::kGaussHermite, 6});
  const LocalizationModel::PiState pi_next(1.0);
  for (const bool condition : {false, true}) {
    ExpectationRequest request;
    request.condition_on_survival = condition;
    const ExpectedTransition<LocalizationModel> first =
        ComputeExpectedTransition(model, particle, kLeft, pi_next, rule, request);
    const ExpectedTransition<LocalizationModel> second = ComputeExpectedTransition(
        model, first.predicted, kLeft, LocalizationModel::PiState(1.5), rule, request);
    if (condition) {
      // Measured 0.075 against 0.42 at the first step (the truth is 0).
      EXPECT_LT(second.termination_probability, 0.25 * first.termination_probability);
    } else {
      EXPECT_GT(second.termination_probability, 0.7 * first.termination_probability);
    }
  }
}

}  // namespace
}  // namespace rbplan
