#include "core/agent/scenario_shape.h"

#include <utility>

#include "core/agent/planning_agent.h"
#include "core/quadrature/rule_cache.h"

namespace rbplan {

absl::StatusOr<ScenarioShape> DescribeScenarioShape(std::shared_ptr<const Scenario> scenario) {
  AgentConfig config;
  config.scenario = std::move(scenario);
  // Create validates the config. A rule cache of its own: the rules built
  // here serve this one agent, dropped on return.
  absl::StatusOr<std::unique_ptr<PlanningAgent>> agent =
      PlanningAgent::Create(config, std::make_shared<QuadratureRuleCache>());
  if (!agent.ok()) return agent.status();
  ScenarioShape shape;
  shape.analytic_state_dim = config.scenario->analytic_dim();
  shape.sampled_state_dim = (*agent)->state_dim() - shape.analytic_state_dim;
  shape.observation_dim = (*agent)->observation_dim();
  for (int i = 0; i < (*agent)->num_actions(); ++i) {
    shape.action_names.push_back((*agent)->action(i).name);
  }
  return shape;
}

}  // namespace rbplan
