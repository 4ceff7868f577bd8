#ifndef RBPLAN_TESTS_CORE_FILTER_REFERENCES_H_
#define RBPLAN_TESTS_CORE_FILTER_REFERENCES_H_

// Independent references for the filter tests (ukf_test, rb_particle_test,
// rb_particle_filter_test).

#include <cmath>
#include <cstddef>
#include <vector>

#include <Eigen/Dense>

#include "core/filters/ukf.h"
#include "core/models/localization/localization_model.h"

namespace rbplan::testing {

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

// Which measurement update of the UKF the reference runs: the single-pass
// Update (Algorithm 1, line 3) or the RBPF's IteratedUpdate.
enum class ReferenceUkfUpdate { kSinglePass, kIterated };

// The one UKF that an RBPF of a known heading is: with no initial heading
// spread and only straight-line actions (θ' = θ), every particle carries the
// same Gaussian, so every particle's AnalytUpd (Algorithm 1, line 3: the
// Kalman predict, then the measurement update) is one run-time-sized UKF
// through the model's Measure and ObservationResidual, from the initial
// position prior. Element k is the posterior after actions[k] and
// observations[k], with its innovation likelihood Λ (lines 3–4), the RBPF's
// log marginal likelihood at that step.
inline std::vector<UkfUpdateResult<2>> KnownHeadingUkfReference(
    const LocalizationModel& model, const LocalizationOptions& options,
    const std::vector<int>& actions, const std::vector<ObservationVector>& observations,
    ReferenceUkfUpdate update) {
  const UnscentedKalmanFilter<2> ukf;
  const LocalizationModel::PiState heading(options.initial_heading_mean);
  Eigen::Vector2d mean = options.initial_position_mean;
  Eigen::Matrix2d covariance = options.initial_position_covariance;
  const auto measure = [&](const Eigen::Vector2d& alpha) { return model.Measure(heading, alpha); };
  const auto residual = [&](const ObservationVector& a, const ObservationVector& b) {
    return model.ObservationResidual(a, b);
  };
  std::vector<UkfUpdateResult<2>> references;
  for (size_t k = 0; k < actions.size(); ++k) {
    KalmanPredict(model.TractableTransition(heading, heading, actions[k]), mean, covariance);
    references.push_back(
        update == ReferenceUkfUpdate::kIterated
            ? ukf.IteratedUpdate(mean, covariance, observations[k],
                                 model.observation_noise_covariance(), measure, residual)
            : ukf.Update(mean, covariance, observations[k], model.observation_noise_covariance(),
                         measure, residual));
    mean = references.back().mean;
    covariance = references.back().covariance;
  }
  return references;
}

}  // namespace rbplan::testing

#endif  // RBPLAN_TESTS_CORE_FILTER_REFERENCES_H_
