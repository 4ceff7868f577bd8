// The search-and-rescue model: its motion against its stated Gaussian, the
// flat observation form both ways, and what CheckObservation refuses.

#include "core/models/search_rescue/search_rescue_model.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "core/math/angles.h"

namespace rbplan {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

SearchRescueModel DefaultModel() { return *SearchRescueModel::Create(SearchRescueOptions()); }

TEST(SearchRescueModelTest, LogNormalCdfIsFiniteAndExactIntoTheTail) {
  // Against log(erfc) wherever erfc is still representable (down to −37),
  // across the switch to the asymptotic series at −30; and far beyond,
  // against the series' leading terms −x²/2 − log(−x √(2π)), which the
  // next term (−1/x²) bounds.
  for (double x = -37.0; x <= 8.0; x += 0.25) {
    const double reference = std::log(0.5 * std::erfc(-x / std::sqrt(2.0)));
    EXPECT_NEAR(LogStandardNormalCdf(x), reference, 1e-12 * std::max(1.0, std::abs(reference)))
        << x;
  }
  for (double x : {-50.0, -200.0, -1e3}) {
    const double leading = -0.5 * x * x - std::log(-x) - 0.5 * std::log(2.0 * kPi);
    EXPECT_TRUE(std::isfinite(LogStandardNormalCdf(x)));
    EXPECT_NEAR(LogStandardNormalCdf(x), leading, 1.01 / (x * x)) << x;
  }
}

TEST(SearchRescueModelTest, ReportLikelihoodSeesWhatWasNotReported) {
  // Far inside an edge a landmark is reported almost surely, far outside
  // almost never (the world's sensor is hard-edged): a scan that reports
  // nothing on a landmark 1 m inside the radius is ~5σ_e improbable, and the
  // same scan is no evidence against a landmark 1 m beyond it.
  const SearchRescueModel model = DefaultModel();
  const SearchRescueOptions& o = model.options();
  const Eigen::Vector3d pose = Eigen::Vector3d::Zero();
  const double nothing[3] = {kNaN, kNaN, kNaN};
  const Eigen::Vector2d inside(o.scan_radius - 1.0, 0.0);
  const Eigen::Vector2d beyond(o.scan_radius + 1.0, 0.0);
  // Both in sensing range: a step that did not read them is nearly impossible.
  EXPECT_LT(model.LandmarkReportLogLikelihood(pose, inside, false, SearchRescueModel::kForward,
                                              nothing),
            std::log(1e-6));
  // A reading without a bit after a scan: the absent bit is what counts.
  const double read_inside[3] = {inside.norm(), 0.0, kNaN};
  const double read_beyond[3] = {beyond.norm(), 0.0, kNaN};
  const double scan_inside =
      model.LandmarkReportLogLikelihood(pose, inside, true, SearchRescueModel::kScan, read_inside);
  const double move_inside = model.LandmarkReportLogLikelihood(
      pose, inside, true, SearchRescueModel::kForward, read_inside);
  const double scan_beyond =
      model.LandmarkReportLogLikelihood(pose, beyond, true, SearchRescueModel::kScan, read_beyond);
  const double move_beyond = model.LandmarkReportLogLikelihood(
      pose, beyond, true, SearchRescueModel::kForward, read_beyond);
  EXPECT_LT(scan_inside - move_inside, std::log(1e-5));
  EXPECT_NEAR(scan_beyond - move_beyond, 0.0, 1e-5);
  // A bit from a landmark beyond the radius is as improbable.
  const double bit_beyond[3] = {beyond.norm(), 0.0, 1.0};
  EXPECT_LT(model.LandmarkReportLogLikelihood(pose, beyond, true, SearchRescueModel::kScan,
                                              bit_beyond) -
                move_beyond,
            std::log(1e-5));
}

TEST(SearchRescueModelTest, MotionSamplesHaveTheStatedMeanAndCovariance) {
  const SearchRescueModel model = DefaultModel();
  const Eigen::Vector3d pose(1.0, -2.0, 0.7);
  for (int action : {SearchRescueModel::kForward, SearchRescueModel::kBackward,
                     SearchRescueModel::kTurnLeft}) {
    Rng rng(7 + action);
    constexpr int kSamples = 200000;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
    for (int i = 0; i < kSamples; ++i) {
      const Eigen::Vector3d next = model.SampleMotion(pose, action, rng);
      sum += next;
      outer += next * next.transpose();
    }
    const Eigen::Vector3d mean = sum / kSamples;
    const Eigen::Matrix3d covariance = outer / kSamples - mean * mean.transpose();
    const Eigen::Vector3d expected_mean = model.MeanMotion(pose, action);
    const Eigen::Matrix3d expected_covariance = model.MotionCovariance(pose, action);
    for (int k = 0; k < 3; ++k) {
      // Four standard errors of a mean of kSamples draws.
      EXPECT_NEAR(mean(k), expected_mean(k),
                  4.0 * std::sqrt(expected_covariance(k, k) / kSamples) + 1e-12)
          << "action " << action << " component " << k;
      for (int j = 0; j < 3; ++j) {
        EXPECT_NEAR(covariance(k, j), expected_covariance(k, j),
                    0.02 * expected_covariance.diagonal().maxCoeff())
            << "action " << action;
      }
    }
  }
  Rng rng(1);
  EXPECT_EQ(model.SampleMotion(pose, SearchRescueModel::kScan, rng), pose);
}

TEST(SearchRescueModelTest, JacobiansMatchFiniteDifferences) {
  const Eigen::Vector3d pose(0.5, 1.0, 2.9);
  const Eigen::Vector2d landmark(-2.0, 3.5);
  const Eigen::Matrix2d by_landmark = SearchRescueModel::MeasurementJacobianLandmark(pose, landmark);
  const Eigen::Matrix<double, 2, 3> by_pose = SearchRescueModel::MeasurementJacobianPose(pose, landmark);
  constexpr double kStep = 1e-6;
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d plus = landmark, minus = landmark;
    plus(k) += kStep;
    minus(k) -= kStep;
    Eigen::Vector2d difference =
        SearchRescueModel::Measure(pose, plus) - SearchRescueModel::Measure(pose, minus);
    difference(1) = WrapAngle(difference(1));
    EXPECT_NEAR(difference(0) / (2 * kStep), by_landmark(0, k), 1e-6);
    EXPECT_NEAR(difference(1) / (2 * kStep), by_landmark(1, k), 1e-6);
  }
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d plus = pose, minus = pose;
    plus(k) += kStep;
    minus(k) -= kStep;
    Eigen::Vector2d difference =
        SearchRescueModel::Measure(plus, landmark) - SearchRescueModel::Measure(minus, landmark);
    difference(1) = WrapAngle(difference(1));
    EXPECT_NEAR(difference(0) / (2 * kStep), by_pose(0, k), 1e-6);
    EXPECT_NEAR(difference(1) / (2 * kStep), by_pose(1, k), 1e-6);
  }
}

TEST(SearchRescueModelTest, FlatObservationRoundTrips) {
  SearchRescueObservation observation;
  observation.readings = {{1, 1.5, -0.3}, {3, 0.4, 3.0}};
  observation.detections = {{3, true}};
  const std::vector<double> flat = FlattenObservation(observation, 4);
  ASSERT_EQ(flat.size(), 12u);
  EXPECT_TRUE(std::isnan(flat[0]) && std::isnan(flat[1]) && std::isnan(flat[2]));
  EXPECT_EQ(flat[3], 1.5);
  EXPECT_EQ(flat[4], -0.3);
  EXPECT_TRUE(std::isnan(flat[5]));
  EXPECT_EQ(flat[11], 1.0);
  const absl::StatusOr<SearchRescueObservation> back = UnflattenObservation(flat, 4);
  ASSERT_TRUE(back.ok()) << back.status();
  ASSERT_EQ(back->readings.size(), 2u);
  EXPECT_EQ(back->readings[1].landmark, 3);
  EXPECT_EQ(back->readings[1].bearing, 3.0);
  ASSERT_EQ(back->detections.size(), 1u);
  EXPECT_TRUE(back->detections[0].detected);
}

TEST(SearchRescueModelTest, FlatObservationRefusesWhatNoObservationIs) {
  const std::vector<std::pair<std::vector<double>, std::string>> cases = {
      {{1.0, 0.0, kNaN}, "expected 6"},
      {{1.0, kNaN, kNaN, kNaN, kNaN, kNaN}, "observation[1]"},
      {{kNaN, kNaN, 0.5, kNaN, kNaN, kNaN}, "observation[2]"},
      {{kNaN, kNaN, kNaN, std::numeric_limits<double>::infinity(), 0.0, kNaN}, "observation[3]"},
  };
  for (const auto& [flat, field] : cases) {
    const absl::StatusOr<SearchRescueObservation> result = UnflattenObservation(flat, 2);
    ASSERT_FALSE(result.ok());
    EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(result.status().message().find(field), std::string::npos) << result.status();
  }
}

TEST(SearchRescueModelTest, CheckObservationNamesTheImplausibleField) {
  const SearchRescueModel model = DefaultModel();  // 4 landmarks, scan radius 2 m
  const auto refused = [&](int action, const SearchRescueObservation& o, const std::string& field) {
    const absl::Status status = model.CheckObservation(action, o);
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << field;
    EXPECT_NE(status.message().find(field), std::string::npos) << status;
  };
  using M = SearchRescueModel;
  refused(M::kForward, {{{4, 1.0, 0.0}}, {}}, "readings[0].landmark");
  refused(M::kForward, {{{1, 1.0, 0.0}, {1, 2.0, 0.0}}, {}}, "readings[1].landmark");
  refused(M::kForward, {{{1, kNaN, 0.0}}, {}}, "readings[0].range");
  refused(M::kForward, {{{1, -2.0, 0.0}}, {}}, "readings[0].range");
  refused(M::kForward, {{{1, 9.0, 0.0}}, {}}, "readings[0].range");
  refused(M::kForward, {{{1, 3.0, 7.0}}, {}}, "readings[0].bearing");
  refused(M::kForward, {{{1, 1.0, 0.0}}, {{1, true}}}, "detections[0]");
  refused(M::kScan, {{{1, 1.0, 0.0}}, {{2, true}}}, "detections[0].landmark");
  refused(M::kScan, {{{1, 1.0, 0.0}}, {{1, true}, {1, false}}}, "detections[1].landmark");
  refused(M::kScan, {{{1, 4.5, 0.0}}, {{1, true}}}, "detections[0].landmark");
  refused(M::kScan, {{{1, 0.5, 0.0}}, {}}, "detections");
  refused(7, {}, "action");
  // Plausible ones pass: a reading just below zero (noise), a scan of a
  // landmark read at the radius, a bearing in [0, 2π).
  EXPECT_TRUE(model.CheckObservation(M::kForward, {{{1, -0.1, 5.0}}, {}}).ok());
  EXPECT_TRUE(model.CheckObservation(M::kScan, {{{0, 2.3, 0.0}, {2, 5.0, 1.0}}, {{0, false}}}).ok());
  EXPECT_TRUE(model.CheckObservation(M::kScan, {{{0, 2.3, 0.0}}, {}}).ok());
}

TEST(SearchRescueModelTest, WorldObservationsPassTheModelsOwnCheck) {
  // Every observation the model's own world produces is plausible to it.
  const SearchRescueModel model = DefaultModel();
  Rng rng(11);
  for (int episode = 0; episode < 50; ++episode) {
    SearchRescueState state = model.SampleInitialState(rng);
    for (int t = 0; t < 40; ++t) {
      const int action = static_cast<int>(rng.UniformInt(SearchRescueModel::kNumActions));
      state = model.SampleTransition(state, action, rng);
      const SearchRescueObservation observation = model.SampleObservation(state, action, rng);
      ASSERT_TRUE(model.CheckObservation(action, observation).ok())
          << model.CheckObservation(action, observation);
    }
  }
}

TEST(SearchRescueModelTest, VictimRewardOnceAndTheEpisodeEndsWhenAllAreFound) {
  SearchRescueOptions options;
  options.landmarks = {{Eigen::Vector2d(1.0, 0.0), Eigen::Matrix2d::Identity(), 0.5},
                       {Eigen::Vector2d(10.0, 0.0), Eigen::Matrix2d::Identity(), 0.5}};
  const SearchRescueModel model = *SearchRescueModel::Create(options);
  SearchRescueState state;
  state.pose = Eigen::Vector3d::Zero();
  state.landmarks = {Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(10.0, 0.0)};
  state.victims = {1, 0};
  state.visited = {0, 0};
  Rng rng(3);
  const SearchRescueState scanned = model.SampleTransition(state, SearchRescueModel::kScan, rng);
  EXPECT_EQ(scanned.visited, (std::vector<char>{1, 0}));
  const SearchRescueModel::Outcome found = model.EvaluateStep(state, SearchRescueModel::kScan, scanned);
  // −step cost + R0 − shaping × 10 m to the only unvisited landmark.
  EXPECT_DOUBLE_EQ(found.reward, -options.step_cost + options.victim_reward -
                                     options.shaping_weight * 10.0);
  EXPECT_TRUE(found.terminal);  // the only victim is found
  const SearchRescueModel::Outcome again =
      model.EvaluateStep(scanned, SearchRescueModel::kScan, scanned);
  EXPECT_DOUBLE_EQ(again.reward, -options.step_cost - options.shaping_weight * 10.0);
  const SearchRescueState moved = model.SampleTransition(state, SearchRescueModel::kForward, rng);
  EXPECT_FALSE(model.EvaluateStep(state, SearchRescueModel::kForward, moved).terminal);
}

TEST(SearchRescueModelTest, OptionsRefuseWhatCannotBeAWorld) {
  const auto refused = [](SearchRescueOptions options, const std::string& field) {
    const absl::Status status = options.Validate();
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << field;
    EXPECT_NE(status.message().find("scenario." + field), std::string::npos) << status;
  };
  SearchRescueOptions o;
  o.scan_radius = 7.0;  // beyond the sensing range
  refused(o, "scan_radius");
  o = SearchRescueOptions();
  o.landmarks.clear();
  refused(o, "landmarks");
  o = SearchRescueOptions();
  o.landmarks.resize(SearchRescueOptions::kMaxLandmarks + 1);
  refused(o, "landmarks");
  o = SearchRescueOptions();
  o.landmarks[2].covariance << 1.0, 2.0, 2.0, 1.0;  // not positive definite
  refused(o, "landmarks[2].covariance");
  o = SearchRescueOptions();
  o.landmarks[1].victim_probability = 1.5;
  refused(o, "landmarks[1].victim_probability");
  o = SearchRescueOptions();
  o.discount = 0.0;
  refused(o, "discount");
  EXPECT_TRUE(SearchRescueOptions().Validate().ok());
}

}  // namespace
}  // namespace rbplan
