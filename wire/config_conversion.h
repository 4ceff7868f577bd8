#ifndef RBPLAN_WIRE_CONFIG_CONVERSION_H_
#define RBPLAN_WIRE_CONFIG_CONVERSION_H_

#include <cstdint>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "core/agent/planning_agent.h"
#include "rbplan/v1/config.pb.h"

namespace rbplan::server {

class ScenarioCodecs;

// The server's limits a session config must fit (its --max-particles,
// --max-budget, --default-budget and --workers flags). SessionLimits
// (server/admission) extends it; the store's codec checks stored configs
// against it too.
struct ConfigLimits {
  // Cap on FilterConfig.particles, whatever the filter.
  int max_particles = 20000;
  // Cap on a plan's time budget; also the budget of a plan that names an
  // iteration cap but no budget (the cap bounds it; docs/API.md, the budget
  // rule).
  absl::Duration max_budget = absl::Seconds(10);
  // PlannerConfig.default_budget of a session that sets none: the budget of
  // a plan that names neither a budget nor a cap. Used as
  // min(default_budget, max_budget).
  absl::Duration default_budget = absl::Milliseconds(100);
  // Worker threads, already resolved (>= 1). Also the cap on
  // PlannerConfig.threads: one plan may not take more than the whole pool.
  int workers = 1;
  // The models served (wire/scenario_codec.h); null: ScenarioCodecs::BuiltIn.
  const ScenarioCodecs* models = nullptr;
};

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
    const v1::SessionConfig& config, const ConfigLimits& limits, uint64_t seed_if_unset,
    absl::string_view field_path = "session_config");

// The scenario alone of `config` (the canonical one when unset), read by its
// model's codec in `models` (null: the built-in ones) and validated: what a
// client holding the true world needs (the simulator, the load tester).
absl::StatusOr<std::shared_ptr<const Scenario>> ScenarioFromProto(
    const v1::SessionConfig& config, const ScenarioCodecs* models = nullptr,
    absl::string_view field_path = "session_config");

// SessionSettings → SessionConfig with every field set (Session.config), so
// that a caller sees the values in force and can replay the session from them.
// The scenario is written by its model's codec in `models` (null: the
// built-in ones).
v1::SessionConfig SessionSettingsToProto(const SessionSettings& settings,
                                         const ScenarioCodecs* models = nullptr);

}  // namespace rbplan::server

#endif  // RBPLAN_WIRE_CONFIG_CONVERSION_H_
