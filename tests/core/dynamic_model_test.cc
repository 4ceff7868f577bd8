// Run-time-sized models (core/models/rb_model.h, issue 27): the same filters
// and planners on DynamicBeaconModel, whose kPiDim, kAlphaDim and kStateDim
// are Eigen::Dynamic, against BeaconModel, its compile-time-sized twin.
//
//  * With k = 1 beacon the twin's numbers are BeaconModel's, so with common
//    seeds every filter and planner must give the same particles, weights,
//    moments and plans, bit for bit (kMaxUlps = 0). That is not automatic:
//    Eigen picks some kernels by whether a size is known at compile time,
//    and three of them rounded differently here until the core's run-time
//    paths were written to take the fixed paths' kernels (its triangular
//    solve with a matrix right-hand side multiplies by the pivots'
//    reciprocals where the vector solve divides: UnscentedKalmanFilter::
//    UpdateFromPrediction; its outer-product kernel pulls the weight out of
//    w d dᵀ: AddWeightedOuterProduct; its matrix-vector kernel scales
//    h (L z) otherwise: SirParticleFilter's jitter). Should another Eigen
//    version round a last bit otherwise, kMaxUlps may allow a few ulps
//    (the covariance recursion is contracting, so a rounding does not grow
//    over the steps); a bug in the size-aware code (a wrong size, block or
//    R) moves the numbers by many orders of magnitude more.
//  * k > 1 (up to 12, beyond the localization model's 2): with every particle
//    at the same x (no control noise) each beacon is an independent
//    one-dimensional Kalman filter, the closed-form reference.
//  * State-dependent observation noise R(s^π) (LightBeaconModel): the RBPF's
//    analytic part and the planners' measurement update must be the exact
//    Kalman filter with R(x), which the constant R would miss by far.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "core/filters/rb_particle_filter.h"
#include "core/filters/sir_particle_filter.h"
#include "core/planners/expected_transition.h"
#include "core/planners/planner.h"
#include "core/quadrature/rule_cache.h"
#include "tests/core/plan_comparison.h"
#include "tests/support/beacon_model/beacon_model.h"
#include "tests/support/beacon_model/dynamic_beacon_model.h"

namespace rbplan::testing {
namespace {

// Control noise and a spread start, so that particles differ and the
// filters resample.
BeaconOptions NoisyBeacon() { return NoisyBeaconOptions(/*beacon_mean=*/4.0); }

// Every particle at the same x: the analytic part is an exact Kalman filter.
BeaconOptions ExactBeacon() {
  BeaconOptions options;
  options.start = 1.0;
  options.beacon_mean = 7.0;
  return options;
}

DynamicBeaconOptions Twin(const BeaconOptions& beacon, int beacons = 1) {
  return DynamicBeaconOptionsOf(beacon, beacons);
}

struct Step {
  int action = 0;
  ObservationVector observation;
};

// A drive of the true world (the model's own generative model), actions in a
// fixed pattern.
template <typename Model>
std::vector<Step> Drive(const Model& model, int steps, uint64_t seed) {
  Rng world(seed);
  typename Model::State truth = model.SampleInitialState(world);
  std::vector<Step> drive;
  for (int k = 0; k < steps; ++k) {
    const int action = k % 4 == 3 ? 1 : 2;
    truth = model.SampleTransition(truth, action, world);
    drive.push_back({action, model.SampleObservation(truth, world)});
  }
  return drive;
}

// See the top of this file.
constexpr int64_t kMaxUlps = 0;

template <typename A, typename B>
void ExpectSameValues(const A& a, const B& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (int i = 0; i < a.size(); ++i) {
    EXPECT_LE(UlpDistance(a.data()[i], b.data()[i]), kMaxUlps)
        << what << "[" << i << "]: " << a.data()[i] << " vs " << b.data()[i];
  }
}

// The largest ulp distance between two beliefs' particle covariances (the
// most rounding-sensitive numbers: P − K P_xzᵀ cancels), printed so that a
// run shows whether the twin is bitwise equal.
template <typename FixedFilter, typename DynamicFilter>
int64_t MaxCovarianceUlps(const FixedFilter& fixed, const DynamicFilter& dynamic) {
  int64_t most = 0;
  for (int i = 0; i < fixed.num_particles(); ++i) {
    most = std::max(most, UlpDistance(fixed.particles()[i].covariance(0, 0),
                                      dynamic.particles()[i].covariance(0, 0)));
  }
  return most;
}

template <typename FixedFilter, typename DynamicFilter>
void ExpectSameRbBelief(const FixedFilter& fixed, const DynamicFilter& dynamic) {
  ASSERT_EQ(fixed.num_particles(), dynamic.num_particles());
  for (int i = 0; i < fixed.num_particles(); ++i) {
    ExpectSameValues(fixed.particles()[i].pi, dynamic.particles()[i].pi, "pi");
    ExpectSameValues(fixed.particles()[i].mean, dynamic.particles()[i].mean, "mean");
    ExpectSameValues(fixed.particles()[i].covariance, dynamic.particles()[i].covariance,
                     "covariance");
  }
  ASSERT_EQ(fixed.weights().size(), dynamic.weights().size());
  ExpectWithinUlps(fixed.weights(), dynamic.weights(), kMaxUlps);
  ExpectSameValues(fixed.Moments().mean, dynamic.Moments().mean, "moments.mean");
  ExpectSameValues(fixed.Moments().covariance, dynamic.Moments().covariance,
                   "moments.covariance");
}

// TwinModel: DynamicBeaconModel, or the twin at the tightest capacities
// (BoundedBeaconModel<2, 2>, as a session would pick them): the capacity
// must not change a number.
template <typename TwinModel>
void ExpectRbpfBitForBit() {
  const auto fixed = std::make_shared<const BeaconModel>(NoisyBeacon());
  const auto dynamic = std::make_shared<const TwinModel>(Twin(NoisyBeacon()));
  RbpfOptions options;
  options.num_particles = 200;
  options.resample_threshold = 0.8;
  auto a = *RbParticleFilter<BeaconModel>::Create(fixed, options, 11);
  auto b = *RbParticleFilter<TwinModel>::Create(dynamic, options, 11);
  ExpectSameRbBelief(a, b);
  int resamples = 0;
  for (const Step& step : Drive(*fixed, 20, 5)) {
    const absl::StatusOr<FilterStepReport> ra = a.Update(step.action, step.observation);
    const absl::StatusOr<FilterStepReport> rb = b.Update(step.action, step.observation);
    ASSERT_TRUE(ra.ok() && rb.ok());
    EXPECT_LE(UlpDistance(ra->log_marginal_likelihood, rb->log_marginal_likelihood), kMaxUlps);
    EXPECT_LE(UlpDistance(ra->normalized_ess, rb->normalized_ess), kMaxUlps);
    EXPECT_EQ(ra->resampled, rb->resampled);
    resamples += ra->resampled;
  }
  EXPECT_GT(resamples, 0);  // the resampling path ran too
  ExpectSameRbBelief(a, b);
  std::cout << "largest ulp distance of the particle covariances: " << MaxCovarianceUlps(a, b)
            << "\n";
  ExpectSameValues(a.AlphaMoments().covariance, b.AlphaMoments().covariance, "alpha moments");

  // Snapshot and Restore at run-time sizes: the restored filter goes on as
  // the original, and both as the fixed model's.
  const FilterSnapshot snapshot = b.Snapshot();
  ExpectWithinUlps(snapshot.sampled, a.Snapshot().sampled, kMaxUlps);
  ExpectWithinUlps(snapshot.covariances, a.Snapshot().covariances, kMaxUlps);
  auto restored = *RbParticleFilter<TwinModel>::Create(dynamic, options, 99);
  ASSERT_TRUE(restored.Restore(snapshot).ok());
  const Step next = Drive(*fixed, 21, 5).back();
  ASSERT_TRUE(a.Update(next.action, next.observation).ok());
  ASSERT_TRUE(restored.Update(next.action, next.observation).ok());
  ExpectSameRbBelief(a, restored);
}

TEST(DynamicModelTest, RbpfOnTheDynamicTwinIsTheFixedModelsBitForBit) {
  ExpectRbpfBitForBit<DynamicBeaconModel>();
}

TEST(DynamicModelTest, RbpfOnTheTightCapacityTwinIsTheFixedModelsBitForBit) {
  ExpectRbpfBitForBit<BoundedBeaconModel<2, 2>>();
}

TEST(DynamicModelTest, SirFilterOnTheDynamicTwinIsTheFixedModelsBitForBit) {
  const auto fixed = std::make_shared<const BeaconModel>(NoisyBeacon());
  const auto dynamic = std::make_shared<const DynamicBeaconModel>(Twin(NoisyBeacon()));
  SirpfOptions options;
  options.num_particles = 300;
  options.resample_threshold = 0.8;
  auto a = *SirParticleFilter<BeaconModel>::Create(fixed, options, 12);
  auto b = *SirParticleFilter<DynamicBeaconModel>::Create(dynamic, options, 12);
  int resamples = 0;
  for (const Step& step : Drive(*fixed, 20, 6)) {
    const absl::StatusOr<FilterStepReport> ra = a.Update(step.action, step.observation);
    const absl::StatusOr<FilterStepReport> rb = b.Update(step.action, step.observation);
    ASSERT_TRUE(ra.ok() && rb.ok());
    EXPECT_LE(UlpDistance(ra->log_marginal_likelihood, rb->log_marginal_likelihood), kMaxUlps);
    EXPECT_EQ(ra->resampled, rb->resampled);
    resamples += ra->resampled;
  }
  EXPECT_GT(resamples, 0);  // and with it the regularization jitter
  for (int i = 0; i < a.num_particles(); ++i) {
    ExpectSameValues(a.particles()[i], b.particles()[i], "state");
  }
  ExpectWithinUlps(a.weights(), b.weights(), kMaxUlps);
  ExpectSameValues(a.Moments().covariance, b.Moments().covariance, "moments.covariance");
  auto restored = *SirParticleFilter<DynamicBeaconModel>::Create(dynamic, options, 1);
  ASSERT_TRUE(restored.Restore(b.Snapshot()).ok());
  EXPECT_EQ(restored.Snapshot().sampled, b.Snapshot().sampled);
  ExpectWithinUlps(restored.Snapshot().sampled, a.Snapshot().sampled, kMaxUlps);
}

// Planner options that reach every path of the planners: the default
// (Gauss–Hermite rules, heuristic leaf), and rollouts with Monte Carlo and
// Smolyak rules.
std::vector<std::pair<std::string, PlannerOptions>> PlannerVariants() {
  std::vector<std::pair<std::string, PlannerOptions>> variants;
  for (const PlannerAlgorithm algorithm :
       {PlannerAlgorithm::kRbPomcpow, PlannerAlgorithm::kRbPomcp, PlannerAlgorithm::kPomcpow,
        PlannerAlgorithm::kPomcpowRbSampled, PlannerAlgorithm::kPomcp}) {
    PlannerOptions options;
    options.algorithm = algorithm;
    options.max_iterations = 400;
    variants.emplace_back(PlannerAlgorithmName(algorithm) + "/default", options);
    options.leaf_value = LeafValueKind::kRollout;
    options.rollout_policy = RolloutPolicyKind::kRandom;
    options.max_rollout_depth = 6;
    options.simulate_quadrature = {QuadratureKind::kMonteCarlo, 5};
    options.rollout_quadrature = {QuadratureKind::kSmolyak, 2};
    variants.emplace_back(PlannerAlgorithmName(algorithm) + "/rollout", options);
  }
  return variants;
}

template <typename TwinModel>
void ExpectEveryPlannerAsOnTheFixedModel() {
  const auto fixed = std::make_shared<const BeaconModel>(NoisyBeacon());
  const auto dynamic = std::make_shared<const TwinModel>(Twin(NoisyBeacon()));
  RbpfOptions rbpf_options;
  rbpf_options.num_particles = 60;
  auto rb_fixed = *RbParticleFilter<BeaconModel>::Create(fixed, rbpf_options, 21);
  auto rb_dynamic = *RbParticleFilter<TwinModel>::Create(dynamic, rbpf_options, 21);
  SirpfOptions sir_options;
  sir_options.num_particles = 200;
  auto sir_fixed = *SirParticleFilter<BeaconModel>::Create(fixed, sir_options, 22);
  auto sir_dynamic = *SirParticleFilter<TwinModel>::Create(dynamic, sir_options, 22);
  for (const Step& step : Drive(*fixed, 3, 7)) {
    ASSERT_TRUE(rb_fixed.Update(step.action, step.observation).ok());
    ASSERT_TRUE(rb_dynamic.Update(step.action, step.observation).ok());
    ASSERT_TRUE(sir_fixed.Update(step.action, step.observation).ok());
    ASSERT_TRUE(sir_dynamic.Update(step.action, step.observation).ok());
  }
  const auto cache = std::make_shared<QuadratureRuleCache>();
  for (const auto& [label, options] : PlannerVariants()) {
    const auto planner_fixed = *Planner<BeaconModel>::Create(fixed, options, cache);
    const auto planner_dynamic = *Planner<TwinModel>::Create(dynamic, options, cache);
    const absl::StatusOr<PlanResult> a = planner_fixed.PlanFromRb(
        rb_fixed.particles(), rb_fixed.weights(), rbpf_options.ukf, PlannerBudget(), 31, 2);
    const absl::StatusOr<PlanResult> b = planner_dynamic.PlanFromRb(
        rb_dynamic.particles(), rb_dynamic.weights(), rbpf_options.ukf, PlannerBudget(), 31, 2);
    ASSERT_TRUE(a.ok() && b.ok()) << label;
    EXPECT_EQ(a->iterations, 400) << label;
    {
      SCOPED_TRACE(label + " from the RBPF");
      ExpectIdentical(*a, *b, kMaxUlps);
    }
    if (!NeedsRbBelief(options.algorithm)) {
      const absl::StatusOr<PlanResult> c = planner_fixed.PlanFromStates(
          sir_fixed.particles(), sir_fixed.weights(), PlannerBudget(), 32, 2);
      const absl::StatusOr<PlanResult> d = planner_dynamic.PlanFromStates(
          sir_dynamic.particles(), sir_dynamic.weights(), PlannerBudget(), 32, 2);
      ASSERT_TRUE(c.ok() && d.ok()) << label;
      SCOPED_TRACE(label + " from the SIR filter");
      ExpectIdentical(*c, *d, kMaxUlps);
    }
  }
}

TEST(DynamicModelTest, EveryPlannerOnTheDynamicTwinPlansAsOnTheFixedModel) {
  ExpectEveryPlannerAsOnTheFixedModel<DynamicBeaconModel>();
}

TEST(DynamicModelTest, EveryPlannerOnTheTightCapacityTwinPlansAsOnTheFixedModel) {
  ExpectEveryPlannerAsOnTheFixedModel<BoundedBeaconModel<2, 2>>();
}

// One beacon's Kalman filter: b ~ N(mean, variance), z = b − x + v,
// v ~ N(0, r).
struct ScalarKalman {
  double mean = 0.0;
  double variance = 0.0;
  // Returns log N(z; mean − x, variance + r) and updates.
  double Update(double x, double z, double r) {
    const double s = variance + r;
    const double innovation = z - (mean - x);
    const double log_likelihood = -0.5 * (innovation * innovation / s + std::log(2.0 * M_PI * s));
    const double gain = variance / s;
    mean += gain * innovation;
    variance -= gain * variance;
    return log_likelihood;
  }
};

// RBPF with every particle at the same x against k independent Kalman
// filters with noise r(x): `noise_at(x)` (the constant r, or R(x)).
template <typename Model, typename NoiseAt>
void ExpectRbpfIsTheKalmanFilter(std::shared_ptr<const Model> model, NoiseAt&& noise_at,
                                 int steps) {
  const int k = model->alpha_dim();
  RbpfOptions options;
  options.num_particles = 30;
  auto filter = *RbParticleFilter<Model>::Create(model, options, 3);
  std::vector<ScalarKalman> reference(k);
  for (int j = 0; j < k; ++j) {
    reference[j] = {model->initial_alpha_mean()(j), model->initial_alpha_covariance()(j, j)};
  }
  double x = model->options().beacon.start;
  for (const Step& step : Drive(*model, steps, 40 + k)) {
    x += model->Move(step.action);
    const absl::StatusOr<FilterStepReport> report = filter.Update(step.action, step.observation);
    ASSERT_TRUE(report.ok());
    double log_likelihood = 0.0;
    for (int j = 0; j < k; ++j) {
      log_likelihood += reference[j].Update(x, step.observation(j), noise_at(x));
    }
    // Equal weights: log Σ w_i Λ_i = log Λ.
    EXPECT_NEAR(report->log_marginal_likelihood, log_likelihood, 1e-9 * k);
  }
  for (const auto& particle : filter.particles()) {
    ASSERT_EQ(particle.mean.size(), k);
    EXPECT_EQ(particle.pi(0), x);
    for (int j = 0; j < k; ++j) {
      // The UKF's sigma-point algebra is exact for a linear h; what is left
      // is rounding.
      EXPECT_NEAR(particle.mean(j), reference[j].mean, 1e-12 * (1.0 + std::abs(reference[j].mean)))
          << "beacon " << j;
      EXPECT_NEAR(particle.covariance(j, j), reference[j].variance, 1e-12) << "beacon " << j;
      for (int l = 0; l < k; ++l) {
        if (l != j) {
          EXPECT_NEAR(particle.covariance(j, l), 0.0, 1e-12);
        }
      }
    }
  }
}

// k up to 12, beyond the localization model's 2. Observation lengths 6 and 8
// take the RBPF's fixed-length path, the others the run-time-sized one.
TEST(DynamicModelTest, AnAnalyticPartOfUpToTwelveDimensionsIsAnExactKalmanFilter) {
  for (const int k : {1, 2, 3, 6, 8, 12}) {
    SCOPED_TRACE(k);
    const auto model = std::make_shared<const DynamicBeaconModel>(Twin(ExactBeacon(), k));
    const double r = model->options().beacon.offset_noise_variance;
    ExpectRbpfIsTheKalmanFilter(model, [r](double) { return r; }, 6);
  }
}

TEST(DynamicModelTest, TwelveDimensionalAnalyticPartPlansWithEveryPlanner) {
  const auto model = std::make_shared<const DynamicBeaconModel>(Twin(NoisyBeacon(), 12));
  RbpfOptions rbpf_options;
  rbpf_options.num_particles = 40;
  auto filter = *RbParticleFilter<DynamicBeaconModel>::Create(model, rbpf_options, 8);
  for (const Step& step : Drive(*model, 3, 9)) {
    ASSERT_TRUE(filter.Update(step.action, step.observation).ok());
  }
  const FilterSnapshot snapshot = filter.Snapshot();
  EXPECT_EQ(snapshot.means.size(), 40u * 12);
  EXPECT_EQ(snapshot.covariances.size(), 40u * 144);
  EXPECT_EQ(filter.Moments().mean.size(), 13);
  for (auto [label, options] : PlannerVariants()) {
    // Gauss–Hermite in 12 dimensions is 3^12 points: Smolyak is the rule
    // that scales.
    if (options.simulate_quadrature.kind == QuadratureKind::kGaussHermite) {
      options.simulate_quadrature = {QuadratureKind::kSmolyak, 2};
      options.rollout_quadrature = {QuadratureKind::kMean, 1};
    }
    options.max_iterations = 100;
    const auto planner = Planner<DynamicBeaconModel>::Create(model, options, nullptr);
    ASSERT_TRUE(planner.ok()) << label << ": " << planner.status();
    const absl::StatusOr<PlanResult> plan = planner->PlanFromRb(
        filter.particles(), filter.weights(), rbpf_options.ukf, PlannerBudget(), 5, 1);
    ASSERT_TRUE(plan.ok()) << label << ": " << plan.status();
    EXPECT_EQ(plan->iterations, 100) << label;
    EXPECT_TRUE(std::isfinite(plan->best_q)) << label;
    ASSERT_FALSE(plan->trees.empty());
    ASSERT_FALSE(plan->trees[0].nodes.empty());
    for (const PlanTreeNode& node : plan->trees[0].nodes) {
      if (node.belief.has_value()) {
        EXPECT_EQ(node.belief->mean.size(), 13u) << label;
      }
    }
  }
}

// A belief of another size than the model's is refused, not read past.
TEST(DynamicModelTest, APlannerRefusesParticlesOfTheWrongSize) {
  const auto model = std::make_shared<const DynamicBeaconModel>(Twin(NoisyBeacon(), 3));
  const auto planner = *Planner<DynamicBeaconModel>::Create(model, PlannerOptions(), nullptr);
  Rng rng(1);
  RbParticle<DynamicBeaconModel> particle{model->SampleInitialPi(rng),
                                          DynamicBeaconModel::AlphaState::Zero(2),
                                          DynamicBeaconModel::AlphaCovariance::Identity(2, 2)};
  const absl::StatusOr<PlanResult> plan =
      planner.PlanFromRb({particle}, {1.0}, UkfOptions(), PlannerBudget(), 1, -1);
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kInvalidArgument);
}

// A model that reports a size beyond its bound (a plug-in gone wrong).
class OversizedBeaconModel : public DynamicBeaconModel {
 public:
  using DynamicBeaconModel::DynamicBeaconModel;
  int alpha_dim() const { return kMaxAlphaDim + 1; }
  int state_dim() const { return 1 + alpha_dim(); }
};

TEST(DynamicModelTest, ModelSizesOutsideTheBoundsAreRefused) {
  EXPECT_FALSE(
      DynamicBeaconModel::Validate(Twin(NoisyBeacon(), DynamicBeaconModel::kMaxAlphaDim + 1)).ok());
  EXPECT_TRUE(ValidateModelDimensions(DynamicBeaconModel(Twin(NoisyBeacon(), 12))).ok());
  const absl::Status status = ValidateModelDimensions(OversizedBeaconModel(Twin(NoisyBeacon(), 3)));
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("model.alpha_dim"), std::string::npos) << status;
}

// ---- State-dependent observation noise R(s^π) ----

constexpr double kLight = 0.0;
constexpr double kGrowth = 0.5;

// r(x) = 0.25 (1 + 0.5 x²) grows from 0.5 at the start (x = 1) to 2.25 at
// x = 4: the constant 0.25 is off by a factor 2–9.
TEST(DynamicModelTest, RbpfUsesTheNoiseAtEachParticlesSampledPart) {
  for (const int k : {1, 3, 6}) {  // 6: the RBPF's fixed-length path
    SCOPED_TRACE(k);
    const auto model =
        std::make_shared<const LightBeaconModel>(Twin(ExactBeacon(), k), kLight, kGrowth);
    ExpectRbpfIsTheKalmanFilter(model, [&](double x) { return model->NoiseVarianceAt(x); }, 4);
  }
}

// The check above can fail: the same filter against the constant-R Kalman
// filter is far off.
TEST(DynamicModelTest, TheConstantNoiseIsNotWhatTheRbpfUsesForAStateDependentModel) {
  const auto model =
      std::make_shared<const LightBeaconModel>(Twin(ExactBeacon(), 1), kLight, kGrowth);
  RbpfOptions options;
  options.num_particles = 5;
  auto filter = *RbParticleFilter<LightBeaconModel>::Create(model, options, 3);
  ScalarKalman constant{model->initial_alpha_mean()(0), model->initial_alpha_covariance()(0, 0)};
  double x = model->options().beacon.start;
  for (const Step& step : Drive(*model, 4, 41)) {
    x += model->Move(step.action);
    ASSERT_TRUE(filter.Update(step.action, step.observation).ok());
    constant.Update(x, step.observation(0), model->options().beacon.offset_noise_variance);
  }
  EXPECT_GT(std::abs(filter.particles()[0].covariance(0, 0) - constant.variance), 1e-2);
}

// The planners' measurement update (RbMeasurementUpdater, at run-time and at
// fixed observation length, and the free functions) and their weight
// log Z(o | ŝ) = log N(o; ẑ, S) with S = P + R(ŝ'^π).
template <int M>
void ExpectPlannerUpdateUsesTheNoiseAt(int k) {
  SCOPED_TRACE(k);
  const auto model =
      std::make_shared<const LightBeaconModel>(Twin(ExactBeacon(), k), kLight, kGrowth);
  const AlphaUkf<LightBeaconModel> ukf(UkfOptions(), k);
  RbParticle<LightBeaconModel> predicted;
  predicted.pi = LightBeaconModel::PiState::Constant(1, 3.0);
  predicted.mean = model->initial_alpha_mean();
  predicted.covariance = model->initial_alpha_covariance();
  ObservationVector observation(k);
  for (int j = 0; j < k; ++j) observation(j) = predicted.mean(j) - 3.0 + 0.4 * (j + 1);
  const double r = model->NoiseVarianceAt(3.0);
  ASSERT_GT(std::abs(r - model->options().beacon.offset_noise_variance), 1.0);
  std::vector<ScalarKalman> reference(k);
  double log_weight = 0.0;
  for (int j = 0; j < k; ++j) {
    reference[j] = {predicted.mean(j), predicted.covariance(j, j)};
    log_weight += reference[j].Update(3.0, observation(j), r);
  }
  const auto check = [&](const RbParticle<LightBeaconModel>& updated, const char* path) {
    for (int j = 0; j < k; ++j) {
      EXPECT_NEAR(updated.mean(j), reference[j].mean, 1e-12 * (1.0 + std::abs(reference[j].mean)))
          << path;
      EXPECT_NEAR(updated.covariance(j, j), reference[j].variance, 1e-12) << path;
    }
  };
  const RbMeasurementUpdater<LightBeaconModel, M> updater(model.get(), &ukf);
  RbParticle<LightBeaconModel> prior = predicted;
  const auto prediction = updater.Predict(prior);
  for (int j = 0; j < k; ++j) {
    EXPECT_NEAR(prediction.innovation_covariance(j, j), predicted.covariance(j, j) + r, 1e-12);
  }
  const ObservationVectorOf<M> o(observation);
  EXPECT_NEAR(updater.LogWeight(prediction, o), log_weight, 1e-9);
  double update_log_weight = 0.0;
  check(updater.UpdateFromPrediction(prior, prediction, o, &update_log_weight), "updater");
  EXPECT_NEAR(update_log_weight, log_weight, 1e-9);
  check(AnalyticalUpdate(*model, ukf, predicted, observation), "AnalyticalUpdate");
  RbParticle<LightBeaconModel> copy = predicted;
  EXPECT_NEAR(ObservationLogWeight(*model, PredictParticleMeasurement(*model, ukf, copy),
                                   observation),
              log_weight, 1e-9);
}

TEST(DynamicModelTest, PlannersMeasurementUpdateUsesTheNoiseAtTheSampledPart) {
  ExpectPlannerUpdateUsesTheNoiseAt<Eigen::Dynamic>(1);
  ExpectPlannerUpdateUsesTheNoiseAt<Eigen::Dynamic>(3);
  ExpectPlannerUpdateUsesTheNoiseAt<6>(6);  // the planners' fixed-length path
}

// End to end: the RB planners run on the light model (both observation-length
// paths) and their plans differ from the same model's with the noise made
// constant, since the weights and updates of the tree read R(s'^π).
TEST(DynamicModelTest, RbPlansOnAStateDependentNoiseModelReadTheNoise) {
  for (const int k : {2, 6}) {
    SCOPED_TRACE(k);
    BeaconOptions beacon = NoisyBeacon();
    const auto light = std::make_shared<const LightBeaconModel>(Twin(beacon, k), 8.0, 2.0);
    const auto flat = std::make_shared<const LightBeaconModel>(Twin(beacon, k), 8.0, 0.0);
    RbpfOptions rbpf_options;
    rbpf_options.num_particles = 30;
    auto filter = *RbParticleFilter<LightBeaconModel>::Create(light, rbpf_options, 4);
    for (PlannerAlgorithm algorithm : {PlannerAlgorithm::kRbPomcpow, PlannerAlgorithm::kRbPomcp}) {
      PlannerOptions options;
      options.algorithm = algorithm;
      options.max_iterations = 300;
      const auto a = Planner<LightBeaconModel>::Create(light, options, nullptr)
                         ->PlanFromRb(filter.particles(), filter.weights(), rbpf_options.ukf,
                                      PlannerBudget(), 6, -1);
      const auto b = Planner<LightBeaconModel>::Create(flat, options, nullptr)
                         ->PlanFromRb(filter.particles(), filter.weights(), rbpf_options.ukf,
                                      PlannerBudget(), 6, -1);
      ASSERT_TRUE(a.ok() && b.ok());
      EXPECT_TRUE(std::isfinite(a->best_q));
      bool differ = a->tree_nodes != b->tree_nodes;
      for (size_t i = 0; i < std::min(a->actions.size(), b->actions.size()); ++i) {
        differ = differ || a->actions[i].q != b->actions[i].q;
      }
      EXPECT_TRUE(differ) << PlannerAlgorithmName(algorithm);
    }
  }
}

}  // namespace
}  // namespace rbplan::testing
