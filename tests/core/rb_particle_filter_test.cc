#include "core/filters/rb_particle_filter.h"

#include <cmath>
#include <cstring>
#include <algorithm>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "core/filters/diagnostics.h"
#include "core/filters/sir_particle_filter.h"
#include "core/models/localization/localization_model.h"
#include "tests/core/filter_references.h"
#include "tests/core/trajectory_fixture.h"

namespace rbplan {
namespace {

using testing::CanonicalActionSequence;
using testing::SimulateTrajectory;
using Model = LocalizationModel;

std::shared_ptr<const Model> MakeModel(const LocalizationOptions& options = {}) {
  auto model = Model::Create(options);
  EXPECT_TRUE(model.ok()) << model.status();
  return std::make_shared<const Model>(*std::move(model));
}

RbParticleFilter<Model> MakeRbpf(std::shared_ptr<const Model> model, int particles,
                                 uint64_t seed) {
  RbpfOptions options;
  options.num_particles = particles;
  auto filter = RbParticleFilter<Model>::Create(std::move(model), options, seed);
  EXPECT_TRUE(filter.ok()) << filter.status();
  return *std::move(filter);
}

// With the heading known exactly (no initial spread, only straight-line
// actions so θ' = θ), every particle carries the same Gaussian: the RBPF must
// be a single UKF, and its log marginal likelihood the UKF's.
TEST(RbParticleFilterTest, KnownHeadingEqualsSingleUkf) {
  LocalizationOptions options;
  options.initial_heading_stddev = 0.0;
  const auto model = MakeModel(options);
  const std::vector<int> actions = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0};
  const auto trajectory = SimulateTrajectory(*model, actions, 21);
  auto rbpf = MakeRbpf(model, 50, 4);

  const Model::PiState heading(options.initial_heading_mean);
  const auto references =
      testing::KnownHeadingUkfReference(*model, options, actions, trajectory.observations,
                                        testing::ReferenceUkfUpdate::kSinglePass);
  for (size_t k = 0; k < actions.size(); ++k) {
    const auto& reference = references[k];
    const Eigen::Vector2d& mean = reference.mean;
    const Eigen::Matrix2d& covariance = reference.covariance;

    const auto report = rbpf.Update(actions[k], trajectory.observations[k]);
    ASSERT_TRUE(report.ok()) << report.status();
    EXPECT_NEAR(report->log_marginal_likelihood, reference.log_likelihood, 1e-9);
    EXPECT_NEAR(report->normalized_ess, 1.0, 1e-12);
    EXPECT_FALSE(report->resampled);
    const auto moments = rbpf.AlphaMoments();
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(moments.mean(i), mean(i), 1e-9);
      for (int j = 0; j < 2; ++j) EXPECT_NEAR(moments.covariance(i, j), covariance(i, j), 1e-9);
    }
    for (const auto& particle : rbpf.particles()) {
      EXPECT_EQ(particle.pi(0), heading(0));
    }
  }
}

// A zero process-noise floor (allowed, docs/API.md): with no control noise
// either, Q = 0 for every action, turning in place included, and the RBPF of
// a known heading must still be the exact single UKF — its covariance
// positive definite at every step, though the predict adds nothing.
TEST(RbParticleFilterTest, ZeroNoiseFloorStaysTheExactSingleUkf) {
  LocalizationOptions options;
  options.initial_heading_stddev = 0.0;
  options.process_noise_floor = 0.0;
  options.control_noise_variance = 0.0;
  const auto model = MakeModel(options);
  const std::vector<int> actions = {2, 2, 0, 3, 0, 0, 2, 0, 2, 2, 0, 0};  // v = 0 on the turns
  const auto trajectory = SimulateTrajectory(*model, actions, 23);
  auto rbpf = MakeRbpf(model, 20, 5);

  const UnscentedKalmanFilter<2> ukf;
  Model::PiState heading(options.initial_heading_mean);
  Eigen::Vector2d mean = options.initial_position_mean;
  Eigen::Matrix2d covariance = options.initial_position_covariance;
  for (size_t k = 0; k < actions.size(); ++k) {
    const Model::PiState next(heading(0) + options.dt * model->action(actions[k]).turn_rate *
                                               options.control_noise_mean(1));
    const auto transition = model->TractableTransition(heading, next, actions[k]);
    EXPECT_EQ(transition.Q.norm(), 0.0);
    KalmanPredict(transition, mean, covariance);
    heading = next;
    const auto reference = ukf.Update(
        mean, covariance, trajectory.observations[k], model->observation_noise_covariance(),
        [&](const Eigen::Vector2d& alpha) { return model->Measure(heading, alpha); },
        [&](const ObservationVector& a, const ObservationVector& b) {
          return model->ObservationResidual(a, b);
        });
    mean = reference.mean;
    covariance = reference.covariance;

    const auto report = rbpf.Update(actions[k], trajectory.observations[k]);
    ASSERT_TRUE(report.ok()) << report.status();
    EXPECT_EQ(report->covariance_repairs, 0);
    EXPECT_NEAR(report->log_marginal_likelihood, reference.log_likelihood, 1e-9);
    for (const auto& particle : rbpf.particles()) {
      EXPECT_NEAR(particle.pi(0), heading(0), 1e-12);
      for (int i = 0; i < 2; ++i) EXPECT_NEAR(particle.mean(i), mean(i), 1e-9);
      EXPECT_EQ(Eigen::LLT<Eigen::Matrix2d>(particle.covariance).info(), Eigen::Success);
    }
  }
}

struct PosteriorEstimate {
  Eigen::Vector3d mean;
  Eigen::Matrix3d covariance;
};

template <typename Filter>
PosteriorEstimate RunFilter(Filter& filter, const testing::Trajectory<Model>& trajectory,
                            double* mean_ess = nullptr) {
  double ess_sum = 0.0;
  for (size_t k = 0; k < trajectory.actions.size(); ++k) {
    const auto report = filter.Update(trajectory.actions[k], trajectory.observations[k]);
    EXPECT_TRUE(report.ok()) << report.status();
    EXPECT_FALSE(report->recovered);
    ess_sum += report->normalized_ess;
  }
  if (mean_ess != nullptr) *mean_ess = ess_sum / trajectory.actions.size();
  const auto moments = filter.Moments();
  return {moments.mean, moments.covariance};
}

// The posterior mean of each filter on a fixed observation sequence must
// agree with a very-many-particle reference within Monte Carlo error. Two
// references of different kinds (a 20,000-particle RBPF and a 400,000-particle
// SIRPF) must first agree with each other.
TEST(RbParticleFilterTest, PosteriorMeansMatchManyParticleReferences) {
  const auto model = MakeModel();
  const auto trajectory = SimulateTrajectory(*model, CanonicalActionSequence(10), 77);

  auto rb_reference_filter = MakeRbpf(model, 20000, 1);
  const PosteriorEstimate rb_reference = RunFilter(rb_reference_filter, trajectory);
  SirpfOptions sir_options;
  sir_options.num_particles = 400000;
  auto sir_reference_filter = *SirParticleFilter<Model>::Create(model, sir_options, 2);
  const PosteriorEstimate sir_reference = RunFilter(sir_reference_filter, trajectory);

  // Tolerance: k standard errors of an N-particle estimate of the posterior
  // mean, sqrt(Var / N_eff), with N_eff a conservative fraction of N (the
  // resampling threshold) to cover the variance that resampling adds.
  auto tolerance = [&](int axis, int particles) {
    return 6.0 * std::sqrt(rb_reference.covariance(axis, axis) / (0.5 * particles));
  };
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(rb_reference.mean(axis), sir_reference.mean(axis),
                tolerance(axis, 20000) + tolerance(axis, 400000))
        << "axis " << axis;
  }

  for (uint64_t seed : {11, 12, 13}) {
    auto rbpf = MakeRbpf(model, 1000, seed);
    const PosteriorEstimate rb = RunFilter(rbpf, trajectory);
    SirpfOptions options;
    options.num_particles = 20000;
    auto sirpf = *SirParticleFilter<Model>::Create(model, options, seed);
    const PosteriorEstimate sir = RunFilter(sirpf, trajectory);
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_NEAR(rb.mean(axis), rb_reference.mean(axis),
                  tolerance(axis, 1000) + tolerance(axis, 20000))
          << "RBPF axis " << axis << " seed " << seed;
      EXPECT_NEAR(sir.mean(axis), sir_reference.mean(axis),
                  tolerance(axis, 20000) + tolerance(axis, 400000))
          << "SIRPF axis " << axis << " seed " << seed;
    }
  }
}

// The paper's Figure 3 claim: the RBPF with 100 particles keeps a higher
// normalized ESS than the SIRPF with 1,000, averaged over many runs.
TEST(RbParticleFilterTest, Rbpf100KeepsHigherEssThanSirpf1000) {
  const auto model = MakeModel();
  double rb_total = 0.0;
  double sir_total = 0.0;
  const int runs = 30;
  for (int run = 0; run < runs; ++run) {
    const auto trajectory = SimulateTrajectory(*model, CanonicalActionSequence(30), 1000 + run);
    auto rbpf = MakeRbpf(model, 100, 2000 + run);
    SirpfOptions options;
    options.num_particles = 1000;
    auto sirpf = *SirParticleFilter<Model>::Create(model, options, 3000 + run);
    double rb_ess = 0.0;
    double sir_ess = 0.0;
    RunFilter(rbpf, trajectory, &rb_ess);
    RunFilter(sirpf, trajectory, &sir_ess);
    rb_total += rb_ess;
    sir_total += sir_ess;
  }
  const double rb_mean = rb_total / runs;
  const double sir_mean = sir_total / runs;
  std::printf("mean normalized ESS: RBPF-100 %.3f, SIRPF-1000 %.3f\n", rb_mean, sir_mean);
  EXPECT_GT(rb_mean, sir_mean);
}

// Average position NEES over 60 independent runs must fall inside two-sided
// χ² bounds at each checked step: the RBPF's Gaussian mixture is neither
// over- nor under-confident. Four steps are checked, so each gets the
// Bonferroni level 1 − 0.05/4 and a consistent filter fails the test with
// probability at most 5 % (with 95 % per step it failed about one seed in
// five: the normal sampler's change in issue 16 drew such a seed, step 5 at
// 1.494 against 1.526).
TEST(RbParticleFilterTest, PositionNeesInsideChiSquareBounds) {
  const auto model = MakeModel();
  const int runs = 60;
  const std::vector<int> checked_steps = {1, 5, 10, 20};
  std::vector<double> nees_sum(checked_steps.size(), 0.0);
  for (int run = 0; run < runs; ++run) {
    const auto trajectory = SimulateTrajectory(*model, CanonicalActionSequence(20), 500 + run);
    auto rbpf = MakeRbpf(model, 100, 900 + run);
    size_t next_check = 0;
    for (int k = 0; k < 20; ++k) {
      ASSERT_TRUE(rbpf.Update(trajectory.actions[k], trajectory.observations[k]).ok());
      if (next_check < checked_steps.size() && k + 1 == checked_steps[next_check]) {
        const auto moments = rbpf.AlphaMoments();
        const Eigen::Vector2d error =
            Model::AlphaPart(trajectory.states[k + 1]) - moments.mean;
        nees_sum[next_check] += NormalizedErrorSquared(error, moments.covariance);
        ++next_check;
      }
    }
  }
  const double level = 1.0 - 0.05 / checked_steps.size();
  const ChiSquareBounds bounds = AverageNeesBounds(2, runs, level);
  for (size_t i = 0; i < checked_steps.size(); ++i) {
    const double average = nees_sum[i] / runs;
    std::printf("step %d: average position NEES %.3f, %.2f%% bounds [%.3f, %.3f]\n",
                checked_steps[i], average, 100.0 * level, bounds.lower, bounds.upper);
    EXPECT_GE(average, bounds.lower) << "step " << checked_steps[i];
    EXPECT_LE(average, bounds.upper) << "step " << checked_steps[i];
  }
}

template <typename Filter>
void ExpectSameBelief(const Filter& a, const Filter& b) {
  ASSERT_EQ(a.num_particles(), b.num_particles());
  EXPECT_EQ(a.step(), b.step());
  for (int i = 0; i < a.num_particles(); ++i) {
    EXPECT_EQ(a.weights()[i], b.weights()[i]);
    const auto& pa = a.particles()[i];
    const auto& pb = b.particles()[i];
    EXPECT_EQ(pa.pi, pb.pi);
    EXPECT_EQ(pa.mean, pb.mean);
    EXPECT_EQ(pa.covariance, pb.covariance);
  }
}

TEST(RbParticleFilterTest, BadInputIsRejectedAndChangesNothing) {
  const auto model = MakeModel();
  const auto trajectory = SimulateTrajectory(*model, CanonicalActionSequence(3), 5);
  auto rbpf = MakeRbpf(model, 64, 9);
  ASSERT_TRUE(rbpf.Update(trajectory.actions[0], trajectory.observations[0]).ok());
  const RbParticleFilter<Model> before = rbpf;

  ObservationVector bad = trajectory.observations[1];
  bad(3) = std::nan("");
  auto result = rbpf.Update(0, bad);
  EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(result.status().message().find("observation[3]"), std::string::npos);
  bad(3) = INFINITY;
  EXPECT_EQ(rbpf.Update(0, bad).status().code(), absl::StatusCode::kInvalidArgument);
  ObservationVector short_observation = trajectory.observations[1].head(6);
  result = rbpf.Update(0, short_observation);
  EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(result.status().message().find("expected 8"), std::string::npos);
  EXPECT_EQ(rbpf.Update(6, trajectory.observations[1]).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(rbpf.Update(-1, trajectory.observations[1]).status().code(),
            absl::StatusCode::kInvalidArgument);
  ExpectSameBelief(rbpf, before);
}

TEST(RbParticleFilterTest, WildlyUnlikelyObservationRecoversWithoutNan) {
  const auto model = MakeModel();
  const auto trajectory = SimulateTrajectory(*model, CanonicalActionSequence(4), 8);
  auto rbpf = MakeRbpf(model, 100, 3);
  ASSERT_TRUE(rbpf.Update(trajectory.actions[0], trajectory.observations[0]).ok());

  // Ranges of 1e200 m: every particle's likelihood underflows to zero.
  ObservationVector absurd = trajectory.observations[1];
  for (int i = 0; i < absurd.size(); i += 2) absurd(i) = 1e200;
  auto report = rbpf.Update(trajectory.actions[1], absurd);
  ASSERT_TRUE(report.ok()) << report.status();
  EXPECT_TRUE(report->recovered);
  EXPECT_FALSE(std::isfinite(report->log_marginal_likelihood));
  auto moments = rbpf.Moments();
  EXPECT_TRUE(moments.mean.allFinite());
  EXPECT_TRUE(moments.covariance.allFinite());
  for (double w : rbpf.weights()) EXPECT_DOUBLE_EQ(w, 1.0 / 100);

  // Merely very unlikely (30 m off on every range): a normal update, finite.
  ObservationVector unlikely = trajectory.observations[2];
  for (int i = 0; i < unlikely.size(); i += 2) unlikely(i) += 30.0;
  report = rbpf.Update(trajectory.actions[2], unlikely);
  ASSERT_TRUE(report.ok());
  EXPECT_FALSE(report->recovered);
  moments = rbpf.Moments();
  EXPECT_TRUE(moments.mean.allFinite());
  EXPECT_TRUE(moments.covariance.allFinite());
  for (double w : rbpf.weights()) EXPECT_TRUE(std::isfinite(w));

  // And the filter carries on with ordinary observations.
  report = rbpf.Update(trajectory.actions[3], trajectory.observations[3]);
  ASSERT_TRUE(report.ok());
  EXPECT_TRUE(rbpf.Moments().mean.allFinite());
}

TEST(RbParticleFilterTest, SameSeedSameBeliefBitForBit) {
  const auto model = MakeModel();
  const auto trajectory = SimulateTrajectory(*model, CanonicalActionSequence(15), 31);
  auto a = MakeRbpf(model, 200, 42);
  auto b = MakeRbpf(model, 200, 42);
  auto c = MakeRbpf(model, 200, 43);
  for (size_t k = 0; k < trajectory.actions.size(); ++k) {
    ASSERT_TRUE(a.Update(trajectory.actions[k], trajectory.observations[k]).ok());
    ASSERT_TRUE(b.Update(trajectory.actions[k], trajectory.observations[k]).ok());
    ASSERT_TRUE(c.Update(trajectory.actions[k], trajectory.observations[k]).ok());
  }
  ExpectSameBelief(a, b);
  EXPECT_NE(a.particles()[0].pi, c.particles()[0].pi);
}

// The near-landmark map of issue 10 (item 8): the canonical scenario with
// the first landmark about one prior standard deviation from the start, where
// the bearing to it is strongly nonlinear over the prior N((−10, −10), I).
LocalizationOptions NearLandmarkOptions() {
  LocalizationOptions options;
  options.landmarks = {Eigen::Vector2d(-10.5, -9.0), Eigen::Vector2d(0.0, -10.0),
                       Eigen::Vector2d(5.0, 5.0), Eigen::Vector2d(-5.0, 5.0)};
  options.obstacles.clear();
  return options;
}

// The first posterior p(s_1 | a_0, o_0) by self-normalized importance sampling
// of the prior: s_0 from the initial distribution, s_1 from the transition,
// weight p(o_0 | s_1). Exact in the limit and independent of the UKF.
struct ImportanceSampledPosterior {
  Eigen::Vector3d mean;
  Eigen::Matrix3d covariance;
  double ess = 0.0;  // Kish effective sample size Σw² / Σw² (unnormalized)
};

ImportanceSampledPosterior FirstPosteriorByImportanceSampling(const Model& model, int action,
                                                              const ObservationVector& o,
                                                              int samples, uint64_t seed) {
  Rng rng(seed);
  std::vector<Eigen::Vector3d> states(samples);
  std::vector<double> log_weights(samples);
  for (int i = 0; i < samples; ++i) {
    states[i] = model.SampleTransition(model.SampleInitialState(rng), action, rng);
    log_weights[i] = model.ObservationLogLikelihood(o, states[i]);
  }
  std::vector<double> weights;
  NormalizeLogWeights(log_weights, &weights);
  ImportanceSampledPosterior posterior;
  posterior.mean.setZero();
  double sum_squares = 0.0;
  for (int i = 0; i < samples; ++i) {
    posterior.mean += weights[i] * states[i];
    sum_squares += weights[i] * weights[i];
  }
  posterior.covariance.setZero();
  for (int i = 0; i < samples; ++i) {
    const Eigen::Vector3d d = states[i] - posterior.mean;
    posterior.covariance += weights[i] * d * d.transpose();
  }
  posterior.ess = 1.0 / sum_squares;
  return posterior;
}

struct FirstPosteriorError {
  double bias = 0.0;          // max over ξ, η of |mean − reference| / reference std
  double spread_error = 0.0;  // max over ξ, η of |log(std / reference std)|
  double worst_ratio = 1.0;   // the std ratio that gave spread_error
};

FirstPosteriorError CompareFirstPosterior(const Eigen::Vector3d& mean,
                                          const Eigen::Matrix3d& covariance,
                                          const ImportanceSampledPosterior& reference) {
  FirstPosteriorError error;
  for (int axis = 0; axis < 2; ++axis) {
    const double reference_std = std::sqrt(reference.covariance(axis, axis));
    const double ratio = std::sqrt(covariance(axis, axis)) / reference_std;
    error.bias = std::max(error.bias, std::abs(mean(axis) - reference.mean(axis)) / reference_std);
    if (std::abs(std::log(ratio)) > error.spread_error) {
      error.spread_error = std::abs(std::log(ratio));
      error.worst_ratio = ratio;
    }
  }
  return error;
}

// Issue 10 (item 8): on the near-landmark map the single-pass UKF update
// linearizes the bearing to the near landmark over the wide prior, and the
// RBPF's first posterior comes out about a posterior standard deviation off
// and about twice too wide. With the default (iterated) update it must agree
// with an importance-sampling reference of 2,000,000 samples or more over eight seeded
// true starts; with the iteration off it must not, so that the test can tell
// them apart.
//
// Tolerances: the reference's Monte Carlo error is at most σ/sqrt(ESS) with
// ESS >= 2000 (asserted), under 0.03 σ; the 4,000-particle RBPF's own under
// about 0.06 σ. What is left is the Gaussian approximation of each particle's
// posterior, measured at 0.1–0.3 σ (bias) and 0.92–1.06 (spread ratio) per
// seed; the bounds below give that some room and stay far from the single
// pass (1.2 σ mean bias, 1.3–2.9 worst spread ratio).
TEST(RbParticleFilterTest, NearLandmarkFirstPosteriorMatchesImportanceSampling) {
  const auto model = MakeModel(NearLandmarkOptions());
  const int action = CanonicalActionSequence(1)[0];
  RbpfOptions iterated;  // the defaults
  iterated.num_particles = 4000;
  RbpfOptions single_pass = iterated;
  single_pass.ukf.max_relinearizations = 0;
  const int seeds = 8;
  double iterated_bias_sum = 0.0;
  double single_bias_sum = 0.0;
  double single_min_ratio = INFINITY;
  for (int seed = 1; seed <= seeds; ++seed) {
    const auto trajectory = SimulateTrajectory(*model, {action}, 100 + seed);
    // As many samples as the reference needs for ESS >= 2000 (the
    // tolerances below assume it): 2M, doubled while short, up to 16M.
    int samples = 2000000;
    auto reference = FirstPosteriorByImportanceSampling(*model, action,
                                                        trajectory.observations[0], samples,
                                                        200 + seed);
    while (reference.ess < 2000.0 && samples < 16000000) {
      samples *= 2;
      reference = FirstPosteriorByImportanceSampling(*model, action, trajectory.observations[0],
                                                     samples, 200 + seed);
    }
    ASSERT_GE(reference.ess, 2000.0) << "seed " << seed << ", " << samples << " samples";
    auto new_filter = *RbParticleFilter<Model>::Create(model, iterated, 300 + seed);
    auto old_filter = *RbParticleFilter<Model>::Create(model, single_pass, 300 + seed);
    const auto new_report = new_filter.Update(action, trajectory.observations[0]);
    const auto old_report = old_filter.Update(action, trajectory.observations[0]);
    ASSERT_TRUE(new_report.ok()) << new_report.status();
    ASSERT_TRUE(old_report.ok()) << old_report.status();
    EXPECT_EQ(new_report->relinearized_particles, iterated.num_particles) << "seed " << seed;
    EXPECT_EQ(old_report->relinearized_particles, 0) << "seed " << seed;
    EXPECT_EQ(new_report->covariance_repairs, 0) << "seed " << seed;
    const auto new_moments = new_filter.Moments();
    const auto old_moments = old_filter.Moments();
    ASSERT_TRUE(new_moments.mean.allFinite() && new_moments.covariance.allFinite());
    const FirstPosteriorError new_error =
        CompareFirstPosterior(new_moments.mean, new_moments.covariance, reference);
    const FirstPosteriorError old_error =
        CompareFirstPosterior(old_moments.mean, old_moments.covariance, reference);
    std::printf("seed %d (reference ESS %.0f): iterated bias %.3f σ, spread ratio %.3f; "
                "single pass bias %.3f σ, spread ratio %.3f\n",
                seed, reference.ess, new_error.bias, new_error.worst_ratio, old_error.bias,
                old_error.worst_ratio);
    EXPECT_LE(new_error.bias, 0.5) << "seed " << seed;
    EXPECT_GE(new_error.worst_ratio, 0.8) << "seed " << seed;
    EXPECT_LE(new_error.worst_ratio, 1.25) << "seed " << seed;
    iterated_bias_sum += new_error.bias;
    single_bias_sum += old_error.bias;
    single_min_ratio = std::min(single_min_ratio, old_error.worst_ratio);
  }
  EXPECT_LE(iterated_bias_sum / seeds, 0.35);
  // The single pass fails the same comparison: on average more than a
  // posterior standard deviation off, and on every seed wider than the
  // iterated update is allowed to be (1.25). (This bound was 1.4, the
  // smallest ratio the old normal sampler's seeds happened to give; with
  // the ziggurat's, seed 6 gives 1.30, still outside what passes.)
  EXPECT_GE(single_bias_sum / seeds, 1.0);
  EXPECT_GT(single_min_ratio, 1.25);
}

TEST(RbParticleFilterTest, OptionsAreValidated) {
  const auto model = MakeModel();
  RbpfOptions options;
  options.num_particles = 0;
  auto filter = RbParticleFilter<Model>::Create(model, options, 1);
  EXPECT_EQ(filter.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(filter.status().message().find("num_particles"), std::string::npos);
  options = RbpfOptions();
  options.resample_threshold = 1.5;
  EXPECT_FALSE(RbParticleFilter<Model>::Create(model, options, 1).ok());
  options = RbpfOptions();
  options.ukf.kappa = -3.0;
  EXPECT_FALSE(RbParticleFilter<Model>::Create(model, options, 1).ok());
  options = RbpfOptions();
  options.ukf.max_relinearizations = -1;
  filter = RbParticleFilter<Model>::Create(model, options, 1);
  EXPECT_EQ(filter.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(filter.status().message().find("ukf.max_relinearizations"), std::string::npos);
  EXPECT_FALSE(RbParticleFilter<Model>::Create(nullptr, RbpfOptions(), 1).ok());
}

}  // namespace
}  // namespace rbplan
