#ifndef RBPLAN_CORE_MODELS_SEARCH_RESCUE_FASTSLAM_FILTER_H_
#define RBPLAN_CORE_MODELS_SEARCH_RESCUE_FASTSLAM_FILTER_H_

// The search-and-rescue RBPF as FastSLAM (Montemerlo et al.; the follow-up
// paper's belief, docs/SEARCH_AND_RESCUE.md, The belief). A particle holds a
// pose; per landmark a 2-D Gaussian and a victim probability — given the
// pose history the landmarks are independent, which is the
// Rao-Blackwellization of Algorithm 1 with s^π the pose and s^α the map and
// the victim flags. One step (Algorithm 1, lines 2–10):
//   FastSLAM 2.0 (PoseProposal::kMeasurement): the pose is drawn from the
//     Gaussian proposal p(x_t | x_{t−1}, u, z) built by folding each reading
//     into the motion's Gaussian in turn (an EKF over the pose, each
//     landmark's own uncertainty in its noise); the weight is the readings'
//     predictive likelihood p(z | x_{t−1}, u) = Π_j p(z_j | z_{<j}, x_{t−1}, u)
//     under that chain;
//   FastSLAM 1.0 (PoseProposal::kMotion): the pose is drawn from the motion
//     model and weighted by Π_j N(z_j; h(x_t, μ_j), H Σ_j Hᵀ + R);
// then each landmark read gets its EKF (or UKF) update from the drawn pose,
// each landmark scanned its Bernoulli update (landmark_update.h), the weight
// the detection bits' predictive probabilities too; normalize, and resample
// below the ESS threshold (line 8).
//
// Visited flags are facts of the observations (a landmark is visited when a
// scan reported on it), the same in every particle: the filter keeps them
// once.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/filters/filter_snapshot.h"
#include "core/filters/filter_step.h"
#include "core/filters/resampling.h"
#include "core/math/rng.h"
#include "core/models/search_rescue/landmark_update.h"
#include "core/models/search_rescue/search_rescue_belief.h"
#include "core/models/search_rescue/search_rescue_model.h"

namespace rbplan {

enum class PoseProposal { kMotion, kMeasurement };  // FastSLAM 1.0, 2.0
enum class LandmarkFilter { kEkf, kUkf };

std::string PoseProposalName(PoseProposal proposal);  // "motion", "measurement"
absl::StatusOr<PoseProposal> ParsePoseProposal(const std::string& name);
std::string LandmarkFilterName(LandmarkFilter filter);  // "ekf", "ukf"
absl::StatusOr<LandmarkFilter> ParseLandmarkFilter(const std::string& name);

struct FastSlamOptions {
  int num_particles = 50;
  double resample_threshold = 0.5;
  ResamplingScheme resampling = ResamplingScheme::kSystematic;
  PoseProposal proposal = PoseProposal::kMeasurement;
  LandmarkFilter landmark_filter = LandmarkFilter::kEkf;
  // On total degeneracy every landmark covariance is multiplied by this.
  double recovery_covariance_inflation = 4.0;
  static constexpr int kMaxParticles = 1000000;

  absl::Status Validate() const;
};

class FastSlamFilter {
 public:
  static absl::StatusOr<FastSlamFilter> Create(std::shared_ptr<const SearchRescueModel> model,
                                               const FastSlamOptions& options, uint64_t seed);

  // One step with the action taken and the observation that followed.
  // INVALID_ARGUMENT (SearchRescueModel::CheckObservation) leaves the belief
  // as it was. When every particle's weight underflows, the observation's
  // readings and bits are dropped: the poses move by the motion model, the
  // weights become uniform, the landmark covariances are inflated
  // (`recovered` in the report); the visited flags still record the scan.
  absl::StatusOr<FilterStepReport> Update(int action, const SearchRescueObservation& observation);

  const SearchRescueModel& model() const { return *model_; }
  const FastSlamOptions& options() const { return options_; }
  int num_particles() const { return static_cast<int>(poses_.size()); }
  int num_landmarks() const { return num_landmarks_; }
  int64_t step() const { return step_; }
  const std::vector<double>& weights() const { return weights_; }
  double normalized_ess() const;
  const Eigen::Vector3d& pose(int particle) const { return poses_[particle]; }
  const LandmarkGaussian& landmark(int particle, int n) const {
    return landmarks_[static_cast<size_t>(particle) * num_landmarks_ + n];
  }
  double victim_probability(int particle, int n) const {
    return victims_[static_cast<size_t>(particle) * num_landmarks_ + n];
  }
  const std::vector<char>& visited() const { return visited_; }

  SearchRescueBeliefSummary Summarize() const;

  // Snapshot layout per particle: sampled = (x, y, θ, v_1..v_N), means =
  // (μ_1, …, μ_N, p_1, …, p_N), covariances = Σ_1..Σ_N column-major.
  FilterSnapshot Snapshot() const;
  // INVALID_ARGUMENT naming the field when the snapshot is not one of this
  // filter's (sizes, non-finite values, a probability outside [0, 1], a
  // covariance not symmetric positive definite, visited flags not 0/1 or
  // differing between particles); the belief is then unchanged.
  absl::Status Restore(const FilterSnapshot& snapshot);
  static SnapshotLayout LayoutFor(int num_landmarks);

  // Bytes one particle holds once the filter has stepped (both buffers).
  static int64_t BytesPerParticle(int num_landmarks);

 private:
  FastSlamFilter(std::shared_ptr<const SearchRescueModel> model, const FastSlamOptions& options,
                 uint64_t seed);

  // Steps particle i from the current buffers into the next ones; returns
  // its log weight increment.
  double StepParticle(int i, int action, const SearchRescueObservation& observation,
                      FilterStepReport* report);
  void Recover(int action);
  void Resample();

  std::shared_ptr<const SearchRescueModel> model_;
  FastSlamOptions options_;
  int num_landmarks_ = 0;
  Rng rng_;
  int64_t step_ = 0;
  std::vector<Eigen::Vector3d> poses_;
  std::vector<LandmarkGaussian> landmarks_;  // particle-major, N per particle
  std::vector<double> victims_;
  std::vector<double> weights_;
  std::vector<double> log_weights_;
  std::vector<char> visited_;
  // This step's report, per landmark: read, scanned (Update's scratch).
  std::vector<char> reported_read_;
  std::vector<char> reported_scanned_;
  // The next step's buffers (swapped in), and resampling's.
  std::vector<Eigen::Vector3d> next_poses_;
  std::vector<LandmarkGaussian> next_landmarks_;
  std::vector<double> next_victims_;
  std::vector<double> next_log_weights_;
  std::vector<int> ancestors_;
  ResamplingScratch resampling_scratch_;
};

}  // namespace rbplan

#endif  // RBPLAN_CORE_MODELS_SEARCH_RESCUE_FASTSLAM_FILTER_H_
