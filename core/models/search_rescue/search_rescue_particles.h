#ifndef RBPLAN_CORE_MODELS_SEARCH_RESCUE_SEARCH_RESCUE_PARTICLES_H_
#define RBPLAN_CORE_MODELS_SEARCH_RESCUE_SEARCH_RESCUE_PARTICLES_H_

// The particles the search-and-rescue planners carry down their trees, of a
// fixed capacity (SearchRescueOptions::kMaxLandmarks) so that a simulation
// step allocates nothing — for both kinds alike, so that neither planner is
// charged an allocator the other is spared — and the steps of the model on
// them (docs/SEARCH_AND_RESCUE.md, Planning).

#include <array>
#include <cmath>

#include <Eigen/Core>

#include "absl/types/span.h"
#include "core/math/rng.h"
#include "core/models/rb_model.h"
#include "core/models/search_rescue/landmark_update.h"
#include "core/models/search_rescue/search_rescue_model.h"

namespace rbplan {

inline constexpr int kSarCapacity = SearchRescueOptions::kMaxLandmarks;
static_assert(3 * kSarCapacity <= kMaxObservationDim,
              "a search-and-rescue observation (3 numbers per landmark) fits an ObservationVector");

// A Rao-Blackwellized particle: FastSLAM's (pose; per landmark a Gaussian
// and a victim probability) with its own visited flags, which differ
// between the branches of a tree.
struct SarRbParticle {
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();
  int num_landmarks = 0;
  std::array<LandmarkGaussian, kSarCapacity> landmarks;
  std::array<double, kSarCapacity> victim_probabilities{};
  std::array<char, kSarCapacity> visited{};
};

// A full state (the SIR filter's particle, or one drawn from an RB one).
struct SarStateParticle {
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();
  int num_landmarks = 0;
  std::array<Eigen::Vector2d, kSarCapacity> landmarks;
  std::array<char, kSarCapacity> victims{};
  std::array<char, kSarCapacity> visited{};
};

// A full state from an RB particle: the pose as it is, each landmark drawn
// from its Gaussian and each victim flag from its probability (the
// follow-up paper's RB-MC-POMCPOW arm).
SarStateParticle SampleSarState(const SarRbParticle& particle, Rng& rng);

// The flat observation (FlattenObservation's form) as the trees key it.
ObservationVector SarObservationVector(const SearchRescueObservation& observation,
                                       int num_landmarks);
inline bool SarHasReading(const ObservationVector& o, int n) { return !std::isnan(o(3 * n)); }
inline bool SarHasDetection(const ObservationVector& o, int n) {
  return !std::isnan(o(3 * n + 2));
}

// The lower Cholesky factor of a 2 × 2 covariance, in closed form.
Eigen::Matrix2d SarCholesky2(const Eigen::Matrix2d& covariance);

// One step of the model on a full state: the pose moves, a scan marks the
// landmarks within the scan radius visited; the reward (as
// SearchRescueModel::EvaluateStep) and whether the step ends the episode.
struct SarStateStep {
  double reward = 0.0;
  bool terminal = false;
};
SarStateStep StepSarState(const SearchRescueModel& model, int action, Rng& rng,
                          SarStateParticle* state);
// The observation that follows a step, noise drawn (the world's sensor).
ObservationVector SampleSarObservation(const SearchRescueModel& model,
                                       const SarStateParticle& next, int action, Rng& rng);
// log p(o | s') after `action`: SearchRescueModel::LandmarkReportLogLikelihood
// summed over the landmarks (what was reported and what was not), as the
// SIR filter weighs.
double SarStateObservationLogLikelihood(const SearchRescueModel& model, int action,
                                        const ObservationVector& o, const SarStateParticle& next);

// The greedy searcher's action from a believed map (means for an RB
// particle, the positions for a state).
int SarGreedyAction(const SearchRescueModel& model, const SarRbParticle& particle);
int SarGreedyAction(const SearchRescueModel& model, const SarStateParticle& state);

// The analytic leaf value: the discounted return of visiting the unvisited
// landmarks in greedy nearest-first order at full speed with the noise at
// its mean and scanning each once — R0 × (victim probability) × P(in the
// scan radius) at each, the step and motion costs on the way times the
// probability that a victim is still left (the episode runs), the shaping
// left out (an optimistic estimate, no sampling). A landmark known to
// σ (its spread along the line of approach, from `covariances`; none for
// a full state) is approached to r − 1.645 σ (at most to within
// kGreedyScanShare of the radius r, at least to it), where the scan covers
// it w.p. Φ((r − reach) / σ) — 95 % unless it is so uncertain that standing
// on its mean leaves it outside: the leaf then values the scan as the
// step will. Stops where γ^t < `epsilon`.
double SarHeuristicValue(const SearchRescueModel& model, const Eigen::Vector3d& pose,
                         absl::Span<const Eigen::Vector2d> landmarks,
                         absl::Span<const Eigen::Matrix2d> covariances,
                         absl::Span<const double> victim_probabilities,
                         absl::Span<const char> visited, double epsilon);
double SarHeuristicValue(const SearchRescueModel& model, const SarRbParticle& particle,
                         double epsilon);
double SarHeuristicValue(const SearchRescueModel& model, const SarStateParticle& state,
                         double epsilon);

}  // namespace rbplan

#endif  // RBPLAN_CORE_MODELS_SEARCH_RESCUE_SEARCH_RESCUE_PARTICLES_H_
