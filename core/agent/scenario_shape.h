#ifndef RBPLAN_CORE_AGENT_SCENARIO_SHAPE_H_
#define RBPLAN_CORE_AGENT_SCENARIO_SHAPE_H_

// The sizes a client needs to talk to a session of a scenario, before it
// opens one: what a server lists about each model it serves (ListModels).

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/agent/scenario.h"

namespace rbplan {

struct ScenarioShape {
  // The state's part the particles sample (s^π) and the part each carries as
  // a Gaussian (s^α); together the model's state.
  int sampled_state_dim = 0;
  int analytic_state_dim = 0;
  int observation_dim = 0;
  // The actions by index.
  std::vector<std::string> action_names;
};

// The shape of `scenario`, read off an agent of the default AgentConfig with
// it: the agent is what a session holds, so the numbers are the ones a
// session of the scenario reports. Builds the model and draws an initial
// belief (milliseconds for the built-in models): call it once, not per
// request. INVALID_ARGUMENT naming the field when the scenario or the
// default config does not validate; whatever building the agent returns.
absl::StatusOr<ScenarioShape> DescribeScenarioShape(std::shared_ptr<const Scenario> scenario);

}  // namespace rbplan

#endif  // RBPLAN_CORE_AGENT_SCENARIO_SHAPE_H_
