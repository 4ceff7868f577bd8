#include "core/filters/sir_particle_filter.h"

#include <cmath>
#include <algorithm>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "core/models/localization/localization_model.h"
#include "tests/core/trajectory_fixture.h"

namespace rbplan {
namespace {

using testing::CanonicalActionSequence;
using testing::SimulateTrajectory;
using Model = LocalizationModel;

std::shared_ptr<const Model> MakeModel() {
  return std::make_shared<const Model>(*Model::Create(LocalizationOptions()));
}

SirParticleFilter<Model> MakeSirpf(std::shared_ptr<const Model> model, int particles,
                                   uint64_t seed, double bandwidth = 0.1) {
  SirpfOptions options;
  options.num_particles = particles;
  options.regularization_bandwidth = bandwidth;
  auto filter = SirParticleFilter<Model>::Create(std::move(model), options, seed);
  EXPECT_TRUE(filter.ok()) << filter.status();
  return *std::move(filter);
}

void ExpectSameBelief(const SirParticleFilter<Model>& a, const SirParticleFilter<Model>& b) {
  ASSERT_EQ(a.num_particles(), b.num_particles());
  EXPECT_EQ(a.step(), b.step());
  for (int i = 0; i < a.num_particles(); ++i) {
    EXPECT_EQ(a.weights()[i], b.weights()[i]);
    EXPECT_EQ(a.particles()[i], b.particles()[i]);
  }
}

// The initial belief is the scenario's: heading N(π/4, 0.2²), position
// N((−10, −10), I), independent.
TEST(SirParticleFilterTest, InitialBeliefMatchesTheScenarioPrior) {
  const auto sirpf = MakeSirpf(MakeModel(), 200000, 1);
  const auto moments = sirpf.Moments();
  EXPECT_NEAR(moments.mean(0), -10.0, 0.01);
  EXPECT_NEAR(moments.mean(1), -10.0, 0.01);
  EXPECT_NEAR(moments.mean(2), M_PI / 4, 0.002);
  EXPECT_NEAR(moments.covariance(0, 0), 1.0, 0.015);
  EXPECT_NEAR(moments.covariance(1, 1), 1.0, 0.015);
  EXPECT_NEAR(moments.covariance(2, 2), 0.04, 0.001);
  EXPECT_NEAR(moments.covariance(0, 1), 0.0, 0.01);
}

// Resampling is adaptive: it happens exactly when the normalized ESS falls
// below the threshold, and then the weights are uniform.
TEST(SirParticleFilterTest, ResamplesOnlyBelowTheEssThreshold) {
  const auto model = MakeModel();
  const auto trajectory = SimulateTrajectory(*model, CanonicalActionSequence(12), 3);
  auto sirpf = MakeSirpf(model, 2000, 4);
  int resamples = 0;
  for (size_t k = 0; k < trajectory.actions.size(); ++k) {
    const auto report = sirpf.Update(trajectory.actions[k], trajectory.observations[k]);
    ASSERT_TRUE(report.ok());
    EXPECT_EQ(report->resampled, report->normalized_ess < 0.5) << "step " << k;
    if (report->resampled) {
      ++resamples;
      for (double w : sirpf.weights()) EXPECT_DOUBLE_EQ(w, 1.0 / 2000);
    }
  }
  EXPECT_GT(resamples, 0);
}

// Regularization keeps the particle set diverse after resampling: without it
// duplicates survive; with it every particle is distinct.
TEST(SirParticleFilterTest, RegularizationRemovesDuplicates) {
  const auto model = MakeModel();
  const auto trajectory = SimulateTrajectory(*model, CanonicalActionSequence(1), 3);
  auto count_distinct = [&](double bandwidth) {
    auto sirpf = MakeSirpf(model, 1000, 4, bandwidth);
    const auto report = sirpf.Update(trajectory.actions[0], trajectory.observations[0]);
    EXPECT_TRUE(report->resampled);
    std::vector<double> xs;
    for (const auto& p : sirpf.particles()) xs.push_back(p(0));
    std::sort(xs.begin(), xs.end());
    return std::unique(xs.begin(), xs.end()) - xs.begin();
  };
  EXPECT_LT(count_distinct(0.0), 900);
  EXPECT_EQ(count_distinct(0.1), 1000);
}

TEST(SirParticleFilterTest, BadInputIsRejectedAndChangesNothing) {
  const auto model = MakeModel();
  const auto trajectory = SimulateTrajectory(*model, CanonicalActionSequence(2), 5);
  auto sirpf = MakeSirpf(model, 500, 9);
  const SirParticleFilter<Model> before = sirpf;
  ObservationVector bad = trajectory.observations[0];
  bad(0) = -INFINITY;
  EXPECT_EQ(sirpf.Update(0, bad).status().code(), absl::StatusCode::kInvalidArgument);
  bad = trajectory.observations[0];
  bad(7) = std::nan("");
  EXPECT_EQ(sirpf.Update(0, bad).status().code(), absl::StatusCode::kInvalidArgument);
  ObservationVector too_long(9);
  too_long.setZero();
  EXPECT_EQ(sirpf.Update(0, too_long).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(sirpf.Update(99, trajectory.observations[0]).status().code(),
            absl::StatusCode::kInvalidArgument);
  ExpectSameBelief(sirpf, before);
}

TEST(SirParticleFilterTest, TotalDegeneracyRecoversWithoutNan) {
  const auto model = MakeModel();
  const auto trajectory = SimulateTrajectory(*model, CanonicalActionSequence(3), 6);
  auto sirpf = MakeSirpf(model, 1000, 2);
  ObservationVector absurd = trajectory.observations[0];
  for (int i = 0; i < absurd.size(); i += 2) absurd(i) = 1e200;
  auto report = sirpf.Update(trajectory.actions[0], absurd);
  ASSERT_TRUE(report.ok());
  EXPECT_TRUE(report->recovered);
  const auto moments = sirpf.Moments();
  EXPECT_TRUE(moments.mean.allFinite());
  EXPECT_TRUE(moments.covariance.allFinite());
  for (double w : sirpf.weights()) EXPECT_DOUBLE_EQ(w, 1.0 / 1000);
  report = sirpf.Update(trajectory.actions[1], trajectory.observations[1]);
  ASSERT_TRUE(report.ok());
  EXPECT_FALSE(report->recovered);
  EXPECT_TRUE(sirpf.Moments().mean.allFinite());
}

TEST(SirParticleFilterTest, SameSeedSameBeliefBitForBit) {
  const auto model = MakeModel();
  const auto trajectory = SimulateTrajectory(*model, CanonicalActionSequence(15), 31);
  auto a = MakeSirpf(model, 1000, 42);
  auto b = MakeSirpf(model, 1000, 42);
  auto c = MakeSirpf(model, 1000, 43);
  for (size_t k = 0; k < trajectory.actions.size(); ++k) {
    ASSERT_TRUE(a.Update(trajectory.actions[k], trajectory.observations[k]).ok());
    ASSERT_TRUE(b.Update(trajectory.actions[k], trajectory.observations[k]).ok());
    ASSERT_TRUE(c.Update(trajectory.actions[k], trajectory.observations[k]).ok());
  }
  ExpectSameBelief(a, b);
  EXPECT_NE(a.particles()[0], c.particles()[0]);
}

TEST(SirParticleFilterTest, OptionsAreValidated) {
  const auto model = MakeModel();
  SirpfOptions options;
  options.regularization_bandwidth = -0.1;
  auto filter = SirParticleFilter<Model>::Create(model, options, 1);
  EXPECT_EQ(filter.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(filter.status().message().find("regularization_bandwidth"), std::string::npos);
  options = SirpfOptions();
  options.num_particles = -5;
  EXPECT_FALSE(SirParticleFilter<Model>::Create(model, options, 1).ok());
}

}  // namespace
}  // namespace rbplan
