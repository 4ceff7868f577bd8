#include "core/models/search_rescue/fastslam_filter.h"

#include <cmath>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "absl/strings/str_cat.h"
#include "core/filters/diagnostics.h"
#include "core/math/angles.h"
#include "core/math/gaussian.h"

namespace rbplan {

std::string PoseProposalName(PoseProposal proposal) {
  return proposal == PoseProposal::kMotion ? "motion" : "measurement";
}

absl::StatusOr<PoseProposal> ParsePoseProposal(const std::string& name) {
  if (name == "motion") return PoseProposal::kMotion;
  if (name == "measurement") return PoseProposal::kMeasurement;
  return absl::InvalidArgumentError(
      absl::StrCat("proposal: \"", name, "\" is not one of motion (FastSLAM 1.0), measurement "
                                         "(FastSLAM 2.0)"));
}

std::string LandmarkFilterName(LandmarkFilter filter) {
  return filter == LandmarkFilter::kEkf ? "ekf" : "ukf";
}

absl::StatusOr<LandmarkFilter> ParseLandmarkFilter(const std::string& name) {
  if (name == "ekf") return LandmarkFilter::kEkf;
  if (name == "ukf") return LandmarkFilter::kUkf;
  return absl::InvalidArgumentError(
      absl::StrCat("landmark_filter: \"", name, "\" is not one of ekf, ukf"));
}

absl::Status FastSlamOptions::Validate() const {
  if (num_particles < 1 || num_particles > kMaxParticles) {
    return absl::InvalidArgumentError(absl::StrCat(
        "filter.num_particles: must be in [1, ", kMaxParticles, "], got ", num_particles));
  }
  if (!(resample_threshold >= 0.0 && resample_threshold <= 1.0)) {
    return absl::InvalidArgumentError("filter.resample_threshold: must be in [0, 1]");
  }
  if (!(recovery_covariance_inflation >= 1.0) || !std::isfinite(recovery_covariance_inflation)) {
    return absl::InvalidArgumentError(
        "filter.recovery_covariance_inflation: must be a finite number >= 1");
  }
  return absl::OkStatus();
}

absl::StatusOr<FastSlamFilter> FastSlamFilter::Create(
    std::shared_ptr<const SearchRescueModel> model, const FastSlamOptions& options,
    uint64_t seed) {
  if (model == nullptr) return absl::InvalidArgumentError("model: must not be null");
  if (absl::Status status = options.Validate(); !status.ok()) return status;
  return FastSlamFilter(std::move(model), options, seed);
}

FastSlamFilter::FastSlamFilter(std::shared_ptr<const SearchRescueModel> model,
                               const FastSlamOptions& options, uint64_t seed)
    : model_(std::move(model)),
      options_(options),
      num_landmarks_(model_->num_landmarks()),
      rng_(seed) {
  const int n = options.num_particles;
  const SearchRescueOptions& world = model_->options();
  // The prior: poses drawn from N(pose₀, P₀); every particle's map is the
  // floor plan's prior (the landmarks independent of the pose at the start).
  const Eigen::Matrix3d factor = world.initial_pose_covariance.llt().matrixL();
  poses_.resize(n);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d z;
    for (int k = 0; k < 3; ++k) z(k) = rng_.Normal();
    poses_[i] = world.initial_pose_mean + factor * z;
  }
  landmarks_.resize(static_cast<size_t>(n) * num_landmarks_);
  victims_.resize(landmarks_.size());
  for (int i = 0; i < n; ++i) {
    for (int m = 0; m < num_landmarks_; ++m) {
      const LandmarkPrior& prior = world.landmarks[m];
      landmarks_[static_cast<size_t>(i) * num_landmarks_ + m] = {prior.mean, prior.covariance};
      victims_[static_cast<size_t>(i) * num_landmarks_ + m] = prior.victim_probability;
    }
  }
  weights_.assign(n, 1.0 / n);
  log_weights_.assign(n, -std::log(static_cast<double>(n)));
  visited_.assign(num_landmarks_, 0);
}

double FastSlamFilter::normalized_ess() const { return NormalizedEss(weights_); }

double FastSlamFilter::StepParticle(int i, int action, const SearchRescueObservation& observation,
                                    FilterStepReport* report) {
  const SearchRescueModel& model = *model_;
  const size_t base = static_cast<size_t>(i) * num_landmarks_;
  LandmarkGaussian* map = &next_landmarks_[base];
  double* victims = &next_victims_[base];
  for (int m = 0; m < num_landmarks_; ++m) {
    map[m] = landmarks_[base + m];
    victims[m] = victims_[base + m];
  }
  const Eigen::Vector3d& previous = poses_[i];
  double log_weight = 0.0;
  Eigen::Vector3d pose;
  const bool measurement_proposal =
      options_.proposal == PoseProposal::kMeasurement && !observation.readings.empty();
  if (measurement_proposal) {
    // FastSLAM 2.0's proposal: the motion's Gaussian N(μ, P), each reading
    // folded in by an EKF step over the pose with the landmark's own
    // covariance added to the reading noise, Q_j = R + H_m Σ_j H_mᵀ. The
    // chain of innovations' densities is the weight p(z | x_{t−1}, u).
    Eigen::Vector3d mean = model.MeanMotion(previous, action);
    Eigen::Matrix3d covariance = model.MotionCovariance(previous, action);
    for (const LandmarkReading& reading : observation.readings) {
      const LandmarkGaussian& landmark = map[reading.landmark];
      const Eigen::Vector2d predicted = SearchRescueModel::Measure(mean, landmark.mean);
      const Eigen::Matrix<double, 2, 3> h_pose =
          SearchRescueModel::MeasurementJacobianPose(mean, landmark.mean);
      const Eigen::Matrix2d h_landmark =
          SearchRescueModel::MeasurementJacobianLandmark(mean, landmark.mean);
      const Eigen::Matrix2d q = model.reading_noise_covariance() +
                                h_landmark * landmark.covariance * h_landmark.transpose();
      Eigen::Matrix2d s = h_pose * covariance * h_pose.transpose() + q;
      s = 0.5 * (s + s.transpose()).eval();
      const Eigen::Vector2d innovation(reading.range - predicted(0),
                                       WrapAngle(reading.bearing - predicted(1)));
      log_weight += GaussianLogDensity2(innovation, s);
      const Eigen::Matrix<double, 3, 2> gain = covariance * h_pose.transpose() * s.inverse();
      const Eigen::Matrix3d reduce = Eigen::Matrix3d::Identity() - gain * h_pose;
      mean += gain * innovation;
      covariance = reduce * covariance * reduce.transpose() + gain * q * gain.transpose();
      covariance = 0.5 * (covariance + covariance.transpose()).eval();
    }
    if (RepairCovariance(covariance, model.options().process_noise_floor)) {
      ++report->covariance_repairs;
    }
    const Eigen::Matrix3d factor = covariance.llt().matrixL();
    Eigen::Vector3d z;
    for (int k = 0; k < 3; ++k) z(k) = rng_.Normal();
    pose = mean + factor * z;
  } else {
    pose = model.SampleMotion(previous, action, rng_);
  }
  next_poses_[i] = pose;
  // What the sensors did not report weighs as much as what they did
  // (SearchRescueModel::LogReportProbability): at the drawn pose, every
  // landmark's chance of being in sensing range (and after a scan, in the
  // scan radius), or not, as this step's report says, over the landmark's
  // Gaussian before this step's update. A weight only: a landmark not read
  // keeps its Gaussian (the truncation to "beyond the range" is not
  // Gaussian; the particles that put it inside lose their weight instead).
  const SearchRescueOptions& world = model.options();
  for (int m = 0; m < num_landmarks_; ++m) {
    const DistanceMoments reach = LandmarkDistance(pose, map[m]);
    log_weight += model.LogReportProbability(world.sensing_range, reported_read_[m] != 0,
                                             reach.mean, reach.variance);
    if (action == SearchRescueModel::kScan) {
      log_weight += model.LogReportProbability(world.scan_radius, reported_scanned_[m] != 0,
                                               reach.mean, reach.variance);
    }
  }
  for (const LandmarkReading& reading : observation.readings) {
    const Eigen::Vector2d z(reading.range, reading.bearing);
    LandmarkGaussian* landmark = &map[reading.landmark];
    const double log_likelihood = options_.landmark_filter == LandmarkFilter::kEkf
                                      ? EkfLandmarkUpdate(model, pose, z, landmark)
                                      : UkfLandmarkUpdate(model, pose, z, landmark);
    // FastSLAM 1.0 weighs by the readings given the drawn pose; 2.0 has
    // weighed by their predictive likelihood already.
    if (!measurement_proposal) log_weight += log_likelihood;
  }
  for (const ScanDetection& detection : observation.detections) {
    const double predictive = BernoulliDetectionUpdate(
        model, pose, map[detection.landmark], detection.detected, &victims[detection.landmark]);
    log_weight += std::log(predictive);
  }
  return log_weight;
}

absl::StatusOr<FilterStepReport> FastSlamFilter::Update(
    int action, const SearchRescueObservation& observation) {
  if (absl::Status status = model_->CheckObservation(action, observation); !status.ok()) {
    return status;
  }
  FilterStepReport report;
  const int n = num_particles();
  next_poses_.resize(n);
  next_landmarks_.resize(landmarks_.size());
  next_victims_.resize(victims_.size());
  next_log_weights_.resize(n);
  reported_read_.assign(num_landmarks_, 0);
  reported_scanned_.assign(num_landmarks_, 0);
  for (const LandmarkReading& reading : observation.readings) reported_read_[reading.landmark] = 1;
  for (const ScanDetection& detection : observation.detections) {
    reported_scanned_[detection.landmark] = 1;
  }
  for (int i = 0; i < n; ++i) {
    next_log_weights_[i] = log_weights_[i] + StepParticle(i, action, observation, &report);
  }
  for (const ScanDetection& detection : observation.detections) visited_[detection.landmark] = 1;
  // Line 6: since the previous weights were normalized, the log of the sum
  // is the log marginal likelihood of the observation.
  report.log_marginal_likelihood = NormalizeLogWeights(next_log_weights_, &weights_);
  if (!std::isfinite(report.log_marginal_likelihood)) {
    Recover(action);
    report.recovered = true;
    report.normalized_ess = 1.0;
    ++step_;
    return report;
  }
  poses_.swap(next_poses_);
  landmarks_.swap(next_landmarks_);
  victims_.swap(next_victims_);
  for (int i = 0; i < n; ++i) {
    log_weights_[i] = next_log_weights_[i] - report.log_marginal_likelihood;
  }
  // Lines 7–10.
  report.normalized_ess = NormalizedEss(weights_);
  if (report.normalized_ess < options_.resample_threshold) {
    Resample();
    report.resampled = true;
  }
  ++step_;
  return report;
}

void FastSlamFilter::Recover(int action) {
  const int n = num_particles();
  for (int i = 0; i < n; ++i) poses_[i] = model_->SampleMotion(poses_[i], action, rng_);
  for (LandmarkGaussian& landmark : landmarks_) {
    landmark.covariance *= options_.recovery_covariance_inflation;
  }
  weights_.assign(n, 1.0 / n);
  log_weights_.assign(n, -std::log(static_cast<double>(n)));
}

void FastSlamFilter::Resample() {
  const int n = num_particles();
  rbplan::Resample(options_.resampling, weights_, n, rng_, &ancestors_, &resampling_scratch_);
  for (int i = 0; i < n; ++i) {
    const int from = ancestors_[i];
    next_poses_[i] = poses_[from];
    for (int m = 0; m < num_landmarks_; ++m) {
      next_landmarks_[static_cast<size_t>(i) * num_landmarks_ + m] =
          landmarks_[static_cast<size_t>(from) * num_landmarks_ + m];
      next_victims_[static_cast<size_t>(i) * num_landmarks_ + m] =
          victims_[static_cast<size_t>(from) * num_landmarks_ + m];
    }
  }
  poses_.swap(next_poses_);
  landmarks_.swap(next_landmarks_);
  victims_.swap(next_victims_);
  weights_.assign(n, 1.0 / n);
  log_weights_.assign(n, -std::log(static_cast<double>(n)));
}

SearchRescueBeliefSummary FastSlamFilter::Summarize() const {
  SearchRescueBeliefSummary summary;
  summary.step = step_;
  summary.num_particles = num_particles();
  summary.normalized_ess = normalized_ess();
  SummarizePoses(poses_, weights_, &summary);
  summary.landmarks.resize(num_landmarks_);
  summary.victim_probabilities.assign(num_landmarks_, 0.0);
  summary.visited = visited_;
  for (int m = 0; m < num_landmarks_; ++m) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    double victim = 0.0;
    for (int i = 0; i < num_particles(); ++i) {
      mean += weights_[i] * landmark(i, m).mean;
      victim += weights_[i] * victim_probability(i, m);
    }
    Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
    for (int i = 0; i < num_particles(); ++i) {
      const Eigen::Vector2d deviation = landmark(i, m).mean - mean;
      covariance += weights_[i] * (landmark(i, m).covariance + deviation * deviation.transpose());
    }
    summary.landmarks[m] = {mean, covariance};
    summary.victim_probabilities[m] = victim;
  }
  return summary;
}

SnapshotLayout FastSlamFilter::LayoutFor(int num_landmarks) {
  return SnapshotLayout{3 + num_landmarks, 3 * num_landmarks, 4 * num_landmarks};
}

FilterSnapshot FastSlamFilter::Snapshot() const {
  FilterSnapshot snapshot;
  snapshot.step = step_;
  snapshot.rng = rng_.state();
  for (int i = 0; i < num_particles(); ++i) {
    snapshot.sampled.insert(snapshot.sampled.end(), poses_[i].data(), poses_[i].data() + 3);
    for (int m = 0; m < num_landmarks_; ++m) snapshot.sampled.push_back(visited_[m]);
    for (int m = 0; m < num_landmarks_; ++m) {
      const LandmarkGaussian& l = landmark(i, m);
      snapshot.means.insert(snapshot.means.end(), l.mean.data(), l.mean.data() + 2);
      snapshot.covariances.insert(snapshot.covariances.end(), l.covariance.data(),
                                  l.covariance.data() + 4);
    }
    for (int m = 0; m < num_landmarks_; ++m) snapshot.means.push_back(victim_probability(i, m));
  }
  snapshot.weights = weights_;
  snapshot.log_weights = log_weights_;
  return snapshot;
}

absl::Status FastSlamFilter::Restore(const FilterSnapshot& snapshot) {
  const int n = options_.num_particles;
  const int m_count = num_landmarks_;
  const SnapshotLayout layout = LayoutFor(m_count);
  if (absl::Status status = CheckFilterSnapshotLayout(snapshot, n, layout); !status.ok()) {
    return status;
  }
  std::vector<Eigen::Vector3d> poses(n);
  std::vector<LandmarkGaussian> landmarks(static_cast<size_t>(n) * m_count);
  std::vector<double> victims(landmarks.size());
  std::vector<char> visited(m_count, 0);
  for (int i = 0; i < n; ++i) {
    const double* sampled = &snapshot.sampled[static_cast<size_t>(i) * layout.sampled];
    poses[i] = Eigen::Vector3d(sampled[0], sampled[1], sampled[2]);
    for (int m = 0; m < m_count; ++m) {
      const double flag = sampled[3 + m];
      if (flag != 0.0 && flag != 1.0) {
        return absl::InvalidArgumentError(absl::StrCat(
            "snapshot.filter.sampled[", i * layout.sampled + 3 + m, "]: a visited flag is 0 or 1"));
      }
      if (i == 0) {
        visited[m] = flag == 1.0;
      } else if (visited[m] != (flag == 1.0)) {
        return absl::InvalidArgumentError(
            absl::StrCat("snapshot.filter.sampled[", i * layout.sampled + 3 + m,
                         "]: visited flags are the same in every particle"));
      }
    }
    const double* means = &snapshot.means[static_cast<size_t>(i) * layout.means];
    const double* covariances = &snapshot.covariances[static_cast<size_t>(i) * layout.covariances];
    for (int m = 0; m < m_count; ++m) {
      LandmarkGaussian& l = landmarks[static_cast<size_t>(i) * m_count + m];
      l.mean = Eigen::Vector2d(means[2 * m], means[2 * m + 1]);
      l.covariance = Eigen::Map<const Eigen::Matrix2d>(covariances + 4 * m);
      const double det = l.covariance.determinant();
      if (!(l.covariance(0, 1) == l.covariance(1, 0)) || !(l.covariance(0, 0) > 0.0) ||
          !(det > 0.0)) {
        return absl::InvalidArgumentError(
            absl::StrCat("snapshot.filter.covariances[", i * layout.covariances + 4 * m,
                         "]: a landmark covariance is symmetric positive definite"));
      }
      const double p = means[2 * m_count + m];
      if (!(p >= 0.0 && p <= 1.0)) {
        return absl::InvalidArgumentError(
            absl::StrCat("snapshot.filter.means[", i * layout.means + 2 * m_count + m,
                         "]: a victim probability is in [0, 1]"));
      }
      victims[static_cast<size_t>(i) * m_count + m] = p;
    }
  }
  rng_.Restore(snapshot.rng);  // checked: never the all-zero state
  poses_ = std::move(poses);
  landmarks_ = std::move(landmarks);
  victims_ = std::move(victims);
  visited_ = std::move(visited);
  weights_ = snapshot.weights;
  log_weights_ = snapshot.log_weights;
  step_ = snapshot.step;
  return absl::OkStatus();
}

int64_t FastSlamFilter::BytesPerParticle(int num_landmarks) {
  // Current and next buffers of the pose, the map and the victim
  // probabilities; weight, log weight, next log weight, resampling's sums and
  // an ancestor index.
  return 2 * (int64_t{sizeof(Eigen::Vector3d)} +
              num_landmarks * int64_t{sizeof(LandmarkGaussian) + sizeof(double)}) +
         4 * int64_t{sizeof(double)} + int64_t{sizeof(int)};
}

}  // namespace rbplan
