#include "core/filters/ukf.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "core/math/angles.h"
#include "core/math/rng.h"
#include "core/models/localization/localization_model.h"
#include "tests/core/filter_references.h"

namespace rbplan {
namespace {

using testing::KalmanReference;

double NormalizedSquared(const Eigen::Vector2d& error, const Eigen::Matrix2d& covariance) {
  return error.dot(covariance.inverse() * error);
}

class UkfLinearGaussianTest : public ::testing::TestWithParam<UkfOptions> {};

TEST_P(UkfLinearGaussianTest, EqualsExactKalmanFilter) {
  const UkfOptions options = GetParam();
  ASSERT_TRUE(options.Validate(2).ok());
  const UnscentedKalmanFilter<2> ukf(options);

  Eigen::Matrix2d f;
  f << 1.0, 0.3, -0.2, 0.9;
  const Eigen::Vector2d b(0.5, -0.25);
  Eigen::Matrix2d q;
  q << 0.2, 0.05, 0.05, 0.1;
  Eigen::Matrix<double, 3, 2> h;
  h << 1.0, 0.0, 0.5, -1.0, 0.2, 0.7;
  const Eigen::Vector3d r_diag(0.25, 0.5, 0.1);
  ObservationMatrix r = ObservationMatrix::Zero(3, 3);
  for (int i = 0; i < 3; ++i) r(i, i) = r_diag(i);

  Eigen::Vector2d mean(1.0, -2.0);
  Eigen::Matrix2d covariance;
  covariance << 2.0, 0.4, 0.4, 1.0;
  KalmanReference reference{mean, covariance};

  Rng rng(7);
  for (int step = 0; step < 20; ++step) {
    LinearGaussianTransition<2> transition{f, b, q};
    KalmanPredict(transition, mean, covariance);
    reference.Predict(f, b, q);
    ObservationVector z(3);
    for (int i = 0; i < 3; ++i) z(i) = rng.Normal(0.0, 3.0);

    const auto result = ukf.Update(
        mean, covariance, z, r,
        [&](const Eigen::Vector2d& x) { return ObservationVector(h * x); },
        [](const ObservationVector& a, const ObservationVector& c) {
          return ObservationVector(a - c);
        });
    reference.Update(h, r.topLeftCorner(3, 3), Eigen::Vector3d(z(0), z(1), z(2)));
    mean = result.mean;
    covariance = result.covariance;

    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(mean(i), reference.mean(i), 1e-9) << "step " << step;
      for (int j = 0; j < 2; ++j) {
        EXPECT_NEAR(covariance(i, j), reference.covariance(i, j), 1e-9) << "step " << step;
      }
    }
    EXPECT_NEAR(result.log_likelihood, reference.log_likelihood, 1e-9) << "step " << step;
    EXPECT_EQ(result.repairs, 0);
  }
}

// The iterated update (the RBPF's) on a linear h: the statistical linear
// regression over any Gaussian is h itself with no residual, so however often
// it re-linearizes it must give the exact Kalman filter. Trigger 0 forces the
// iteration; with the defaults it must not iterate at all and return Update's
// result bit for bit.
TEST_P(UkfLinearGaussianTest, IteratedUpdateEqualsExactKalmanFilter) {
  UkfOptions forced = GetParam();
  forced.relinearization_trigger = 0.0;
  forced.max_relinearizations = 5;
  ASSERT_TRUE(forced.Validate(2).ok());
  const UnscentedKalmanFilter<2> iterated(forced);
  const UnscentedKalmanFilter<2> defaults(GetParam());

  Eigen::Matrix<double, 3, 2> h;
  h << 1.0, 0.0, 0.5, -1.0, 0.2, 0.7;
  const Eigen::Vector3d offset(0.3, -0.2, 1.0);
  ObservationMatrix r = ObservationMatrix::Zero(3, 3);
  r(0, 0) = 0.25;
  r(1, 1) = 0.5;
  r(2, 2) = 0.1;
  auto measure = [&](const Eigen::Vector2d& x) { return ObservationVector(h * x + offset); };
  auto residual = [](const ObservationVector& a, const ObservationVector& c) {
    return ObservationVector(a - c);
  };

  Eigen::Vector2d mean(1.0, -2.0);
  Eigen::Matrix2d covariance;
  covariance << 2.0, 0.4, 0.4, 1.0;
  KalmanReference reference{mean, covariance};
  Eigen::Matrix2d f;
  f << 1.0, 0.3, -0.2, 0.9;
  const Eigen::Vector2d b(0.5, -0.25);
  Eigen::Matrix2d q;
  q << 0.2, 0.05, 0.05, 0.1;
  Rng rng(11);
  for (int step = 0; step < 20; ++step) {
    KalmanPredict(LinearGaussianTransition<2>{f, b, q}, mean, covariance);
    reference.Predict(f, b, q);
    ObservationVector z(3);
    for (int i = 0; i < 3; ++i) z(i) = rng.Normal(0.0, 3.0);

    UkfIterationReport iteration;
    const auto result =
        iterated.IteratedUpdate(mean, covariance, z, r, measure, residual, &iteration);
    reference.Update(h, r.topLeftCorner(3, 3), Eigen::Vector3d(z(0), z(1), z(2)) - offset);
    EXPECT_GE(iteration.relinearizations, 1) << "step " << step;
    EXPECT_NEAR(iteration.nonlinearity, 0.0, 1e-9) << "step " << step;
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(result.mean(i), reference.mean(i), 1e-9) << "step " << step;
      for (int j = 0; j < 2; ++j) {
        EXPECT_NEAR(result.covariance(i, j), reference.covariance(i, j), 1e-9) << "step " << step;
      }
    }
    EXPECT_NEAR(result.log_likelihood, reference.log_likelihood, 1e-9) << "step " << step;
    EXPECT_EQ(result.repairs, 0);

    const auto single = defaults.Update(mean, covariance, z, r, measure, residual);
    UkfIterationReport untriggered_iteration;
    const auto untriggered = defaults.IteratedUpdate(mean, covariance, z, r, measure, residual,
                                                     &untriggered_iteration);
    EXPECT_EQ(untriggered_iteration.relinearizations, 0);
    EXPECT_EQ(untriggered.mean, single.mean);
    EXPECT_EQ(untriggered.covariance, single.covariance);
    EXPECT_EQ(untriggered.log_likelihood, single.log_likelihood);

    mean = result.mean;
    covariance = result.covariance;
  }
}

UkfOptions Scaled(double alpha, double beta, double kappa) {
  UkfOptions options;
  options.alpha = alpha;
  options.beta = beta;
  options.kappa = kappa;
  return options;
}

INSTANTIATE_TEST_SUITE_P(SigmaPointScalings, UkfLinearGaussianTest,
                         ::testing::Values(UkfOptions(), Scaled(0.5, 2.0, 0.0),
                                           Scaled(1e-2, 2.0, 0.0), Scaled(1.0, 0.0, 3.0)));

TEST(UkfTest, DefaultsKeepCentreWeightNonNegativeForTwoDimensions) {
  const UkfOptions options;
  const double lambda = options.alpha * options.alpha * (2 + options.kappa) - 2;
  EXPECT_GE(lambda / (2 + lambda), 0.0);
}

TEST(UkfTest, ValidateRejectsImaginarySpread) {
  EXPECT_FALSE(Scaled(1.0, 2.0, -2.5).Validate(2).ok());
  EXPECT_FALSE(Scaled(0.0, 2.0, 1.0).Validate(2).ok());
  EXPECT_FALSE(Scaled(NAN, 2.0, 1.0).Validate(2).ok());
}

// A robot facing +x with one landmark almost straight behind it: the bearing
// is near ±π. An observation on the other side of the branch cut must give a
// small innovation and a small correction, not a 2π jump.
TEST(UkfTest, BearingNearPiUpdatesWithoutTwoPiJump) {
  LocalizationOptions options;
  options.landmarks = {Eigen::Vector2d(-10.0, 0.0)};
  auto model = LocalizationModel::Create(options);
  ASSERT_TRUE(model.ok()) << model.status();
  const LocalizationModel::PiState heading(0.0);
  const Eigen::Vector2d mean(0.0, -0.02);  // bearing to the landmark ≈ π − 0.002
  Eigen::Matrix2d covariance = 0.01 * Eigen::Matrix2d::Identity();
  ObservationVector z(2);
  z << 10.0, WrapAngle(-kPi + 0.01);  // just across the cut, at −π + 0.01

  const UnscentedKalmanFilter<2> ukf;
  const auto result = ukf.Update(
      mean, covariance, z, model->observation_noise_covariance(),
      [&](const Eigen::Vector2d& alpha) { return model->Measure(heading, alpha); },
      [&](const ObservationVector& a, const ObservationVector& b) {
        return model->ObservationResidual(a, b);
      });
  EXPECT_LT(std::abs(result.innovation(1)), 0.05);
  EXPECT_LT((result.mean - mean).norm(), 0.2);
  EXPECT_TRUE(result.mean.allFinite());
  EXPECT_TRUE(std::isfinite(result.log_likelihood));
  // The predicted bearing is on the +π side of the cut, the observation on
  // the −π side: the innovation is the short way round, about +0.012.
  ASSERT_GT(model->Measure(heading, mean)(1), kPi - 0.01);
  const double expected_innovation = WrapAngle(z(1) - WrapAngle(kPi - 0.002));
  EXPECT_NEAR(result.innovation(1), expected_innovation, 2e-3);
}

TEST(UkfTest, RepairsAnIndefiniteCovarianceAndCountsIt) {
  const UnscentedKalmanFilter<2> ukf;
  Eigen::Matrix2d covariance;
  covariance << 1.0, 2.0, 2.0, 1.0;  // eigenvalues 3 and −1
  ObservationVector z(2);
  z << 0.3, -0.1;
  ObservationMatrix r = 0.1 * ObservationMatrix::Identity(2, 2);
  const auto result = ukf.Update(
      Eigen::Vector2d::Zero(), covariance, z, r,
      [](const Eigen::Vector2d& x) { return ObservationVector(x); },
      [](const ObservationVector& a, const ObservationVector& b) {
        return ObservationVector(a - b);
      });
  EXPECT_GE(result.repairs, 1);
  EXPECT_TRUE(result.mean.allFinite());
  EXPECT_TRUE(result.covariance.allFinite());
  EXPECT_EQ(Eigen::LLT<Eigen::Matrix2d>(result.covariance).info(), Eigen::Success);
  EXPECT_TRUE(std::isfinite(result.log_likelihood));
}

// The posterior and marginal likelihood of one particle's measurement update
// by brute force: the prior density times the likelihood on a fine grid over
// ±7 prior standard deviations (independent of the UKF). Also how far the
// posterior is from Gaussian: its mode (the densest cell) and the mass that
// the Gaussian with its moments puts in the wrong place, ½ ∫ |p − N| (the
// total variation distance).
struct GridPosterior {
  Eigen::Vector2d mean;
  Eigen::Matrix2d covariance;
  double log_marginal = 0.0;  // log ∫ N(x; μ, Σ) p(z | x) dx
  Eigen::Vector2d mode;
  double misplaced_mass = 0.0;
};

GridPosterior GridMeasurementUpdate(const LocalizationModel& model,
                                    const LocalizationModel::PiState& heading,
                                    const Eigen::Vector2d& prior_mean,
                                    const Eigen::Matrix2d& prior_covariance,
                                    const ObservationVector& z, double cell) {
  const Eigen::Matrix2d information = prior_covariance.inverse();
  const double prior_log_normalizer =
      -std::log(2.0 * M_PI) - 0.5 * std::log(prior_covariance.determinant());
  const ObservationMatrix& r = model.observation_noise_covariance();
  double r_log_normalizer = 0.0;
  for (int i = 0; i < z.size(); ++i) r_log_normalizer -= 0.5 * std::log(2.0 * M_PI * r(i, i));
  const double half_width_x = 7.0 * std::sqrt(prior_covariance(0, 0));
  const double half_width_y = 7.0 * std::sqrt(prior_covariance(1, 1));
  auto log_density = [&](const Eigen::Vector2d& x) {
    const Eigen::Vector2d d = x - prior_mean;
    const ObservationVector nu = model.ObservationResidual(z, model.Measure(heading, x));
    double value = prior_log_normalizer - 0.5 * d.dot(information * d) + r_log_normalizer;
    for (int i = 0; i < z.size(); ++i) value -= 0.5 * nu(i) * nu(i) / r(i, i);
    return value;
  };
  // Three sweeps: the log densities and their maximum (the mode), the sums
  // scaled by it, and the distance to the Gaussian of those moments.
  const int nx = static_cast<int>(2.0 * half_width_x / cell);
  const int ny = static_cast<int>(2.0 * half_width_y / cell);
  auto at = [&](int i, int j) {
    return Eigen::Vector2d(prior_mean(0) - half_width_x + (i + 0.5) * cell,
                           prior_mean(1) - half_width_y + (j + 0.5) * cell);
  };
  GridPosterior posterior;
  std::vector<double> log_densities(static_cast<size_t>(nx) * ny);
  double max_log = -INFINITY;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      const double value = log_density(at(i, j));
      log_densities[static_cast<size_t>(i) * ny + j] = value;
      if (value > max_log) {
        max_log = value;
        posterior.mode = at(i, j);
      }
    }
  }
  double total = 0.0;
  Eigen::Vector2d first = Eigen::Vector2d::Zero();
  Eigen::Matrix2d second = Eigen::Matrix2d::Zero();
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      const Eigen::Vector2d x = at(i, j);
      const double w = std::exp(log_densities[static_cast<size_t>(i) * ny + j] - max_log);
      total += w;
      first += w * x;
      second += w * x * x.transpose();
    }
  }
  posterior.mean = first / total;
  posterior.covariance = second / total - posterior.mean * posterior.mean.transpose();
  posterior.log_marginal = max_log + std::log(total * cell * cell);
  const Eigen::Matrix2d moment_information = posterior.covariance.inverse();
  const double moment_normalizer =
      cell * cell / (2.0 * M_PI * std::sqrt(posterior.covariance.determinant()));
  double absolute_difference = 0.0;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      const Eigen::Vector2d d = at(i, j) - posterior.mean;
      const double p = std::exp(log_densities[static_cast<size_t>(i) * ny + j] - max_log) / total;
      absolute_difference +=
          std::abs(p - moment_normalizer * std::exp(-0.5 * d.dot(moment_information * d)));
    }
  }
  posterior.misplaced_mass = 0.5 * absolute_difference;
  return posterior;
}

// Issue 10 (item 8): a landmark about one prior standard deviation from the
// particle makes the bearing to it strongly nonlinear over the prior; the
// single pass linearizes over the prior and lands about a posterior standard
// deviation off with about twice the spread. The iterated update must land
// within a fraction of a posterior standard deviation of the exact
// posterior, with the right spread; the single pass must not (so that this
// test can tell them apart).
//
// What a Gaussian update can promise depends on how Gaussian the exact
// posterior is. A Gaussian's mode is its mean; where the exact posterior's
// mode is further from its mean than the bias allowed here (0.4 posterior
// σ, in the exact posterior's Mahalanobis norm), the posterior is skewed or
// bimodal on the scale of the tolerance itself, and the IPLF's fixed point
// (a Gaussian whose SLR reproduces it, not the moment match) need not be
// within it. The criterion is computed from the grid alone, before and
// independently of the UKF. With these draws one trial of six (trial 0) is
// such a posterior: the landmark is 2.7 σ from the exact mean, a second mode
// by the landmark has 0.24 of the main mode's density, the mode is 0.64 σ
// from the mean and the Gaussian of the exact moments misplaces 16 % of the
// mass (the others 2–12 %). Its IPLF fixed point, found with a step length
// of 0.1 over 142 iterations to 10⁻⁴, is 0.62 σ off with spread 0.90: no
// IPLF, damped or not, meets 0.4 σ there. Undamped, the iteration went round
// a three-cycle 1.6–2.9 σ off for as long as it was run (up to 50
// re-linearizations); damped, it converges to that fixed point (32).
//
// So: on the near-Gaussian trials the original tolerances; on every trial
// that the damped iteration converges (it did not, undamped), that the
// log-likelihood is within the same 0.15, and that the posterior is within
// 1 σ with a spread ratio in [0.8, 1.25] (the bounds of the RBPF's
// near-landmark test, tests/core/rb_particle_filter_test.cc).
TEST(UkfTest, IteratedUpdateMatchesExactPosteriorNearALandmark) {
  LocalizationOptions options;
  options.landmarks = {Eigen::Vector2d(-10.5, -9.0), Eigen::Vector2d(0.0, -10.0),
                       Eigen::Vector2d(5.0, 5.0), Eigen::Vector2d(-5.0, 5.0)};
  options.obstacles.clear();
  auto model = LocalizationModel::Create(options);
  ASSERT_TRUE(model.ok()) << model.status();
  const UnscentedKalmanFilter<2> ukf;  // the defaults
  UkfOptions off;
  off.max_relinearizations = 0;
  const UnscentedKalmanFilter<2> single_pass(off);
  auto measure_with = [&](const LocalizationModel::PiState& heading) {
    return [&model, heading](const Eigen::Vector2d& alpha) { return model->Measure(heading, alpha); };
  };
  auto residual = [&](const ObservationVector& a, const ObservationVector& b) {
    return model->ObservationResidual(a, b);
  };
  // The prior of the first update after "forward" from the start, heading
  // known: N((−10, −10) + (cos θ, sin θ), I + Q).
  const int trials = 6;
  const double kBiasTolerance = 0.4;
  int near_gaussian_trials = 0;
  int damped_trials = 0;
  double single_bias_sum = 0.0;
  double single_likelihood_error_sum = 0.0;
  double single_min_spread = INFINITY;
  Rng rng(5);
  for (int trial = 0; trial < trials; ++trial) {
    const LocalizationModel::State start = model->SampleInitialState(rng);
    const LocalizationModel::State truth = model->SampleTransition(start, 0, rng);
    const ObservationVector z = model->SampleObservation(truth, rng);
    const LocalizationModel::PiState heading = LocalizationModel::PiPart(truth);
    Eigen::Vector2d prior_mean = options.initial_position_mean;
    Eigen::Matrix2d prior_covariance = options.initial_position_covariance;
    KalmanPredict(model->TractableTransition(heading, heading, 0), prior_mean, prior_covariance);

    const GridPosterior exact =
        GridMeasurementUpdate(*model, heading, prior_mean, prior_covariance, z, 0.01);
    // Bias in the exact posterior's Mahalanobis norm; spread as the ratio of
    // the posteriors' geometric-mean standard deviations.
    auto bias = [&](const Eigen::Vector2d& mean) {
      return std::sqrt(NormalizedSquared(mean - exact.mean, exact.covariance));
    };
    auto spread = [&](const Eigen::Matrix2d& covariance) {
      return std::sqrt(std::sqrt(covariance.determinant() / exact.covariance.determinant()));
    };
    const double mode_offset = bias(exact.mode);
    const bool near_gaussian = mode_offset <= kBiasTolerance;
    near_gaussian_trials += near_gaussian;

    UkfIterationReport iteration;
    const auto iterated =
        ukf.IteratedUpdate(prior_mean, prior_covariance, z, model->observation_noise_covariance(),
                           measure_with(heading), residual, &iteration);
    UkfIterationReport single_iteration;
    const auto single =
        single_pass.IteratedUpdate(prior_mean, prior_covariance, z,
                                   model->observation_noise_covariance(), measure_with(heading),
                                   residual, &single_iteration);
    damped_trials += iteration.step_length < 1.0;
    std::printf("trial %d: exact posterior mode %.2f σ from its mean, Gaussian misplaces %.3f "
                "(%s); nonlinearity %.1f, %d relinearizations (%s, step length %.3g); bias "
                "iterated %.3f, single %.3f; spread ratio iterated %.3f, single %.3f; log Λ − log "
                "p(z) iterated %.3f, single %.3f\n",
                trial, mode_offset, exact.misplaced_mass,
                near_gaussian ? "near-Gaussian" : "not near-Gaussian", iteration.nonlinearity,
                iteration.relinearizations, iteration.converged ? "converged" : "not converged",
                iteration.step_length, bias(iterated.mean), bias(single.mean),
                spread(iterated.covariance), spread(single.covariance),
                iterated.log_likelihood - exact.log_marginal,
                single.log_likelihood - exact.log_marginal);
    EXPECT_GE(iteration.relinearizations, 1) << "trial " << trial;
    EXPECT_TRUE(iteration.converged) << "trial " << trial;
    EXPECT_EQ(single_iteration.relinearizations, 0) << "trial " << trial;
    EXPECT_EQ(iterated.repairs, 0) << "trial " << trial;
    // Measured (near-Gaussian trials): bias 0.07–0.38, spread 0.97–1.01,
    // |log Λ − log p(z)| ≤ 0.031; trial 0: 0.62, 0.90, 0.047.
    EXPECT_NEAR(iterated.log_likelihood, exact.log_marginal, 0.15) << "trial " << trial;
    if (near_gaussian) {
      EXPECT_LE(bias(iterated.mean), kBiasTolerance) << "trial " << trial;
      EXPECT_NEAR(spread(iterated.covariance), 1.0, 0.1) << "trial " << trial;
    } else {
      EXPECT_LE(bias(iterated.mean), 1.0) << "trial " << trial;
      EXPECT_GE(spread(iterated.covariance), 0.8) << "trial " << trial;
      EXPECT_LE(spread(iterated.covariance), 1.25) << "trial " << trial;
    }
    single_bias_sum += bias(single.mean);
    single_likelihood_error_sum += std::abs(single.log_likelihood - exact.log_marginal);
    single_min_spread = std::min(single_min_spread, spread(single.covariance));
  }
  // The original tolerances must still carry most of the test, and the
  // damping must have been exercised (trial 0 oscillates without it).
  EXPECT_GE(near_gaussian_trials, 4);
  EXPECT_GE(damped_trials, 1);
  // The single pass, measured: bias 2.5 on average, spread 1.32–2.74,
  // |log Λ − log p(z)| 1.6 on average.
  EXPECT_GE(single_bias_sum / trials, 0.8);
  EXPECT_GE(single_min_spread, 1.25);
  EXPECT_GE(single_likelihood_error_sum / trials, 0.8);
}

// Forced iteration keeps what the single pass keeps: a bearing across the
// ±π cut gives the short-way innovation, and an indefinite prior covariance
// is repaired and counted, never NaN.
TEST(UkfTest, IteratedUpdateWrapsBearingsAndRepairsCovariances) {
  UkfOptions forced;
  forced.relinearization_trigger = 0.0;
  const UnscentedKalmanFilter<2> ukf(forced);

  LocalizationOptions options;
  options.landmarks = {Eigen::Vector2d(-10.0, 0.0)};
  auto model = LocalizationModel::Create(options);
  ASSERT_TRUE(model.ok()) << model.status();
  const LocalizationModel::PiState heading(0.0);
  const Eigen::Vector2d mean(0.0, -0.02);
  ObservationVector z(2);
  z << 10.0, WrapAngle(-kPi + 0.01);
  UkfIterationReport wrapped_iteration;
  const auto wrapped = ukf.IteratedUpdate(
      mean, 0.01 * Eigen::Matrix2d::Identity(), z, model->observation_noise_covariance(),
      [&](const Eigen::Vector2d& alpha) { return model->Measure(heading, alpha); },
      [&](const ObservationVector& a, const ObservationVector& b) {
        return model->ObservationResidual(a, b);
      },
      &wrapped_iteration);
  EXPECT_GE(wrapped_iteration.relinearizations, 1);
  EXPECT_LT(std::abs(wrapped.innovation(1)), 0.05);
  EXPECT_LT((wrapped.mean - mean).norm(), 0.2);
  EXPECT_TRUE(std::isfinite(wrapped.log_likelihood));

  Eigen::Matrix2d indefinite;
  indefinite << 1.0, 2.0, 2.0, 1.0;
  ObservationVector y(2);
  y << 0.3, -0.1;
  UkfIterationReport repaired_iteration;
  const auto repaired = ukf.IteratedUpdate(
      Eigen::Vector2d::Zero(), indefinite, y, 0.1 * ObservationMatrix::Identity(2, 2),
      [](const Eigen::Vector2d& x) {
        return ObservationVector(Eigen::Vector2d(x(0) + 0.1 * x(1) * x(1), std::sin(x(1))));
      },
      [](const ObservationVector& a, const ObservationVector& b) {
        return ObservationVector(a - b);
      },
      &repaired_iteration);
  EXPECT_GE(repaired_iteration.relinearizations, 1);
  EXPECT_GE(repaired.repairs, 1);
  EXPECT_TRUE(repaired.mean.allFinite());
  EXPECT_TRUE(repaired.covariance.allFinite());
  EXPECT_EQ(Eigen::LLT<Eigen::Matrix2d>(repaired.covariance).info(), Eigen::Success);
  EXPECT_TRUE(std::isfinite(repaired.log_likelihood));
}

TEST(UkfTest, ValidateRejectsBadRelinearizationOptions) {
  auto message = [](const UkfOptions& options) {
    const absl::Status status = options.Validate(2);
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
    return std::string(status.message());
  };
  UkfOptions options;
  EXPECT_TRUE(options.Validate(2).ok());
  options.max_relinearizations = 0;
  EXPECT_TRUE(options.Validate(2).ok());
  options.relinearization_trigger = 0.0;
  EXPECT_TRUE(options.Validate(2).ok());

  options = UkfOptions();
  options.max_relinearizations = -1;
  EXPECT_EQ(message(options).rfind("ukf.max_relinearizations:", 0), 0u);
  options.max_relinearizations = UkfOptions::kMaxRelinearizations + 1;
  EXPECT_EQ(message(options).rfind("ukf.max_relinearizations:", 0), 0u);
  options = UkfOptions();
  options.relinearization_trigger = -0.5;
  EXPECT_EQ(message(options).rfind("ukf.relinearization_trigger:", 0), 0u);
  options.relinearization_trigger = NAN;
  EXPECT_EQ(message(options).rfind("ukf.relinearization_trigger:", 0), 0u);
  options = UkfOptions();
  options.relinearization_tolerance = 0.0;
  EXPECT_EQ(message(options).rfind("ukf.relinearization_tolerance:", 0), 0u);
  options.relinearization_tolerance = INFINITY;
  EXPECT_EQ(message(options).rfind("ukf.relinearization_tolerance:", 0), 0u);
}

}  // namespace
}  // namespace rbplan
