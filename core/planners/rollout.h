#ifndef RBPLAN_CORE_PLANNERS_ROLLOUT_H_
#define RBPLAN_CORE_PLANNERS_ROLLOUT_H_

// Rollout(p, h, d) (Algorithm 2, lines 12–20): the value estimate of a new
// leaf, by running a fixed policy from it.
//
// One definition serves every algorithm. `depth` is the depth of the leaf
// counted from the root (the root is 0). A rollout stops
//   - when γ^depth < ε (lines 13–14), depth growing by one per step;
//   - after max_rollout_depth steps (a hard cap on top of the discount test,
//     which alone never fires when γ = 1);
//   - on a terminal step (continuation 1 − p_term < kMinContinuation).
// The remaining tree depth d of the pseudocode does not bound a rollout: the
// tree's depth limit d_max belongs to the tree, and the rollout estimates the
// value beyond it. Written as a loop: value = Σ_t γ^t Π_{j<t} (1 − p_term,j) r̂_t.

#include <cmath>

#include "core/filters/rb_particle.h"
#include "core/filters/ukf.h"
#include "core/math/rng.h"
#include "core/planners/expected_transition.h"
#include "core/planners/planner_options.h"
#include "core/planners/quadrature_source.h"

namespace rbplan {
namespace planner_internal {

struct RolloutSettings {
  RolloutPolicyKind policy = RolloutPolicyKind::kHeuristic;
  int max_steps = 0;
  double discount = 1.0;
  double epsilon = 0.0;
};

// a ~ π_rollout(h, ·) (line 16): uniform, or the model's heuristic from the
// particle's point estimate of the tractable part.
template <typename Model>
int ChooseRolloutAction(const Model& model, RolloutPolicyKind policy,
                        const typename Model::PiState& pi,
                        const typename Model::AlphaState& alpha_estimate, Rng& rng) {
  if (policy == RolloutPolicyKind::kHeuristic) return model.HeuristicAction(pi, alpha_estimate);
  return static_cast<int>(rng.UniformInt(static_cast<uint64_t>(model.num_actions())));
}

// The Rao-Blackwellized rollout: each step is the expected transition under
// the rollout quadrature rule followed by the analytical update with ô.
template <typename Model>
double RbRollout(const Model& model, const UnscentedKalmanFilter<Model::kAlphaDim>& ukf,
                 RbParticle<Model> particle, int depth, const RolloutSettings& settings,
                 QuadratureSource<Model::kAlphaDim>& rule, Rng& rng) {
  double discount_power = std::pow(settings.discount, depth);  // γ^depth
  double value = 0.0;
  double weight = 1.0;  // γ^t Π (1 − p_term) of the steps so far
  for (int step = 0; step < settings.max_steps; ++step) {
    if (discount_power < settings.epsilon) break;  // lines 13–14
    const int action =
        ChooseRolloutAction(model, settings.policy, particle.pi, particle.mean, rng);  // 16
    const ExpectedTransition<Model> expected =
        SampleExpectedTransition(model, particle, action, rule.Draw(rng), rng);  // line 17
    value += weight * expected.reward;  // line 19: r̂ + γ · Rollout(...)
    const double continuation = expected.continuation();
    weight *= settings.discount * continuation;
    discount_power *= settings.discount;
    // The update is only worth doing if another step follows.
    if (continuation < kMinContinuation || step + 1 >= settings.max_steps ||
        discount_power < settings.epsilon) {
      break;
    }
    particle = AnalyticalUpdate(model, ukf, expected.predicted, expected.observation);  // 18
  }
  return value;
}

// The full-state rollout of POMCP and POMCPOW: sampled transitions; no
// observation is needed because the policy reads the state.
template <typename Model>
double StateRollout(const Model& model, typename Model::State state, int depth,
                    const RolloutSettings& settings, Rng& rng) {
  double discount_power = std::pow(settings.discount, depth);
  double value = 0.0;
  double weight = 1.0;
  for (int step = 0; step < settings.max_steps; ++step) {
    if (discount_power < settings.epsilon) break;
    const int action = ChooseRolloutAction(model, settings.policy, Model::PiPart(state),
                                           Model::AlphaPart(state), rng);
    state = model.SampleTransition(state, action, rng);
    const StepOutcome outcome =
        model.EvaluateStep(Model::PiPart(state), Model::AlphaPart(state), action);
    value += weight * outcome.reward;
    if (outcome.terminal) break;
    weight *= settings.discount;
    discount_power *= settings.discount;
  }
  return value;
}

}  // namespace planner_internal
}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_ROLLOUT_H_
