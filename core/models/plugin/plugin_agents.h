#ifndef RBPLAN_CORE_MODELS_PLUGIN_PLUGIN_AGENTS_H_
#define RBPLAN_CORE_MODELS_PLUGIN_PLUGIN_AGENTS_H_

// The agents of plug-in models, one capacity rung at a time. A run-time-sized
// model's particles, kernels and tree nodes are laid out for its capacities,
// not its sizes (core/models/rb_model.h), so a small model at the ABI's
// bounds (8 sampled, 16 analytic components) would pay for 24; the ladder
// below gives each model the smallest rung that holds it. Each rung is
// compiled once, in its own translation unit (plugin_agents_<p>x<a>.cc):
// every filter and planner is instantiated per rung.

#include <cstdint>
#include <memory>

#include "absl/status/statusor.h"
#include "core/agent/planning_agent.h"
#include "core/agent/scenario.h"
#include "core/plugin/plugin_model.h"
#include "core/quadrature/rule_cache.h"

namespace rbplan {

// The agent of `config` over `model` at capacities (MaxPi, MaxAlpha), which
// hold the model's sizes.
template <int MaxPi, int MaxAlpha>
absl::StatusOr<std::unique_ptr<PlanningAgent>> CreateBoundedPluginAgent(
    std::shared_ptr<const PluginModel> model, const AgentConfig& config,
    std::shared_ptr<QuadratureRuleCache> rules);
template <int MaxPi, int MaxAlpha>
int64_t BoundedPluginBytesPerParticle(FilterKind kind);

// The rungs (sampled, analytic capacity): a small one (the light-dark
// example up to d = 5), and the ABI's bounds. Each rung costs minutes of
// compilation (every filter and planner again), so the ladder is short.
#define RBPLAN_PLUGIN_CAPACITY_RUNGS(X) X(2, 4) X(8, 16)

#define RBPLAN_DECLARE_PLUGIN_RUNG(P, A)                                                     \
  extern template absl::StatusOr<std::unique_ptr<PlanningAgent>> CreateBoundedPluginAgent<P, A>( \
      std::shared_ptr<const PluginModel>, const AgentConfig&,                                \
      std::shared_ptr<QuadratureRuleCache>);                                                 \
  extern template int64_t BoundedPluginBytesPerParticle<P, A>(FilterKind);
RBPLAN_PLUGIN_CAPACITY_RUNGS(RBPLAN_DECLARE_PLUGIN_RUNG)
#undef RBPLAN_DECLARE_PLUGIN_RUNG

}  // namespace rbplan

#endif  // RBPLAN_CORE_MODELS_PLUGIN_PLUGIN_AGENTS_H_
