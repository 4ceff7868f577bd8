#ifndef RBPLAN_SIM_EPISODE_VIEWER_H_
#define RBPLAN_SIM_EPISODE_VIEWER_H_

// rbplan-episode's in-process agent as the viewer's data (docs/VIEWER.md):
// the same frames rbplan-sim writes from the server's answers, taken from
// the agent directly.

#include "client/viewer/viewer_document.h"
#include "core/agent/planning_agent.h"
#include "core/models/localization/localization_model.h"
#include "core/planners/plan_result.h"

namespace rbplan::sim {

viewer::ViewerScenario ViewerScenarioFromOptions(const LocalizationOptions& scenario);

// The agent's current belief, at most `particle_cap` particles drawn.
viewer::ViewerBelief ViewerBeliefFromAgent(const PlanningAgent& agent, int particle_cap);

// `tree_depth` as asked of the plan (-1: none); actions named by the agent.
viewer::ViewerPlan ViewerPlanFromResult(const PlanResult& plan, const PlanningAgent& agent,
                                        int tree_depth);

}  // namespace rbplan::sim

#endif  // RBPLAN_SIM_EPISODE_VIEWER_H_
