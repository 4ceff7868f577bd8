#ifndef RBPLAN_CORE_MODELS_PLUGIN_PLUGIN_SCENARIO_H_
#define RBPLAN_CORE_MODELS_PLUGIN_PLUGIN_SCENARIO_H_

// A plug-in model's side of the model seam (core/agent/scenario.h): one
// model of a loaded family, made from parameter values the family checked,
// as a Scenario; its agents are CreateModelAgent's over the smallest
// BoundedPluginRbModel that holds its sizes (plugin_agents.h), so every
// filter and planner of the core runs it (docs/MODELS.md).

#include <cstdint>
#include <memory>
#include <string>

#include "core/agent/planning_agent.h"
#include "core/agent/scenario.h"
#include "core/plugin/plugin_model.h"

namespace rbplan {

class PluginScenario final : public Scenario {
 public:
  explicit PluginScenario(std::shared_ptr<const PluginModel> model) : model_(std::move(model)) {}
  const PluginModel& model() const { return *model_; }
  const std::shared_ptr<const PluginModel>& shared_model() const { return model_; }

  const std::string& model_name() const override { return model_->family().name(); }
  // The family checked the values and the shape when it made the model.
  absl::Status Validate() const override { return absl::OkStatus(); }
  int analytic_dim() const override { return model_->shape().analytic_dim; }
  int max_steps() const override { return model_->shape().max_steps; }
  // A heuristic or guided rollout policy the plug-in does not have is
  // refused, naming the field; a leaf value it lacks is worth 0.
  absl::Status ValidateAgentConfig(const AgentConfig& config) const override;
  // A particle of the capacity rung this model runs at.
  int64_t BytesPerParticle(FilterKind kind) const override;
  absl::StatusOr<std::unique_ptr<PlanningAgent>> CreateAgent(
      const AgentConfig& config, const AgentCaches& caches) const override;

 private:
  std::shared_ptr<const PluginModel> model_;
};

// The plug-in model of `scenario`, or null when it is another model's.
const PluginScenario* PluginScenarioOf(const Scenario& scenario);

}  // namespace rbplan

#endif  // RBPLAN_CORE_MODELS_PLUGIN_PLUGIN_SCENARIO_H_
