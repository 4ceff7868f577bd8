#ifndef RBPLAN_CORE_PLANNERS_RB_POMCP_H_
#define RBPLAN_CORE_PLANNERS_RB_POMCP_H_

// RB-POMCP (the paper's appendix): the POMCP control flow of pomcp_search.h
// over Rao-Blackwellized particles. The blue lines are implemented here:
//   line 12  (ŝ', ô, r̂) ← E[G(p, a)] with the Simulate quadrature rule;
//   line 13  p' ← AnalyticalUpdate(p, ŝ', ô, a), the UKF update with ô;
//   line 9   Rollout as in Algorithm 2, with the Rollout quadrature rule.
// The child history is haô, ô keyed by the observation grid.

#include <utility>

#include "core/filters/rb_particle.h"
#include "core/filters/ukf.h"
#include "core/math/rng.h"
#include "core/planners/expected_transition.h"
#include "core/planners/pomcp_search.h"
#include "core/planners/quadrature_source.h"
#include "core/planners/rollout.h"

namespace rbplan {
namespace planner_internal {

// M: the observation length, as RbPomcpowStepper's.
template <typename Model, int M = Eigen::Dynamic>
class RbPomcpStepper {
 public:
  using Particle = RbParticle<Model>;
  using Updater = RbMeasurementUpdater<Model, M>;
  struct Step {
    Particle next;
    ObservationVector observation;
    double reward = 0.0;
    double continuation = 1.0;
  };

  RbPomcpStepper(const Model* model, const AlphaUkf<Model>* ukf,
                 AlphaQuadratureSource<Model> simulate_rule,
                 AlphaQuadratureSource<Model> rollout_rule, const RolloutSettings& rollout)
      : model_(model),
        updater_(model, ukf),
        simulate_rule_(std::move(simulate_rule)),
        rollout_rule_(std::move(rollout_rule)),
        rollout_(rollout) {}

  Step Advance(const Particle& particle, int action, Rng& rng) {
    // Line 12: r̂, p_term and ŝ' with the Simulate rule; ô = ẑ, the UKF's
    // predicted measurement of ŝ' (as in RB-POMCPOW, rb_pomcpow.h).
    ExpectationRequest request;
    request.observation = false;
    request.condition_on_survival = rollout_.condition_on_survival;
    ExpectedTransition<Model, M> expected = SampleExpectedTransition<M>(
        *model_, particle, action, simulate_rule_.Draw(rng), rng, request);
    const typename Updater::Prediction prediction = updater_.Predict(expected.predicted);
    const typename Updater::Observation observation = updater_.PredictedObservation(prediction);
    Step step{expected.predicted, ObservationVector(observation), expected.reward,
              expected.continuation()};
    // Line 13 (skipped when the step is terminal: nothing uses p' then).
    if (step.continuation >= kMinContinuation) {
      step.next = updater_.UpdateFromPrediction(expected.predicted, prediction, observation);
    }
    return step;
  }

  double Rollout(const Particle& particle, int depth, Rng& rng) {
    return RbLeafValue(updater_, particle, depth, rollout_, rollout_rule_, rng);
  }

 private:
  const Model* model_;
  Updater updater_;
  AlphaQuadratureSource<Model> simulate_rule_;
  AlphaQuadratureSource<Model> rollout_rule_;
  RolloutSettings rollout_;
};

template <typename Model, int M = Eigen::Dynamic>
using RbPomcpSearch = PomcpSearch<RbPomcpStepper<Model, M>>;

}  // namespace planner_internal
}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_RB_POMCP_H_
