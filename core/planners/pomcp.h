#ifndef RBPLAN_CORE_PLANNERS_POMCP_H_
#define RBPLAN_CORE_PLANNERS_POMCP_H_

// POMCP over full-state particles (Silver & Veness 2010): the control flow
// of pomcp_search.h with the sampled generative model
//   s' = SampleTransition(s, a), r = EvaluateStep(s', a).reward,
//   o = SampleObservation(s') (keyed by the observation grid).
// A terminal s' ends the simulation with value r.

#include "core/math/rng.h"
#include "core/models/rb_model.h"
#include "core/planners/pomcp_search.h"
#include "core/planners/rollout.h"

namespace rbplan {
namespace planner_internal {

template <typename Model>
class PomcpStepper {
 public:
  using Particle = typename Model::State;
  struct Step {
    Particle next;
    ObservationVector observation;
    double reward = 0.0;
    double continuation = 1.0;
  };

  PomcpStepper(const Model* model, const RolloutSettings& rollout)
      : model_(model), rollout_(rollout) {}

  Step Advance(const Particle& state, int action, Rng& rng) {
    Step step;
    step.next = model_->SampleTransition(state, action, rng);
    const StepOutcome outcome =
        model_->EvaluateStep(model_->PiPart(step.next), model_->AlphaPart(step.next), action);
    step.reward = outcome.reward;
    step.continuation = outcome.terminal ? 0.0 : 1.0;
    // A terminal step ends the simulation: its observation would be unused.
    if (!outcome.terminal) step.observation = model_->SampleObservation(step.next, rng);
    return step;
  }

  double Rollout(const Particle& state, int depth, Rng& rng) {
    return StateLeafValue(*model_, state, depth, rollout_, rng);
  }

 private:
  const Model* model_;
  RolloutSettings rollout_;
};

template <typename Model>
using StatePomcpSearch = PomcpSearch<PomcpStepper<Model>>;

}  // namespace planner_internal
}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_POMCP_H_
