#include "core/filters/ukf.h"

#include <cmath>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "core/math/angles.h"
#include "core/math/rng.h"
#include "core/models/localization_model.h"

namespace rbplan {
namespace {

// The reference: the textbook Kalman filter written with dynamic matrices and
// an explicit inverse, sharing no code with the UKF.
struct KalmanReference {
  Eigen::VectorXd mean;
  Eigen::MatrixXd covariance;
  double log_likelihood = 0.0;

  void Predict(const Eigen::MatrixXd& f, const Eigen::VectorXd& b, const Eigen::MatrixXd& q) {
    mean = f * mean + b;
    covariance = f * covariance * f.transpose() + q;
  }
  void Update(const Eigen::MatrixXd& h, const Eigen::MatrixXd& r, const Eigen::VectorXd& z) {
    const Eigen::MatrixXd s = h * covariance * h.transpose() + r;
    const Eigen::MatrixXd s_inv = s.inverse();
    const Eigen::MatrixXd k = covariance * h.transpose() * s_inv;
    const Eigen::VectorXd innovation = z - h * mean;
    mean += k * innovation;
    covariance = (Eigen::MatrixXd::Identity(mean.size(), mean.size()) - k * h) * covariance;
    log_likelihood = -0.5 * (innovation.dot(s_inv * innovation) + std::log(s.determinant()) +
                             z.size() * std::log(2.0 * M_PI));
  }
};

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

}  // namespace
}  // namespace rbplan
