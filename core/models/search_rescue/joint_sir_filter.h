#ifndef RBPLAN_CORE_MODELS_SEARCH_RESCUE_JOINT_SIR_FILTER_H_
#define RBPLAN_CORE_MODELS_SEARCH_RESCUE_JOINT_SIR_FILTER_H_

// The bootstrap (SIR) filter over the whole search-and-rescue state: a
// particle is (x, y, θ, l_1, …, l_N, e_1, …, e_N), 3 + 3N numbers, the
// landmarks' positions and the victim bits sampled like the pose. The
// baseline the FastSLAM belief is measured against (docs/SEARCH_AND_RESCUE.md,
// Belief quality): proposal = the transition (the pose moves, the map and
// the victims stay), weight = the readings' and the bits' likelihood given
// the whole state, adaptive resampling on normalized ESS, then the
// regularization of SirpfOptions (a jitter N(0, h² Ĉ) of the continuous
// components, Ĉ their weighted covariance before resampling; the victim
// bits, discrete, are only resampled). Static components get no process
// noise: past the jitter, a SIR filter can only lose map hypotheses — the
// particle deprivation the Rao-Blackwellized belief avoids.

#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/filters/filter_snapshot.h"
#include "core/filters/filter_step.h"
#include "core/filters/resampling.h"
#include "core/filters/sir_particle_filter.h"
#include "core/math/rng.h"
#include "core/models/search_rescue/search_rescue_belief.h"
#include "core/models/search_rescue/search_rescue_model.h"

namespace rbplan {

class JointSirFilter {
 public:
  static absl::StatusOr<JointSirFilter> Create(std::shared_ptr<const SearchRescueModel> model,
                                               const SirpfOptions& options, uint64_t seed);

  // As FastSlamFilter::Update; on total degeneracy the observation is
  // dropped, the weights become uniform and the continuous components are
  // spread by the recovery kernel. When no particle gives the report's
  // presence part (which landmarks were read and scanned) a probability of
  // kInconsistentPresence or more, the particles are first spread by the
  // recovery kernel and weighed again (report.recovered).
  absl::StatusOr<FilterStepReport> Update(int action, const SearchRescueObservation& observation);
  static constexpr double kInconsistentPresence = 1e-3;

  const SearchRescueModel& model() const { return *model_; }
  int num_particles() const { return static_cast<int>(weights_.size()); }
  int num_landmarks() const { return num_landmarks_; }
  // 3 + 3N.
  int particle_dim() const { return particle_dim_; }
  int64_t step() const { return step_; }
  const std::vector<double>& weights() const { return weights_; }
  double normalized_ess() const;
  // Particle i as (x, y, θ, l_1x, l_1y, …, e_1, …).
  const double* particle(int i) const { return &particles_[static_cast<size_t>(i) * particle_dim_]; }
  const std::vector<char>& visited() const { return visited_; }

  // Landmark covariances are the particles' spread; victim probabilities the
  // weighted share of particles with e_n = 1.
  SearchRescueBeliefSummary Summarize() const;

  // Layout per particle: sampled = the particle's 3 + 3N numbers and the N
  // visited flags; no Gaussian part.
  FilterSnapshot Snapshot() const;
  absl::Status Restore(const FilterSnapshot& snapshot);
  static SnapshotLayout LayoutFor(int num_landmarks);

  static int64_t BytesPerParticle(int num_landmarks);

 private:
  JointSirFilter(std::shared_ptr<const SearchRescueModel> model, const SirpfOptions& options,
                 uint64_t seed);

  // log p(o | s) of the whole state: SearchRescueModel::LandmarkReportLogLikelihood
  // summed over the landmarks, o in its flat form; its presence part
  // (LandmarkPresenceLogProbability summed) into *presence.
  double LogLikelihood(const double* particle, int action,
                       const std::vector<double>& flat_observation, double* presence) const;
  // next_log_weights_ from log_weights_ and every particle's likelihood;
  // the largest presence part.
  double WeighAll(int action, const std::vector<double>& flat_observation);
  // After resampling: every particle's flag of each landmark no scan has
  // reported on, drawn from its prior (an exact Gibbs move).
  void RedrawUnscannedVictims();
  // The weighted covariance of the continuous components (pose and map).
  Eigen::MatrixXd ContinuousCovariance(const std::vector<double>& weights) const;
  void Jitter(const Eigen::MatrixXd& covariance, double bandwidth);

  std::shared_ptr<const SearchRescueModel> model_;
  SirpfOptions options_;
  int num_landmarks_ = 0;
  int particle_dim_ = 0;
  int continuous_dim_ = 0;
  Rng rng_;
  int64_t step_ = 0;
  std::vector<double> particles_;  // particle-major, particle_dim_ each
  std::vector<double> weights_;
  std::vector<double> log_weights_;
  std::vector<char> visited_;
  std::vector<double> next_particles_;
  std::vector<double> next_log_weights_;
  std::vector<int> ancestors_;
  ResamplingScratch resampling_scratch_;
};

}  // namespace rbplan

#endif  // RBPLAN_CORE_MODELS_SEARCH_RESCUE_JOINT_SIR_FILTER_H_
