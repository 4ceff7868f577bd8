#include "core/agent/planning_agent.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "core/planners/planner_options.h"

namespace rbplan {

absl::Duration EstimatedAgentBuildTime(const AgentConfig& config) {
  return absl::Microseconds(100) + config.num_particles() * absl::Microseconds(2);
}

AgentMemoryEstimate EstimateAgentMemory(const AgentConfig& config) {
  // The model, the planner and its options, the session record and its
  // protobuf resource: about 28 KiB in-process for the canonical scenario
  // (PlanningAgentTest.MemoryEstimateBoundsWhatAnAgentAllocates), kept with a
  // margin for the service's record and larger scenarios.
  constexpr int64_t kFixedBytes = 64 * 1024;
  AgentMemoryEstimate estimate;
  estimate.own_bytes = kFixedBytes;
  if (config.scenario == nullptr) return estimate;
  estimate.own_bytes += static_cast<int64_t>(config.num_particles()) *
                        config.scenario->BytesPerParticle(config.filter);
  estimate.table_key = config.scenario->ModelTableKey();
  estimate.table_bytes = config.scenario->ModelBytes();
  return estimate;
}

int64_t EstimatedAgentMemoryBytes(const AgentConfig& config) {
  return EstimateAgentMemory(config).total();
}

std::string FilterKindName(FilterKind kind) {
  switch (kind) {
    case FilterKind::kRbpf:
      return "rbpf";
    case FilterKind::kSirpf:
      return "sirpf";
  }
  return "unknown";
}

absl::StatusOr<FilterKind> ParseFilterKind(const std::string& name) {
  if (name == "rbpf") return FilterKind::kRbpf;
  if (name == "sirpf") return FilterKind::kSirpf;
  return absl::InvalidArgumentError(
      absl::StrCat("filter: unknown kind \"", name, "\" (expected rbpf or sirpf)"));
}

absl::Status AgentConfig::Validate() const {
  if (scenario == nullptr) return absl::InvalidArgumentError("scenario: must be set");
  if (absl::Status status = scenario->Validate(); !status.ok()) return status;
  switch (filter) {
    case FilterKind::kRbpf:
      if (absl::Status status = rbpf.Validate(scenario->analytic_dim()); !status.ok()) {
        return status;
      }
      break;
    case FilterKind::kSirpf:
      if (absl::Status status = sirpf.Validate(); !status.ok()) return status;
      if (NeedsRbBelief(planner.algorithm)) {
        return absl::InvalidArgumentError(absl::StrCat(
            "planner.algorithm: ", PlannerAlgorithmName(planner.algorithm),
            " plans over Rao-Blackwellized particles and needs filter kind rbpf"));
      }
      break;
    default:
      return absl::InvalidArgumentError("filter: unknown kind");
  }
  if (absl::Status status = planner.Validate(); !status.ok()) return status;
  return scenario->ValidateAgentConfig(*this);
}

absl::StatusOr<std::unique_ptr<PlanningAgent>> PlanningAgent::Create(const AgentConfig& config,
                                                                   const AgentCaches& caches) {
  if (absl::Status status = config.Validate(); !status.ok()) return status;
  if (caches.rules == nullptr) return absl::InvalidArgumentError("rules: must not be null");
  // The scenario's model module builds the model and its agent
  // (core/agent/model_agent.h for models of core/models/rb_model.h).
  return config.scenario->CreateAgent(config, caches);
}

absl::StatusOr<std::unique_ptr<PlanningAgent>> PlanningAgent::Create(
    const AgentConfig& config, std::shared_ptr<QuadratureRuleCache> rules) {
  return Create(config, AgentCaches{std::move(rules), nullptr});
}

absl::StatusOr<std::unique_ptr<PlanningAgent>> PlanningAgent::Restore(
    const AgentConfig& config, std::shared_ptr<QuadratureRuleCache> rules,
    const FilterSnapshot& snapshot) {
  return Restore(config, AgentCaches{std::move(rules), nullptr}, snapshot);
}

absl::StatusOr<std::unique_ptr<PlanningAgent>> PlanningAgent::Restore(
    const AgentConfig& config, const AgentCaches& caches, const FilterSnapshot& snapshot) {
  // The model, the planner and a filter of the config's size, whose initial
  // belief the snapshot's then replaces.
  absl::StatusOr<std::unique_ptr<PlanningAgent>> agent = Create(config, caches);
  if (!agent.ok()) return agent.status();
  if (absl::Status status = (*agent)->RestoreBelief(snapshot); !status.ok()) return status;
  return agent;
}

}  // namespace rbplan
