// The search-and-rescue beliefs: FastSLAM (2.0 and 1.0, EKF and UKF
// landmarks) against a many-particle SIR reference on a small map, the
// snapshot round trip to the bit, bad input that changes nothing, and the
// victim probability against enumeration at a known pose.

#include "core/models/search_rescue/fastslam_filter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "core/models/search_rescue/joint_sir_filter.h"

namespace rbplan {
namespace {

// Two rooms, a robot that drives past both and scans at each. Priors of
// 0.3 m and readings of 0.3 m and 0.1 rad: mild enough for a SIR filter of
// 1,000,000 particles over the 9-dimensional state to keep thousands of
// effective particles (a faithful reference), and for the EKF's
// linearization to be good. With wide priors (0.7 m at 2 m) the first
// sighting's linearization biases FastSLAM by about a third of the
// posterior's standard deviation (docs/SEARCH_AND_RESCUE.md, The belief).
SearchRescueOptions SmallMap() {
  SearchRescueOptions options;
  options.landmarks = {{Eigen::Vector2d(2.0, 1.0), 0.09 * Eigen::Matrix2d::Identity(), 0.5},
                       {Eigen::Vector2d(5.0, -1.0), 0.09 * Eigen::Matrix2d::Identity(), 0.4}};
  options.range_noise_stddev = 0.3;
  options.bearing_noise_stddev = 0.1;
  options.speed_noise_stddev = 0.2;
  options.turn_rate_noise_stddev = 0.1;
  options.initial_pose_covariance = Eigen::Vector3d(0.05, 0.05, 0.01).asDiagonal();
  return options;
}

struct Episode {
  std::vector<int> actions;
  std::vector<SearchRescueObservation> observations;
};

Episode DriveAndScan(const SearchRescueModel& model, uint64_t seed) {
  using M = SearchRescueModel;
  Rng rng(seed);
  SearchRescueState state = model.SampleInitialState(rng);
  Episode episode;
  for (int action : {M::kForward, M::kForward, M::kScan, M::kForward, M::kTurnRight,
                     M::kForward, M::kTurnLeft, M::kForward, M::kScan}) {
    state = model.SampleTransition(state, action, rng);
    episode.actions.push_back(action);
    episode.observations.push_back(model.SampleObservation(state, action, rng));
  }
  return episode;
}

template <typename Filter>
void RunEpisode(Filter& filter, const Episode& episode) {
  for (size_t t = 0; t < episode.actions.size(); ++t) {
    ASSERT_TRUE(filter.Update(episode.actions[t], episode.observations[t]).ok());
  }
}

TEST(FastSlamFilterTest, AgreesWithAManyParticleSirReference) {
  const auto model = std::make_shared<const SearchRescueModel>(*SearchRescueModel::Create(SmallMap()));
  // The first three worlds.
  for (uint64_t world : {1u, 2u, 3u}) {
    const Episode episode = DriveAndScan(*model, world);
    SirpfOptions sir_options;
    sir_options.num_particles = 1000000;
    JointSirFilter reference = *JointSirFilter::Create(model, sir_options, 100 + world);
    RunEpisode(reference, episode);
    const SearchRescueBeliefSummary truth = reference.Summarize();
    for (PoseProposal proposal : {PoseProposal::kMeasurement, PoseProposal::kMotion}) {
      for (LandmarkFilter landmarks : {LandmarkFilter::kEkf, LandmarkFilter::kUkf}) {
        FastSlamOptions options;
        options.num_particles = 4000;
        options.proposal = proposal;
        options.landmark_filter = landmarks;
        FastSlamFilter filter = *FastSlamFilter::Create(model, options, 200 + world);
        RunEpisode(filter, episode);
        const SearchRescueBeliefSummary belief = filter.Summarize();
        const std::string label = PoseProposalName(proposal) + "/" + LandmarkFilterName(landmarks) +
                                  " world " + std::to_string(world);
        // Means within 0.35 of the reference's posterior standard
        // deviation, spreads within 25 %, victim probabilities within 0.02:
        // the approximations (linearized weights, Gaussian landmarks) and
        // both filters' Monte Carlo error together (measured: at most 0.21
        // sd, 15 % and 0.008 on these worlds; a wrong weight or update
        // misses by a whole standard deviation).
        for (int k = 0; k < 3; ++k) {
          const double sd = std::sqrt(truth.pose_covariance(k, k));
          EXPECT_NEAR(belief.pose_mean(k), truth.pose_mean(k), 0.35 * sd) << label << " pose " << k;
          EXPECT_NEAR(std::sqrt(belief.pose_covariance(k, k)), sd, 0.25 * sd) << label << " pose " << k;
        }
        for (int m = 0; m < 2; ++m) {
          for (int k = 0; k < 2; ++k) {
            const double sd = std::sqrt(truth.landmarks[m].covariance(k, k));
            EXPECT_NEAR(belief.landmarks[m].mean(k), truth.landmarks[m].mean(k), 0.35 * sd)
                << label << " landmark " << m;
            EXPECT_NEAR(std::sqrt(belief.landmarks[m].covariance(k, k)), sd, 0.25 * sd)
                << label << " landmark " << m;
          }
          EXPECT_NEAR(belief.victim_probabilities[m], truth.victim_probabilities[m], 0.02)
              << label << " landmark " << m;
          EXPECT_EQ(belief.visited[m], truth.visited[m]);
        }
      }
    }
  }
}

TEST(FastSlamFilterTest, VictimProbabilityAtAKnownPoseIsBayes) {
  // Pose and landmark known (priors of 1e-7 m), the robot scans five times: the
  // victim probability of every particle is Bayes' rule over e with the
  // five bits' likelihoods at the known distance.
  SearchRescueOptions options;
  options.landmarks = {{Eigen::Vector2d(1.0, 0.0), 1e-14 * Eigen::Matrix2d::Identity(), 0.4}};
  options.initial_pose_covariance = 1e-14 * Eigen::Matrix3d::Identity();
  // The proposal's floor is the pose's only spread on a scan: 1e-7 m keeps
  // the distance known to far below the tolerance.
  options.process_noise_floor = 1e-14;
  const auto model = std::make_shared<const SearchRescueModel>(*SearchRescueModel::Create(options));
  FastSlamOptions filter_options;
  filter_options.num_particles = 10;
  FastSlamFilter filter = *FastSlamFilter::Create(model, filter_options, 1);
  const std::vector<bool> bits = {true, true, false, true, false};
  double victim = 1.0;
  double empty = 1.0;
  for (bool bit : bits) {
    SearchRescueObservation observation;
    observation.readings = {{0, 1.0, 0.0}};
    observation.detections = {{0, bit}};
    ASSERT_TRUE(filter.Update(SearchRescueModel::kScan, observation).ok());
    const double p1 = model->DetectionProbability(true, 1.0);
    const double p0 = model->DetectionProbability(false, 1.0);
    victim *= bit ? p1 : 1.0 - p1;
    empty *= bit ? p0 : 1.0 - p0;
  }
  const double expected = 0.4 * victim / (0.4 * victim + 0.6 * empty);
  for (int i = 0; i < filter.num_particles(); ++i) {
    EXPECT_NEAR(filter.victim_probability(i, 0), expected, 1e-6);
  }
  EXPECT_EQ(filter.visited(), std::vector<char>{1});
}

TEST(FastSlamFilterTest, SnapshotRestoredMidEpisodeGoesOnBitForBit) {
  const auto model =
      std::make_shared<const SearchRescueModel>(*SearchRescueModel::Create(SmallMap()));
  const Episode episode = DriveAndScan(*model, 5);
  FastSlamOptions options;
  options.num_particles = 64;
  FastSlamFilter original = *FastSlamFilter::Create(model, options, 9);
  for (int t = 0; t < 4; ++t) {
    ASSERT_TRUE(original.Update(episode.actions[t], episode.observations[t]).ok());
  }
  FastSlamFilter restored = *FastSlamFilter::Create(model, options, 12345);
  ASSERT_TRUE(restored.Restore(original.Snapshot()).ok());
  for (size_t t = 4; t < episode.actions.size(); ++t) {
    ASSERT_TRUE(original.Update(episode.actions[t], episode.observations[t]).ok());
    ASSERT_TRUE(restored.Update(episode.actions[t], episode.observations[t]).ok());
  }
  const FilterSnapshot a = original.Snapshot();
  const FilterSnapshot b = restored.Snapshot();
  EXPECT_EQ(a.sampled, b.sampled);
  EXPECT_EQ(a.means, b.means);
  EXPECT_EQ(a.covariances, b.covariances);
  EXPECT_EQ(a.weights, b.weights);
  EXPECT_EQ(a.step, b.step);

  SirpfOptions sir_options;
  sir_options.num_particles = 500;
  JointSirFilter sir = *JointSirFilter::Create(model, sir_options, 9);
  for (int t = 0; t < 4; ++t) ASSERT_TRUE(sir.Update(episode.actions[t], episode.observations[t]).ok());
  JointSirFilter sir_restored = *JointSirFilter::Create(model, sir_options, 777);
  ASSERT_TRUE(sir_restored.Restore(sir.Snapshot()).ok());
  for (size_t t = 4; t < episode.actions.size(); ++t) {
    ASSERT_TRUE(sir.Update(episode.actions[t], episode.observations[t]).ok());
    ASSERT_TRUE(sir_restored.Update(episode.actions[t], episode.observations[t]).ok());
  }
  EXPECT_EQ(sir.Snapshot().sampled, sir_restored.Snapshot().sampled);
  EXPECT_EQ(sir.Snapshot().weights, sir_restored.Snapshot().weights);
}

TEST(FastSlamFilterTest, SnapshotsThatAreNotTheFiltersAreRefusedAndChangeNothing) {
  const auto model =
      std::make_shared<const SearchRescueModel>(*SearchRescueModel::Create(SmallMap()));
  FastSlamOptions options;
  options.num_particles = 4;
  FastSlamFilter filter = *FastSlamFilter::Create(model, options, 2);
  const FilterSnapshot good = filter.Snapshot();
  const auto refused = [&](FilterSnapshot snapshot, const std::string& field) {
    const absl::Status status = filter.Restore(snapshot);
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << field;
    EXPECT_NE(status.message().find(field), std::string::npos) << status;
    EXPECT_EQ(filter.Snapshot().means, good.means);
  };
  FilterSnapshot s = good;
  s.means.pop_back();
  refused(s, "snapshot.filter.means");
  s = good;
  s.means[2 * 2] = 1.5;  // particle 0's first victim probability
  refused(s, "snapshot.filter.means[4]");
  s = good;
  s.sampled[3] = 1.0;  // particle 0 visited landmark 0, the others not
  refused(s, "snapshot.filter.sampled[8]");
  s = good;
  s.covariances[1] = 5.0;  // Σ_0 no longer symmetric
  refused(s, "snapshot.filter.covariances[0]");
}

TEST(FastSlamFilterTest, BadObservationLeavesTheBeliefAsItWas) {
  const auto model =
      std::make_shared<const SearchRescueModel>(*SearchRescueModel::Create(SmallMap()));
  FastSlamFilter filter = *FastSlamFilter::Create(model, FastSlamOptions(), 4);
  const FilterSnapshot before = filter.Snapshot();
  SearchRescueObservation observation;
  observation.readings = {{0, 1.0, 0.0}};
  observation.detections = {{0, true}};
  const absl::StatusOr<FilterStepReport> report =
      filter.Update(SearchRescueModel::kForward, observation);
  ASSERT_FALSE(report.ok());
  EXPECT_EQ(report.status().code(), absl::StatusCode::kInvalidArgument);
  const FilterSnapshot after = filter.Snapshot();
  EXPECT_EQ(before.sampled, after.sampled);
  EXPECT_EQ(before.means, after.means);
  EXPECT_EQ(before.rng.words, after.rng.words);
  EXPECT_EQ(after.step, 0);
}

TEST(FastSlamFilterTest, AnImpossibleObservationRecoversWithUniformWeights) {
  // No victim at landmark 0 (prior 0) and a detector without false alarms
  // (Φ(−100) = 0): a detection has probability zero in every particle.
  SearchRescueOptions options = SmallMap();
  options.landmarks[0] = {Eigen::Vector2d(1.0, 0.0), 0.01 * Eigen::Matrix2d::Identity(), 0.0};
  options.detection.empty_intercept = -100.0;
  const auto model = std::make_shared<const SearchRescueModel>(*SearchRescueModel::Create(options));
  FastSlamOptions filter_options;
  filter_options.num_particles = 20;
  FastSlamFilter filter = *FastSlamFilter::Create(model, filter_options, 4);
  SearchRescueObservation observation;
  observation.readings = {{0, 1.0, 0.0}};
  observation.detections = {{0, true}};
  const absl::StatusOr<FilterStepReport> report =
      filter.Update(SearchRescueModel::kScan, observation);
  ASSERT_TRUE(report.ok()) << report.status();
  EXPECT_TRUE(report->recovered);
  for (double w : filter.weights()) EXPECT_DOUBLE_EQ(w, 1.0 / 20);
  // The reading was dropped with the bit: the prior's covariance, inflated.
  EXPECT_DOUBLE_EQ(filter.landmark(0, 0).covariance(0, 0),
                   0.01 * filter_options.recovery_covariance_inflation);
  EXPECT_EQ(filter.victim_probability(0, 0), 0.0);
  EXPECT_EQ(filter.visited(), (std::vector<char>{1, 0}));
}

// Φ, written here from its definition (not the model's).
double Phi(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// What a sensor did not report is evidence. One landmark, prior N((2, 0),
// 0.5² I) around a robot at the origin whose pose is known; a scan reads it
// at 1.9 m, bearing 0, and reports no bit: the landmark is beyond the scan
// radius of 2 m. The reference is the filters' documented likelihood
// integrated on a grid over the landmark's plane: prior × N(reading;
// (|l|, ∠l), R) × Φ((|l| − r) / σ_e), σ_e = σ_ρ / 4 (docs/SEARCH_AND_RESCUE.md,
// What the sensors did not report). The SIR filter over the joint state
// must match it; the reading alone would leave 3 times the mass inside.
TEST(JointSirFilterTest, AScanWithoutABitMovesTheLandmarkBeyondTheRadius) {
  SearchRescueOptions options;
  options.landmarks = {{Eigen::Vector2d(2.0, 0.0), 0.25 * Eigen::Matrix2d::Identity(), 0.5}};
  options.initial_pose_covariance = 1e-10 * Eigen::Matrix3d::Identity();
  const auto model = std::make_shared<const SearchRescueModel>(*SearchRescueModel::Create(options));
  const double reading = 1.9;
  const double sigma_range = options.range_noise_stddev;
  const double sigma_bearing = options.bearing_noise_stddev;
  const double radius = options.scan_radius;
  double mass = 0.0;
  double mass_inside = 0.0;
  double mass_reading_only = 0.0;
  double mass_inside_reading_only = 0.0;
  double distance_sum = 0.0;
  constexpr double kStep = 0.005;
  for (double x = -1.0; x <= 5.0; x += kStep) {
    for (double y = -3.0; y <= 3.0; y += kStep) {
      const double prior = std::exp(-0.5 * ((x - 2.0) * (x - 2.0) + y * y) / 0.25);
      const double d = std::hypot(x, y);
      const double bearing = std::atan2(y, x);
      const double read = std::exp(-0.5 * std::pow((reading - d) / sigma_range, 2) -
                                   0.5 * std::pow(bearing / sigma_bearing, 2));
      const double reading_only = prior * read;
      const double posterior = reading_only * Phi((d - radius) / (0.25 * sigma_range));
      mass += posterior;
      distance_sum += posterior * d;
      mass_reading_only += reading_only;
      if (d < radius) {
        mass_inside += posterior;
        mass_inside_reading_only += reading_only;
      }
    }
  }
  const double inside = mass_inside / mass;
  const double inside_reading_only = mass_inside_reading_only / mass_reading_only;
  ASSERT_GT(inside_reading_only, 3.0 * inside);  // the test can tell the two apart
  SirpfOptions sir_options;
  sir_options.num_particles = 200000;
  JointSirFilter filter = *JointSirFilter::Create(model, sir_options, 7);
  SearchRescueObservation observation;
  observation.readings = {{0, reading, 0.0}};
  ASSERT_TRUE(filter.Update(SearchRescueModel::kScan, observation).ok());
  double filter_inside = 0.0;
  double filter_distance = 0.0;
  for (int i = 0; i < filter.num_particles(); ++i) {
    const double* p = filter.particle(i);
    const double d = std::hypot(p[3] - p[0], p[4] - p[1]);
    filter_distance += filter.weights()[i] * d;
    if (d < radius) filter_inside += filter.weights()[i];
  }
  // Monte Carlo error: the posterior keeps tens of thousands of effective
  // particles, so 0.01 in a probability and 5 mm in a mean are > 4 s.e.
  EXPECT_NEAR(filter_inside, inside, 0.01) << "reading only: " << inside_reading_only;
  EXPECT_NEAR(filter_distance, distance_sum / mass, 0.005);
}

// The same for FastSLAM, whose landmark Gaussians keep no such truncation:
// the evidence weighs the poses. A landmark known to 0.1 m at (6.5, 0), the
// pose known but along x (σ = 0.5 m), the sensing range 6 m; a scan that
// reads nothing says the robot is more than 6 m from the landmark. The
// reference: the prior over x times Φ((|l − p| − R) / √(σ_e² + σ_l²))
// (the landmark's spread along the line of sight), on a grid.
TEST(FastSlamFilterTest, ALandmarkNotReadMovesThePoseOutOfItsRange) {
  SearchRescueOptions options;
  options.landmarks = {{Eigen::Vector2d(6.5, 0.0), 0.01 * Eigen::Matrix2d::Identity(), 0.5}};
  options.initial_pose_covariance = Eigen::Vector3d(0.25, 1e-10, 1e-10).asDiagonal();
  const auto model = std::make_shared<const SearchRescueModel>(*SearchRescueModel::Create(options));
  const double edge_sigma = std::sqrt(std::pow(0.25 * options.range_noise_stddev, 2) + 0.01);
  double mass = 0.0;
  double x_sum = 0.0;
  for (double x = -3.0; x <= 3.0; x += 0.001) {
    const double w = std::exp(-0.5 * x * x / 0.25) *
                     Phi((std::abs(6.5 - x) - options.sensing_range) / edge_sigma);
    mass += w;
    x_sum += w * x;
  }
  const double expected_mean = x_sum / mass;
  ASSERT_LT(expected_mean, -0.1);  // far from the prior's 0: the test can fail
  for (PoseProposal proposal : {PoseProposal::kMeasurement, PoseProposal::kMotion}) {
    FastSlamOptions filter_options;
    filter_options.num_particles = 20000;
    filter_options.proposal = proposal;
    filter_options.resample_threshold = 0.0;  // read the weights before any resampling
    FastSlamFilter filter = *FastSlamFilter::Create(model, filter_options, 3);
    ASSERT_TRUE(filter.Update(SearchRescueModel::kScan, SearchRescueObservation()).ok());
    const SearchRescueBeliefSummary belief = filter.Summarize();
    // 20,000 draws of σ 0.5 m, most of them kept: 0.02 m is > 4 s.e.
    EXPECT_NEAR(belief.pose_mean(0), expected_mean, 0.02) << PoseProposalName(proposal);
  }
}

// A landmark no scan has reported on has its prior victim probability
// whatever else the SIR filter learned (only a bit depends on the flag).
// A filter that collapses often (readings of 5 cm and 0.01 rad of a
// landmark known to 0.3 m, resampling at every step) must keep it: the
// share of particles with the flag is a binomial draw of p = 0.3.
TEST(JointSirFilterTest, AnUnscannedLandmarksVictimStaysAtItsPriorThroughCollapses) {
  SearchRescueOptions options = SmallMap();
  options.landmarks[1].victim_probability = 0.3;
  options.range_noise_stddev = 0.05;
  options.bearing_noise_stddev = 0.01;
  const auto model = std::make_shared<const SearchRescueModel>(*SearchRescueModel::Create(options));
  SirpfOptions sir_options;
  sir_options.num_particles = 500;
  sir_options.resample_threshold = 1.0;
  JointSirFilter filter = *JointSirFilter::Create(model, sir_options, 11);
  Rng rng(12);
  SearchRescueState state = model->SampleInitialState(rng);
  double min_ess = 1.0;
  for (int t = 0; t < 30; ++t) {
    const int action = t % 5 == 4 ? SearchRescueModel::kTurnLeft : SearchRescueModel::kForward;
    state = model->SampleTransition(state, action, rng);
    const absl::StatusOr<FilterStepReport> report =
        filter.Update(action, model->SampleObservation(state, action, rng));
    ASSERT_TRUE(report.ok()) << report.status();
    min_ess = std::min(min_ess, report->normalized_ess);
  }
  ASSERT_LT(min_ess, 0.05);  // the filter did collapse
  const SearchRescueBeliefSummary belief = filter.Summarize();
  ASSERT_EQ(belief.visited[1], 0);
  // 4 binomial standard errors at n = 500.
  EXPECT_NEAR(belief.victim_probabilities[1], 0.3, 4.0 * std::sqrt(0.3 * 0.7 / 500));
}

// When no particle explains which landmarks were reported, the SIR filter
// spreads its particles and weighs them again with the same observation
// (not dropped, as on total degeneracy). A landmark known to 0.1 m at 3 m:
// no particle of 2,000 puts it within the 2 m scan radius (Φ(−10) each), and
// a scan reads it at 1.5 m with a bit. The control, a prior of 1 m, has
// particles inside and must not rejuvenate.
TEST(JointSirFilterTest, AReportNoParticleExplainsRejuvenatesAndKeepsTheObservation) {
  for (const double prior_sd : {0.1, 1.0}) {
    SearchRescueOptions options;
    options.landmarks = {
        {Eigen::Vector2d(3.0, 0.0), prior_sd * prior_sd * Eigen::Matrix2d::Identity(), 0.5}};
    options.initial_pose_covariance = 1e-10 * Eigen::Matrix3d::Identity();
    const auto model =
        std::make_shared<const SearchRescueModel>(*SearchRescueModel::Create(options));
    SirpfOptions sir_options;
    sir_options.num_particles = 2000;
    sir_options.resample_threshold = 0.0;  // read the weights as the update left them
    JointSirFilter filter = *JointSirFilter::Create(model, sir_options, 21);
    double nearest = std::numeric_limits<double>::infinity();
    for (int i = 0; i < filter.num_particles(); ++i) {
      const double* p = filter.particle(i);
      nearest = std::min(nearest, std::hypot(p[3] - p[0], p[4] - p[1]));
    }
    // The premise: with the tight prior every particle's bit is more than
    // 4 σ_e (20 cm) beyond the radius, with the wide one some are inside.
    if (prior_sd < 0.5) {
      ASSERT_GT(nearest, options.scan_radius + 0.2);
    } else {
      ASSERT_LT(nearest, options.scan_radius);
    }
    SearchRescueObservation observation;
    observation.readings = {{0, 1.5, 0.0}};
    observation.detections = {{0, true}};
    const absl::StatusOr<FilterStepReport> report =
        filter.Update(SearchRescueModel::kScan, observation);
    ASSERT_TRUE(report.ok()) << report.status();
    EXPECT_EQ(report->recovered, prior_sd < 0.5) << prior_sd;
    double distance = 0.0;
    for (int i = 0; i < filter.num_particles(); ++i) {
      const double* p = filter.particle(i);
      distance += filter.weights()[i] * std::hypot(p[3] - p[0], p[4] - p[1]);
    }
    // The reading pulled the belief toward 1.5 m: the observation was kept.
    EXPECT_LT(distance, 3.0 - prior_sd) << prior_sd;
  }
}

}  // namespace
}  // namespace rbplan
