#ifndef RBPLAN_CORE_PLANNERS_POMCPOW_H_
#define RBPLAN_CORE_PLANNERS_POMCPOW_H_

// POMCPOW over full-state particles (Sunberg & Kochenderfer 2018): the
// control flow of pomcpow_search.h with the sampled generative model
//   s' = SampleTransition(s, a), o = SampleObservation(s'),
//   r  = EvaluateStep(s', a).reward,
// B(hao) of full states and W(hao) = ObservationLogLikelihood(o | s') (kept
// in log space). A terminal s' has no continuation (value r), and the
// rollout samples full states too. This is both the SIRPF baseline and,
// with root states drawn from RBPF particles, the paper's third arm.

#include "core/math/rng.h"
#include "core/models/rb_model.h"
#include "core/planners/pomcpow_search.h"
#include "core/planners/rollout.h"
#include "core/planners/tree_export.h"

namespace rbplan {
namespace planner_internal {

template <typename Model>
class PomcpowStepper {
 public:
  using Particle = typename Model::State;
  struct Entry {
    typename Model::State state;  // s'
    double reward = 0.0;          // r
    double continuation = 1.0;    // 0 when s' is terminal
  };
  struct Generated {
    Entry entry;
    ObservationVector observation;  // o
  };

  PomcpowStepper(const Model* model, const RolloutSettings& rollout)
      : model_(model), rollout_(rollout) {}

  // (s', o, r) ~ G(s, a).
  Generated Generate(const Particle& state, int action, Rng& rng) {
    Generated generated;
    generated.entry.state = model_->SampleTransition(state, action, rng);
    const StepOutcome outcome = model_->EvaluateStep(
        model_->PiPart(generated.entry.state), model_->AlphaPart(generated.entry.state), action);
    generated.entry.reward = outcome.reward;
    generated.entry.continuation = outcome.terminal ? 0.0 : 1.0;
    generated.observation = model_->SampleObservation(generated.entry.state, rng);
    return generated;
  }

  // Z(o | s, a, s') = p(o | s').
  double LogWeight(const ObservationVector& observation, const Entry& entry) {
    return model_->ObservationLogLikelihood(observation, entry.state);
  }

  // A full state needs no update: the particle is s' itself.
  Particle Update(const Entry& entry, const ObservationVector& /*observation*/,
                  bool /*reuses_last_weight*/) {
    return entry.state;
  }

  double LeafValue(const Entry& entry, const ObservationVector& /*observation*/, int depth,
                   Rng& rng) {
    return StateLeafValue(*model_, entry.state, depth, rollout_, rng);
  }

  static double Reward(const Entry& entry) { return entry.reward; }
  static double Continuation(const Entry& entry) { return entry.continuation; }

  // The tree export: B(hao)'s particle is s' itself, a point.
  using StateVector = typename Model::State;
  using StateMatrix = StateCovarianceOf<Model>;
  void EntryMoments(const Entry& entry, const ObservationVector& /*observation*/, StateVector* mean,
                    StateMatrix* covariance) const {
    *mean = entry.state;
    const int state_dim = StateDim(*model_);
    covariance->setZero(state_dim, state_dim);
  }
  absl::Span<const int> AngleStateComponents() const {
    return rbplan::AngleStateComponents(*model_);
  }

 private:
  const Model* model_;
  RolloutSettings rollout_;
};

template <typename Model>
using StatePomcpowSearch = PomcpowSearch<PomcpowStepper<Model>>;

}  // namespace planner_internal
}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_POMCPOW_H_
