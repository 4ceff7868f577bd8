#ifndef RBPLAN_SERVER_STORE_SESSION_RECORD_H_
#define RBPLAN_SERVER_STORE_SESSION_RECORD_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/agent/planning_agent.h"
#include "rbplan/v1/planning_service.pb.h"
#include "rbplan/v1/session.pb.h"
#include "wire/config_conversion.h"

namespace rbplan::server {

// The last update applied to a session, kept so that a retry of it (same
// expected_step, action and observation) gets the same answer instead of a
// second step (docs/API.md, expected_step).
struct AppliedUpdate {
  int64_t expected_step = 0;
  int action = 0;
  std::vector<double> observation;
  v1::UpdateBeliefResponse response;
};

// What a SessionStore keeps of one session. Records are immutable once
// stored: an update builds a new record around a new agent (copy on write),
// so readers holding the old one never see a half-applied step.
struct SessionRecord {
  // The resource as GetSession returns it: name, resolved config, step,
  // belief summary, actions, times.
  v1::Session resource;
  SessionSettings settings;
  std::shared_ptr<const PlanningAgent> agent;
  std::optional<AppliedUpdate> last_update;
  // The principal that created it (Principal::name; empty: anonymous). Only
  // it may drive the session; others get NOT_FOUND.
  std::string owner;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_STORE_SESSION_RECORD_H_
