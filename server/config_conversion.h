#ifndef RBPLAN_SERVER_CONFIG_CONVERSION_H_
#define RBPLAN_SERVER_CONFIG_CONVERSION_H_

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "core/agent/planning_agent.h"
#include "rbplan/v1/config.pb.h"
#include "server/session_limits.h"

namespace rbplan::server {

// Everything a session is made of, resolved: the core's agent configuration
// plus what only the service knows (the budget of a plan that names none).
struct SessionSettings {
  AgentConfig agent;
  // PlannerConfig.default_budget: the budget of a plan that names neither a
  // budget nor an iteration cap.
  absl::Duration default_budget = absl::Milliseconds(100);
  // PlannerConfig.max_iterations: the iteration cap of a plan that names
  // none; 0: no cap, such a plan searches until its budget.
  int64_t iteration_cap = 0;
};

// SessionConfig → SessionSettings. Unset fields take the core's defaults
// (the filter's particle count and the planner algorithm depend on the filter
// kind); an unset seed becomes `seed_if_unset`. Every bad field, including one
// over a server limit, is INVALID_ARGUMENT whose message starts with the
// field's proto path under `field_path`, e.g.
// "session_config.filter.particles: must be <= 20000 (server --max-particles), got 50000".
absl::StatusOr<SessionSettings> SessionSettingsFromProto(
    const v1::SessionConfig& config, const SessionLimits& limits, uint64_t seed_if_unset,
    absl::string_view field_path = "session_config");

// SessionSettings → SessionConfig with every field set (Session.config), so
// that a caller sees the values in force and can replay the session from them.
v1::SessionConfig SessionSettingsToProto(const SessionSettings& settings);

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_CONFIG_CONVERSION_H_
