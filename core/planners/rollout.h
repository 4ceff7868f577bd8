#ifndef RBPLAN_CORE_PLANNERS_ROLLOUT_H_
#define RBPLAN_CORE_PLANNERS_ROLLOUT_H_

// The value of a new leaf (Algorithm 2, line 40): Rollout(p, h, d) (lines
// 12–20), a fixed policy run from the leaf, or a cheaper estimate
// (LeafValueKind: zero, or the model's analytic HeuristicValue).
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

#include <Eigen/Cholesky>
#include <cmath>
#include <utility>

#include "core/filters/rb_particle.h"
#include "core/filters/ukf.h"
#include "core/math/rng.h"
#include "core/planners/expected_transition.h"
#include "core/planners/planner_options.h"
#include "core/planners/quadrature_source.h"

namespace rbplan {
namespace planner_internal {

struct RolloutSettings {
  LeafValueKind leaf = LeafValueKind::kRollout;
  RolloutPolicyKind policy = RolloutPolicyKind::kHeuristic;
  int max_steps = 0;
  double discount = 1.0;
  double epsilon = 0.0;
  bool condition_on_survival = true;
};

// a ~ π_rollout(h, ·) (line 16): uniform, or one of the model's policies
// from the particle's point estimate of the tractable part.
template <typename Model>
int ChooseRolloutAction(const Model& model, RolloutPolicyKind policy,
                        const typename Model::PiState& pi,
                        const typename Model::AlphaState& alpha_estimate, Rng& rng) {
  switch (policy) {
    case RolloutPolicyKind::kHeuristic:
      return model.HeuristicAction(pi, alpha_estimate);
    case RolloutPolicyKind::kGuided:
      return model.GuidedAction(pi, alpha_estimate);
    case RolloutPolicyKind::kRandom:
      break;
  }
  return static_cast<int>(rng.UniformInt(static_cast<uint64_t>(model.num_actions())));
}

// True for a rule that is the single point at the mean: a rollout under it
// reads only the particle's mean, so its analytical updates (whose mean
// change with ô = h(μ') is only the sigma points' second-order term) and its
// ô are skipped — the work no one reads (issue: cheaper RB iterations).
template <int D, int MaxD>
bool IsMeanOnlyRule(const FixedQuadratureRule<D, MaxD>& rule) {
  return rule.size() == 1 && rule.mean_point == 0;
}

// The Rao-Blackwellized rollout: each step is the expected transition under
// the rollout quadrature rule followed by the analytical update with ô, at
// the updater's observation length M.
template <typename Model, int M>
double RbRollout(const RbMeasurementUpdater<Model, M>& updater, RbParticle<Model> particle,
                 int depth, const RolloutSettings& settings, AlphaQuadratureSource<Model>& rule,
                 Rng& rng) {
  const Model& model = updater.model();
  double discount_power = std::pow(settings.discount, depth);  // γ^depth
  double value = 0.0;
  double weight = 1.0;  // γ^t Π (1 − p_term) of the steps so far
  for (int step = 0; step < settings.max_steps; ++step) {
    if (discount_power < settings.epsilon) break;  // lines 13–14
    const int action =
        ChooseRolloutAction(model, settings.policy, particle.pi, particle.mean, rng);  // 16
    const AlphaQuadratureRule<Model>& points = rule.Draw(rng);
    const bool mean_only = IsMeanOnlyRule(points);
    ExpectationRequest request;
    request.observation = !mean_only;
    request.condition_on_survival = settings.condition_on_survival;
    ExpectedTransition<Model, M> expected =
        SampleExpectedTransition<M>(model, particle, action, points, rng, request);  // line 17
    value += weight * expected.reward;  // line 19: r̂ + γ · Rollout(...)
    const double continuation = expected.continuation();
    weight *= settings.discount * continuation;
    discount_power *= settings.discount;
    // The update is only worth doing if another step follows.
    if (continuation < kMinContinuation || step + 1 >= settings.max_steps ||
        discount_power < settings.epsilon) {
      break;
    }
    if (mean_only) {
      particle = std::move(expected.predicted);
    } else {
      particle = updater.Update(expected.predicted, expected.observation);  // line 18
    }
  }
  return value;
}

namespace rollout_internal {

// RbHeuristicValue's sum with the factor and the points at tractable size
// K (the model's, or a fixed kernel size for a run-time-sized model, as
// ComputeExpectedTransitionAt).
template <int K, typename Model>
double HeuristicValueOverGaussian(const Model& model, const RbParticle<Model>& particle,
                                  const AlphaQuadratureRule<Model>& points) {
  static constexpr int kMaxK = K == Eigen::Dynamic ? kMaxAlphaDimOf<Model> : K;
  using AlphaState = VectorOf<K, kMaxK>;
  using AlphaCovariance = SquareMatrixOf<K, kMaxK>;
  const AlphaCovariance covariance = particle.covariance;
  Eigen::LLT<AlphaCovariance> llt(covariance);
  if (llt.info() != Eigen::Success) return model.HeuristicValue(particle.pi, particle.mean);
  const AlphaCovariance factor = llt.matrixL();
  const AlphaState mean = particle.mean;
  double value = 0.0;
  for (int k = 0; k < points.size(); ++k) {
    const AlphaState x =
        mean + factor * expected_transition_internal::RulePoint<K>(points.points, k);
    value += points.weights(k) *
             model.HeuristicValue(particle.pi, expected_transition_internal::AsModelAlpha<Model>(x));
  }
  return value;
}

}  // namespace rollout_internal

// The analytic leaf value of an RB particle: E[HeuristicValue(s^π, s^α)]
// over the particle's Gaussian, by the rollout rule.
template <typename Model>
double RbHeuristicValue(const Model& model, const RbParticle<Model>& particle,
                        AlphaQuadratureSource<Model>& rule, Rng& rng) {
  const AlphaQuadratureRule<Model>& points = rule.Draw(rng);
  if (IsMeanOnlyRule(points)) return model.HeuristicValue(particle.pi, particle.mean);
  if constexpr (Model::kAlphaDim == Eigen::Dynamic) {
    double value = 0.0;
    if (WithFixedKernelDim<kMaxAlphaDimOf<Model>>(AlphaDim(model), [&](auto size_tag) {
          value = rollout_internal::HeuristicValueOverGaussian<decltype(size_tag)::value>(
              model, particle, points);
        })) {
      return value;
    }
  }
  return rollout_internal::HeuristicValueOverGaussian<Model::kAlphaDim>(model, particle, points);
}

// The value of a new leaf (line 40) for an RB particle.
template <typename Model, int M>
double RbLeafValue(const RbMeasurementUpdater<Model, M>& updater,
                   const RbParticle<Model>& particle, int depth, const RolloutSettings& settings,
                   AlphaQuadratureSource<Model>& rule, Rng& rng) {
  switch (settings.leaf) {
    case LeafValueKind::kZero:
      return 0.0;
    case LeafValueKind::kHeuristic:
      return RbHeuristicValue(updater.model(), particle, rule, rng);
    case LeafValueKind::kRollout:
      break;
  }
  return RbRollout(updater, particle, depth, settings, rule, rng);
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
    const int action = ChooseRolloutAction(model, settings.policy, model.PiPart(state),
                                           model.AlphaPart(state), rng);
    state = model.SampleTransition(state, action, rng);
    const StepOutcome outcome =
        model.EvaluateStep(model.PiPart(state), model.AlphaPart(state), action);
    value += weight * outcome.reward;
    if (outcome.terminal) break;
    weight *= settings.discount;
    discount_power *= settings.discount;
  }
  return value;
}

// The value of a new leaf for a full state: the same three choices.
template <typename Model>
double StateLeafValue(const Model& model, const typename Model::State& state, int depth,
                      const RolloutSettings& settings, Rng& rng) {
  switch (settings.leaf) {
    case LeafValueKind::kZero:
      return 0.0;
    case LeafValueKind::kHeuristic:
      return model.HeuristicValue(model.PiPart(state), model.AlphaPart(state));
    case LeafValueKind::kRollout:
      break;
  }
  return StateRollout(model, state, depth, settings, rng);
}

}  // namespace planner_internal
}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_ROLLOUT_H_
