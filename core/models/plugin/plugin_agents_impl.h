#ifndef RBPLAN_CORE_MODELS_PLUGIN_PLUGIN_AGENTS_IMPL_H_
#define RBPLAN_CORE_MODELS_PLUGIN_PLUGIN_AGENTS_IMPL_H_

// The definitions behind plugin_agents.h, included only by the rungs'
// translation units (plugin_agents_<p>x<a>.cc), which instantiate them.

#include <memory>
#include <utility>

#include "core/agent/model_agent.h"
#include "core/models/plugin/plugin_agents.h"
#include "core/models/plugin/plugin_rb_model.h"

namespace rbplan {

template <int MaxPi, int MaxAlpha>
ActionInfo DescribeAction(const BoundedPluginRbModel<MaxPi, MaxAlpha>& model, int index) {
  ActionInfo info;
  info.name = model.plugin().action_name(index);
  return info;
}

template <int MaxPi, int MaxAlpha>
absl::StatusOr<std::unique_ptr<PlanningAgent>> CreateBoundedPluginAgent(
    std::shared_ptr<const PluginModel> model, const AgentConfig& config,
    std::shared_ptr<QuadratureRuleCache> rules) {
  using Model = BoundedPluginRbModel<MaxPi, MaxAlpha>;
  return CreateModelAgent(std::make_shared<const Model>(std::move(model)), config,
                          std::move(rules));
}

template <int MaxPi, int MaxAlpha>
int64_t BoundedPluginBytesPerParticle(FilterKind kind) {
  return ModelBytesPerParticle<BoundedPluginRbModel<MaxPi, MaxAlpha>>(kind);
}

#define RBPLAN_INSTANTIATE_PLUGIN_RUNG(P, A)                                                  \
  template absl::StatusOr<std::unique_ptr<PlanningAgent>> CreateBoundedPluginAgent<P, A>(     \
      std::shared_ptr<const PluginModel>, const AgentConfig&,                                 \
      std::shared_ptr<QuadratureRuleCache>);                                                  \
  template int64_t BoundedPluginBytesPerParticle<P, A>(FilterKind);

}  // namespace rbplan

#endif  // RBPLAN_CORE_MODELS_PLUGIN_PLUGIN_AGENTS_IMPL_H_
