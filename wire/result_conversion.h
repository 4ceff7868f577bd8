#ifndef RBPLAN_WIRE_RESULT_CONVERSION_H_
#define RBPLAN_WIRE_RESULT_CONVERSION_H_

#include <cstdint>
#include <string>

#include "absl/time/time.h"
#include "core/agent/planning_agent.h"
#include "rbplan/v1/belief.pb.h"
#include "rbplan/v1/planning_service.pb.h"
#include "rbplan/v1/session.pb.h"

namespace rbplan::server {

// What the core computed, as the wire carries it.

v1::BeliefSummary BeliefSummaryToProto(const BeliefSummary& summary);

v1::UpdateBeliefResponse UpdateBeliefResponseFromReport(const FilterStepReport& report,
                                                        const BeliefSummary& summary);

// How a plan was run, beside what it found.
struct PlanRunInfo {
  int64_t step = 0;
  absl::Duration effective_budget;
  int64_t max_iterations = 0;
  absl::Duration queue_wait;
};

v1::PlanResponse PlanResponseFromResult(const PlanResult& result, const PlanningAgent& agent,
                                        const PlanRunInfo& info);

// The particles of `agent`'s belief as the resource "sessions/{id}/belief".
v1::Belief BeliefToProto(const std::string& session_name, const PlanningAgent& agent);

// Fills the parts of a Session that come from the agent: actions,
// observation_dim, step and belief summary.
void FillSessionFromAgent(const PlanningAgent& agent, v1::Session* session);

}  // namespace rbplan::server

#endif  // RBPLAN_WIRE_RESULT_CONVERSION_H_
