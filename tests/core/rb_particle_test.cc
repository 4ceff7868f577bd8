// The RBPF's fixed-size observation paths (J = 3, 4, 8 landmarks, observation
// lengths 6, 8, 16) against independent references: Eigen's LLT and LDLT for
// the small factorizations, the run-time-sized UKF path (CorrectRbParticle,
// Eigen's LLT and triangular solves, the model's Measure and
// ObservationResidual) for the particle update, the exact Kalman filter for
// a linear measurement, and the single run-time-sized UKF for a whole RBPF of
// a known heading.
#include "core/filters/rb_particle.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "core/filters/rb_particle_filter.h"
#include "core/filters/small_cholesky.h"
#include "core/filters/ukf.h"
#include "core/math/rng.h"
#include "core/models/localization/localization_model.h"
#include "tests/core/filter_references.h"
#include "tests/core/trajectory_fixture.h"

namespace rbplan {
namespace {

using Model = LocalizationModel;

// The canonical scenario with J landmarks: the default four without the last
// one (J = 3), or with four more around the drive (J = 8), as in
// bench/belief_update.cc; J = 5 has no fixed-size path.
LocalizationOptions ScenarioWithLandmarks(int landmarks) {
  LocalizationOptions options;
  if (landmarks == 3) options.landmarks.pop_back();
  const std::vector<Eigen::Vector2d> extra = {Eigen::Vector2d(5.0, -5.0),
                                              Eigen::Vector2d(-15.0, -5.0),
                                              Eigen::Vector2d(-5.0, -15.0),
                                              Eigen::Vector2d(0.0, 10.0)};
  for (int j = 4; j < landmarks; ++j) options.landmarks.push_back(extra[j - 4]);
  return options;
}

std::shared_ptr<const Model> MakeModel(const LocalizationOptions& options) {
  auto model = Model::Create(options);
  EXPECT_TRUE(model.ok()) << model.status();
  return std::make_shared<const Model>(*std::move(model));
}

// |a − b| ≤ tolerance · (1 + |b|): the two paths differ only in the order of
// their floating-point operations, which moves results by a few ulp of the
// quantities involved; 1e-9 leaves room for that and nothing else.
void ExpectClose(double a, double b, double tolerance, const char* what, int trial) {
  EXPECT_LE(std::abs(a - b), tolerance * (1.0 + std::abs(b)))
      << what << ": " << a << " vs " << b << " (trial " << trial << ")";
}

template <int Size>
Eigen::Matrix<double, Size, Size> RandomSpd(Rng& rng, double diagonal_boost) {
  Eigen::Matrix<double, Size, Size> a;
  for (int i = 0; i < Size; ++i) {
    for (int j = 0; j < Size; ++j) a(i, j) = rng.Normal();
  }
  return a * a.transpose() + diagonal_boost * Eigen::Matrix<double, Size, Size>::Identity();
}

template <int Size>
void CheckFactorizationsAgainstEigen() {
  Rng rng(100 + Size);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Matrix<double, Size, Size> a = RandomSpd<Size>(rng, 0.1);
    const Eigen::Matrix<double, Size, 3> b = Eigen::Matrix<double, Size, 3>::Random();

    const SmallCholesky<Size> cholesky(a);
    const Eigen::LLT<Eigen::Matrix<double, Size, Size>> llt(a);
    ASSERT_EQ(cholesky.info(), Eigen::Success);
    const Eigen::Matrix<double, Size, Size> l = cholesky.matrixL();
    const Eigen::Matrix<double, Size, Size> l_reference = llt.matrixL();
    EXPECT_LE((l - l_reference).norm(), 1e-12 * l_reference.norm()) << "trial " << trial;
    Eigen::Matrix<double, Size, 3> x = b;
    cholesky.SolveLowerInPlace(x);
    const Eigen::Matrix<double, Size, 3> x_reference = llt.matrixL().solve(b);
    EXPECT_LE((x - x_reference).norm(), 1e-10 * (1.0 + x_reference.norm())) << "trial " << trial;
    EXPECT_NEAR(std::log(cholesky.DiagonalProduct()), 0.5 * std::log(a.determinant()), 1e-9);

    // L D Lᵀ: S⁻¹ b = L⁻ᵀ D⁻¹ L⁻¹ b and det S against Eigen's LDLT.
    const SmallLdlt<Size> ldlt(a);
    ASSERT_EQ(ldlt.info(), Eigen::Success);
    Eigen::Matrix<double, Size, 3> y = b;
    ldlt.SolveUnitLowerInPlace(y);
    Eigen::Matrix<double, Size, 1> y_scaled = ldlt.inverse_pivots().asDiagonal() * y.col(0);
    const double quadratic = y.col(0).dot(y_scaled);
    const Eigen::Matrix<double, Size, 1> solved = a.ldlt().solve(b.col(0));
    EXPECT_NEAR(quadratic, b.col(0).dot(solved), 1e-9 * (1.0 + std::abs(quadratic)));
    EXPECT_NEAR(std::log(ldlt.PivotProduct()), std::log(a.determinant()), 1e-9);
    EXPECT_LE((ldlt.pivots().cwiseProduct(ldlt.inverse_pivots()).array() - 1.0).abs().maxCoeff(),
              1e-15);
  }
  // An indefinite matrix fails as Eigen's LLT does; NaN is not a failure but
  // propagates (so that a NaN update stays visibly NaN).
  Eigen::Matrix<double, Size, Size> indefinite = Eigen::Matrix<double, Size, Size>::Identity();
  indefinite(Size - 1, Size - 1) = -1.0;
  EXPECT_NE(SmallCholesky<Size>(indefinite).info(), Eigen::Success);
  EXPECT_NE(SmallLdlt<Size>(indefinite).info(), Eigen::Success);
  Eigen::Matrix<double, Size, Size> not_a_number = Eigen::Matrix<double, Size, Size>::Identity();
  not_a_number(0, 0) = std::nan("");
  const SmallLdlt<Size> nan_ldlt(not_a_number);
  EXPECT_EQ(nan_ldlt.info(), Eigen::Success);
  EXPECT_TRUE(std::isnan(nan_ldlt.PivotProduct()));
}

TEST(SmallFactorizationTest, AgreeWithEigen) {
  CheckFactorizationsAgainstEigen<2>();
  CheckFactorizationsAgainstEigen<6>();
  CheckFactorizationsAgainstEigen<8>();
  CheckFactorizationsAgainstEigen<16>();
}

// The fixed-size particle update against the run-time-sized one, over
// particles spread across the map: far from every landmark (single pass),
// and within a few metres of one with a wide prior (the iterated update
// re-linearizes), with headings of several turns (the model's heading wrap).
template <int M>
void CheckFixedSizeUpdateAgainstDynamic(int landmarks) {
  ASSERT_EQ(M, 2 * landmarks);
  const auto model = MakeModel(ScenarioWithLandmarks(landmarks));
  const UnscentedKalmanFilter<2> ukf;
  const ObservationMatrixOf<M> noise_covariance = model->observation_noise_covariance();
  Rng rng(31 + landmarks);
  int iterated = 0;
  int damped = 0;
  for (int trial = 0; trial < 400; ++trial) {
    RbParticle<Model> particle;
    const bool near_landmark = trial % 4 == 0;
    const Eigen::Vector2d landmark = model->options().landmarks[trial % landmarks];
    particle.mean = near_landmark ? Eigen::Vector2d(landmark + Eigen::Vector2d(rng.Normal(0.0, 1.5),
                                                                               rng.Normal(0.0, 1.5)))
                                  : Eigen::Vector2d(rng.Normal(-8.0, 6.0), rng.Normal(-8.0, 6.0));
    particle.covariance = RandomSpd<2>(rng, 0.05) * (near_landmark ? 1.0 : 0.3);
    particle.pi = Model::PiState(rng.Normal(0.0, 12.0));
    // The truth near the particle; its observation.
    const Model::State truth = Model::Compose(
        Model::PiState(particle.pi(0) + rng.Normal(0.0, 0.05)),
        particle.mean + Eigen::Vector2d(rng.Normal(0.0, 0.5), rng.Normal(0.0, 0.5)));
    const ObservationVector observation = model->SampleObservation(truth, rng);

    UkfIterationReport dynamic_iteration;
    const auto dynamic = CorrectRbParticle(*model, ukf, particle, observation, &dynamic_iteration);
    UkfIterationReport fixed_iteration;
    const UkfUpdateResult<2, M> fixed = CorrectRbParticleFixedSize<M>(
        *model, ukf, particle, ObservationVectorOf<M>(observation), noise_covariance,
        &fixed_iteration);

    EXPECT_EQ(fixed_iteration.relinearizations, dynamic_iteration.relinearizations)
        << "trial " << trial;
    // The damped iteration's decisions (halve the step, stop) are the same.
    EXPECT_EQ(fixed_iteration.step_length, dynamic_iteration.step_length) << "trial " << trial;
    EXPECT_EQ(fixed_iteration.converged, dynamic_iteration.converged) << "trial " << trial;
    damped += dynamic_iteration.step_length < 1.0;
    ExpectClose(fixed_iteration.nonlinearity, dynamic_iteration.nonlinearity, 1e-9,
                "nonlinearity", trial);
    iterated += dynamic_iteration.relinearizations > 0;
    EXPECT_EQ(fixed.repairs, dynamic.repairs) << "trial " << trial;
    for (int i = 0; i < 2; ++i) {
      ExpectClose(fixed.mean(i), dynamic.mean(i), 1e-9, "mean", trial);
      for (int j = 0; j < 2; ++j) {
        ExpectClose(fixed.covariance(i, j), dynamic.covariance(i, j), 1e-9, "covariance", trial);
      }
    }
    ExpectClose(fixed.log_likelihood, dynamic.log_likelihood, 1e-9, "log-likelihood", trial);
    ExpectClose(fixed.normalized_innovation_squared, dynamic.normalized_innovation_squared, 1e-9,
                "NIS", trial);
    ASSERT_EQ(fixed.innovation.size(), dynamic.innovation.size());
    for (int i = 0; i < M; ++i) {
      ExpectClose(fixed.innovation(i), dynamic.innovation(i), 1e-9, "innovation", trial);
    }
  }
  // Both regimes were exercised, and the damping of the iteration.
  std::printf("M %d: %d of 400 updates iterated, %d damped\n", M, iterated, damped);
  EXPECT_GE(iterated, 20);
  EXPECT_LE(iterated, 300);
  EXPECT_GE(damped, 1);
}

TEST(RbParticleTest, FixedSizeUpdateMatchesDynamicSizeAtThreeLandmarks) {
  CheckFixedSizeUpdateAgainstDynamic<6>(3);
}
TEST(RbParticleTest, FixedSizeUpdateMatchesDynamicSizeAtFourLandmarks) {
  CheckFixedSizeUpdateAgainstDynamic<8>(4);
}
TEST(RbParticleTest, FixedSizeUpdateMatchesDynamicSizeAtEightLandmarks) {
  CheckFixedSizeUpdateAgainstDynamic<16>(8);
}

// A linear h at a fixed M: the unscented update is exact, single pass and
// forced iteration alike, so both must equal the Kalman filter.
template <int M>
void CheckFixedSizeLinearUpdateIsExact() {
  UkfOptions forced;
  forced.relinearization_trigger = 0.0;
  const UnscentedKalmanFilter<2> single_pass;
  const UnscentedKalmanFilter<2> iterated(forced);
  Rng rng(7 + M);
  Eigen::Matrix<double, M, 2> h;
  for (int i = 0; i < M; ++i) h.row(i) << rng.Normal(), rng.Normal();
  const Eigen::Matrix<double, M, 1> offset = Eigen::Matrix<double, M, 1>::Random();
  Eigen::Matrix<double, M, M> r = Eigen::Matrix<double, M, M>::Zero();
  for (int i = 0; i < M; ++i) r(i, i) = 0.05 + 0.5 * (i % 3);
  r(1, 0) = r(0, 1) = 0.01;  // a correlated pair: R need not be diagonal
  auto measure = [&](const Eigen::Vector2d& x) { return Eigen::Matrix<double, M, 1>(h * x + offset); };
  auto residual = [](const auto& a, const auto& b) { return Eigen::Matrix<double, M, 1>(a - b); };
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector2d mean(rng.Normal(0.0, 3.0), rng.Normal(0.0, 3.0));
    const Eigen::Matrix2d covariance = RandomSpd<2>(rng, 0.1);
    Eigen::Matrix<double, M, 1> z;
    for (int i = 0; i < M; ++i) z(i) = rng.Normal(0.0, 3.0);
    testing::KalmanReference reference{mean, covariance};
    reference.Update(h, r, z - offset);
    UkfIterationReport report;
    const auto forced_result =
        iterated.IteratedUpdate<M>(mean, covariance, z, r, measure, residual, &report);
    EXPECT_GE(report.relinearizations, 1);
    for (const auto& result :
         {single_pass.Update<M>(mean, covariance, z, r, measure, residual), forced_result}) {
      for (int i = 0; i < 2; ++i) {
        EXPECT_NEAR(result.mean(i), reference.mean(i), 1e-9) << "M " << M << " trial " << trial;
        for (int j = 0; j < 2; ++j) {
          EXPECT_NEAR(result.covariance(i, j), reference.covariance(i, j), 1e-9)
              << "M " << M << " trial " << trial;
        }
      }
      EXPECT_NEAR(result.log_likelihood, reference.log_likelihood, 1e-9)
          << "M " << M << " trial " << trial;
      EXPECT_EQ(result.repairs, 0);
    }
  }
}

TEST(RbParticleTest, FixedSizeLinearUpdateEqualsExactKalmanFilter) {
  CheckFixedSizeLinearUpdateIsExact<6>();
  CheckFixedSizeLinearUpdateIsExact<8>();
  CheckFixedSizeLinearUpdateIsExact<16>();
}

// The whole filter at each J (the fixed-size paths and J = 5, the run-time
// fallback): with the heading known, every particle is the same UKF, which
// the run-time-sized Update through the model's Measure must reproduce; and
// the same seed gives the same belief bit for bit.
class RbpfLandmarkCountTest : public ::testing::TestWithParam<int> {};

TEST_P(RbpfLandmarkCountTest, KnownHeadingEqualsSingleDynamicSizeUkf) {
  LocalizationOptions options = ScenarioWithLandmarks(GetParam());
  ASSERT_EQ(static_cast<int>(options.landmarks.size()), GetParam());
  options.initial_heading_stddev = 0.0;
  const auto model = MakeModel(options);
  const std::vector<int> actions = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0};
  const auto trajectory = testing::SimulateTrajectory(*model, actions, 21);
  RbpfOptions filter_options;
  filter_options.num_particles = 20;
  auto rbpf = *RbParticleFilter<Model>::Create(model, filter_options, 4);
  auto twin = *RbParticleFilter<Model>::Create(model, filter_options, 4);

  const auto references =
      testing::KnownHeadingUkfReference(*model, options, actions, trajectory.observations,
                                        testing::ReferenceUkfUpdate::kIterated);
  for (size_t k = 0; k < actions.size(); ++k) {
    const auto& reference = references[k];
    const Eigen::Vector2d& mean = reference.mean;
    const Eigen::Matrix2d& covariance = reference.covariance;

    const auto report = rbpf.Update(actions[k], trajectory.observations[k]);
    ASSERT_TRUE(report.ok()) << report.status();
    EXPECT_NEAR(report->log_marginal_likelihood, reference.log_likelihood, 1e-9) << "step " << k;
    for (const auto& particle : rbpf.particles()) {
      for (int i = 0; i < 2; ++i) {
        EXPECT_NEAR(particle.mean(i), mean(i), 1e-9) << "step " << k;
        for (int j = 0; j < 2; ++j) {
          EXPECT_NEAR(particle.covariance(i, j), covariance(i, j), 1e-9) << "step " << k;
        }
      }
    }
    ASSERT_TRUE(twin.Update(actions[k], trajectory.observations[k]).ok());
  }
  // Determinism: a second filter of the same seed holds the same numbers.
  const FilterSnapshot a = rbpf.Snapshot();
  const FilterSnapshot b = twin.Snapshot();
  EXPECT_EQ(a.means, b.means);
  EXPECT_EQ(a.covariances, b.covariances);
  EXPECT_EQ(a.log_weights, b.log_weights);
}

INSTANTIATE_TEST_SUITE_P(LandmarkCounts, RbpfLandmarkCountTest, ::testing::Values(3, 4, 5, 8));

}  // namespace
}  // namespace rbplan
