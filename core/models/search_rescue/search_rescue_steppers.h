#ifndef RBPLAN_CORE_MODELS_SEARCH_RESCUE_SEARCH_RESCUE_STEPPERS_H_
#define RBPLAN_CORE_MODELS_SEARCH_RESCUE_SEARCH_RESCUE_STEPPERS_H_

// What one step of the search-and-rescue generative model is inside the
// POMCPOW control flow of core/planners/pomcpow_search.h (its Stepper
// concept), for the two kinds of particle (docs/SEARCH_AND_RESCUE.md,
// Planning):
//
// SarRbStepper — RB-POMCPOW (Algorithm 2) over FastSLAM particles. Line 28,
//   (ŝ', ô, r̂) ← E[G(p, a)]: the pose is drawn from the motion model (s^π,
//   the sampled part); the map and the victims do not move, so the
//   expectation is over the landmark Gaussians and victim probabilities the
//   step reads — and only those: the reward is a sum over landmarks, which
//   are independent given the pose, so E[r] is a sum of 2-D integrals (one
//   per landmark near enough to matter) rather than one over all 2N
//   dimensions. With the Simulate rule (a 2-D Gauss–Hermite or Smolyak
//   rule): P(landmark n within the scan radius) for each unvisited landmark
//   whose mean lies within the radius plus four standard deviations (the
//   others contribute less than 1e-4 each), and the shaping's E|l − p| for
//   the nearest unvisited landmark; exactly over the Bernoulli parts,
//   R0 · p_n · P(in radius). The end of the episode (no victim left
//   unvisited) enters as the probability the episode is still running,
//   1 − Π_unvisited (1 − p_n), on the step's costs and shaping, with no
//   terminal probability on the step (search_rescue_steppers.cc says why).
//   ô: a reading of each
//   landmark whose mean is in sensing range, drawn from its predictive
//   N(h(pose', μ_n), H Σ_n Hᵀ + R) (not the localization planner's
//   certainty-equivalent ẑ, which would make every reading confirm the
//   mean: search_rescue_steppers.cc, SampleReading), and for
//   a scan a detection bit for each landmark drawn within the radius with
//   its probability, the bit drawn from its predictive probability
//   p L₁ + (1 − p) L₀ (a mean of bits is no observation). Line 36,
//   W = Z(o | ŝ'): each reading's density with the landmark's Gaussian
//   integrated out, N(o_n; h(pose', μ_n), H Σ_n Hᵀ + R), times each bit's
//   predictive probability, times for every landmark the probability that
//   it was reported, or not, as o says (SearchRescueModel::
//   LogReportProbability over its distance's moments; after a scan, for the
//   unvisited landmarks, whose bits alone Generate draws). Lines 39, 43: the EKF update of each landmark
//   read and the Bernoulli update of each landmark scanned (as FastSLAM
//   1.0 does, from the drawn pose), the visited flags those o scanned.
//
// SarStateStepper — POMCPOW over full states (from the SIR filter, or drawn
//   from FastSLAM particles: RB-MC-POMCPOW): the model's step and sensor
//   sampled, W = p(o | s').

#include <array>
#include <cmath>
#include <utility>

#include <Eigen/Core>

#include "absl/types/span.h"
#include "core/math/rng.h"
#include "core/models/search_rescue/landmark_update.h"
#include "core/models/search_rescue/search_rescue_model.h"
#include "core/models/search_rescue/search_rescue_particles.h"
#include "core/planners/expected_transition.h"
#include "core/planners/planner_options.h"
#include "core/planners/quadrature_source.h"

namespace rbplan {
namespace sar_internal {

// Line 40's settings (the PlannerOptions that apply to this model).
struct SarLeafSettings {
  LeafValueKind leaf = LeafValueKind::kHeuristic;
  RolloutPolicyKind policy = RolloutPolicyKind::kGuided;
  int max_steps = 50;
  double discount = 0.95;
  double epsilon = 0.01;
};

// A rollout (Algorithm 2, lines 12–20) on a full state from `depth`: the
// greedy searcher (every non-random policy kind) or uniform actions, the
// model's step sampled, until γ^depth < ε, the step cap or a terminal step.
double SarStateRollout(const SearchRescueModel& model, SarStateParticle state, int depth,
                       const SarLeafSettings& settings, Rng& rng);

class SarRbStepper {
 public:
  using Particle = SarRbParticle;
  struct Entry {
    SarRbParticle predicted;  // ŝ': the drawn pose, the map and victims as they were
    double reward = 0.0;      // r̂
    double continuation = 1.0;
    int action = 0;  // a: whether the sensors scanned is part of what o says
  };
  struct Generated {
    Entry entry;
    ObservationVector observation;
  };

  SarRbStepper(const SearchRescueModel* model, QuadratureSource<2> simulate_rule,
               const SarLeafSettings& leaf)
      : model_(model), simulate_rule_(std::move(simulate_rule)), leaf_(leaf) {}

  Generated Generate(const Particle& particle, int action, Rng& rng);
  double LogWeight(const ObservationVector& observation, const Entry& entry) const;
  Particle Update(const Entry& entry, const ObservationVector& observation,
                  bool reuses_last_weight) const;
  double LeafValue(const Entry& entry, const ObservationVector& observation, int depth, Rng& rng);
  // Line 40's value of a particle itself (LeafValue of an updated entry).
  double ParticleLeafValue(const Particle& particle, int depth, Rng& rng);
  static double Reward(const Entry& entry) { return entry.reward; }
  static double Continuation(const Entry& entry) { return entry.continuation; }

  // The tree export: the pose the entry stands for (sampled: no spread).
  using StateVector = Eigen::Vector3d;
  using StateMatrix = Eigen::Matrix3d;
  void EntryMoments(const Entry& entry, const ObservationVector&, StateVector* mean,
                    StateMatrix* covariance) const {
    *mean = entry.predicted.pose;
    covariance->setZero();
  }
  static absl::Span<const int> AngleStateComponents() {
    static constexpr int kHeading[] = {2};
    return kHeading;
  }

 private:
  const SearchRescueModel* model_;
  QuadratureSource<2> simulate_rule_;
  SarLeafSettings leaf_;
};

class SarStateStepper {
 public:
  using Particle = SarStateParticle;
  struct Entry {
    SarStateParticle next;
    double reward = 0.0;
    double continuation = 1.0;  // 0 or 1: the step is sampled
    int action = 0;
  };
  struct Generated {
    Entry entry;
    ObservationVector observation;
  };

  SarStateStepper(const SearchRescueModel* model, const SarLeafSettings& leaf)
      : model_(model), leaf_(leaf) {}

  Generated Generate(const Particle& state, int action, Rng& rng) const;
  double LogWeight(const ObservationVector& observation, const Entry& entry) const {
    return SarStateObservationLogLikelihood(*model_, entry.action, observation, entry.next);
  }
  // The state as it is, its visited flags those its own step set (a full
  // state is one world: an entry drawn into a node whose o scanned other
  // landmarks is weighted by p(o | s') like any other).
  Particle Update(const Entry& entry, const ObservationVector&, bool) const { return entry.next; }
  double LeafValue(const Entry& entry, const ObservationVector& observation, int depth, Rng& rng);
  double ParticleLeafValue(const Particle& state, int depth, Rng& rng);
  static double Reward(const Entry& entry) { return entry.reward; }
  static double Continuation(const Entry& entry) { return entry.continuation; }

  using StateVector = Eigen::Vector3d;
  using StateMatrix = Eigen::Matrix3d;
  void EntryMoments(const Entry& entry, const ObservationVector&, StateVector* mean,
                    StateMatrix* covariance) const {
    *mean = entry.next.pose;
    covariance->setZero();
  }
  static absl::Span<const int> AngleStateComponents() {
    return SarRbStepper::AngleStateComponents();
  }

 private:
  const SearchRescueModel* model_;
  SarLeafSettings leaf_;
};

// POMCP's stepper (core/planners/pomcp_search.h) from a POMCPOW one: RB-POMCP
// over FastSLAM particles from SarRbStepper, POMCP over full states from
// SarStateStepper. Line 12, (ŝ', ô, r̂): the step Generate draws, ô among
// them (the same predictive readings and bits as RB-POMCPOW's); line 13,
// p' ← AnalyticalUpdate(p, ŝ', ô, a): Update with that ô (the landmarks'
// EKF and the victims' Bernoulli updates; a full state as it is); line 9,
// the rollout or heuristic value of p' (ParticleLeafValue).
template <typename PomcpowStepper>
class SarPomcpStepper {
 public:
  using Particle = typename PomcpowStepper::Particle;
  struct Step {
    Particle next;
    ObservationVector observation;
    double reward = 0.0;
    double continuation = 1.0;
  };

  explicit SarPomcpStepper(PomcpowStepper stepper) : stepper_(std::move(stepper)) {}

  Step Advance(const Particle& particle, int action, Rng& rng) {
    typename PomcpowStepper::Generated generated = stepper_.Generate(particle, action, rng);
    Step step;
    step.reward = PomcpowStepper::Reward(generated.entry);
    step.continuation = PomcpowStepper::Continuation(generated.entry);
    // A terminal step has no p' (nothing uses it).
    if (step.continuation >= kMinContinuation) {
      step.next = stepper_.Update(generated.entry, generated.observation, true);
    }
    step.observation = std::move(generated.observation);
    return step;
  }

  double Rollout(const Particle& particle, int depth, Rng& rng) {
    return stepper_.ParticleLeafValue(particle, depth, rng);
  }

 private:
  PomcpowStepper stepper_;
};

}  // namespace sar_internal
}  // namespace rbplan

#endif  // RBPLAN_CORE_MODELS_SEARCH_RESCUE_SEARCH_RESCUE_STEPPERS_H_
