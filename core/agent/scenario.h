#ifndef RBPLAN_CORE_AGENT_SCENARIO_H_
#define RBPLAN_CORE_AGENT_SCENARIO_H_

// One model's scenario: its options, type-erased, and what the agent layer
// asks of the model behind them (docs/ARCHITECTURE.md, Adding a model). Each
// model's module in core/models/<model>/ defines one Scenario subclass; an
// AgentConfig holds one, so that everything above the core passes scenarios
// around without knowing which model they are of.

#include <cstdint>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace rbplan {

class PlanningAgent;
struct AgentConfig;
struct AgentCaches;

enum class FilterKind { kRbpf, kSirpf };

class Scenario {
 public:
  virtual ~Scenario() = default;

  // The model's name, as registries above the core know it
  // ("localization"). Fixed per Scenario subclass.
  virtual const std::string& model_name() const = 0;
  // OK, or INVALID_ARGUMENT naming the field ("scenario.<field>").
  virtual absl::Status Validate() const = 0;
  // Dimension of the analytic part s^α of the model's state (what an RBPF's
  // options are checked against). Known once the scenario is, not at
  // compile time: a model may size its analytic part from its options.
  virtual int analytic_dim() const = 0;
  // The most steps an episode of this scenario lasts (a true world ends it
  // there; a client bounds a stream's deadline by it).
  virtual int max_steps() const = 0;
  // What this model asks of the rest of an agent's config (a planner it
  // has, a filter it fits): OK, or INVALID_ARGUMENT naming the field
  // ("planner.algorithm: ..."). AgentConfig::Validate asks it last.
  virtual absl::Status ValidateAgentConfig(const AgentConfig& /*config*/) const {
    return absl::OkStatus();
  }
  // Bytes one particle of a `kind` filter holds (EstimatedAgentMemoryBytes).
  virtual int64_t BytesPerParticle(FilterKind kind) const = 0;
  // Bytes the model itself holds beyond the fixed part (a table it solves
  // once from its options, as the localization model's cost-to-go field).
  virtual int64_t ModelBytes() const { return 0; }
  // The key under which that table is shared between agents
  // (ModelTableCache, AgentMemoryLedger): equal keys for options that give
  // equal tables, prefixed by the model's name. Empty: the model shares
  // nothing, and ModelBytes is each agent's own.
  virtual std::string ModelTableKey() const { return {}; }
  // The agent of `config` (whose scenario is this one, already validated):
  // the model built from these options, with its table from `caches.tables`
  // when set, the initial belief drawn from the config's seed, the planner
  // set up with `caches.rules`.
  virtual absl::StatusOr<std::unique_ptr<PlanningAgent>> CreateAgent(
      const AgentConfig& config, const AgentCaches& caches) const = 0;
};

// The canonical scenario (the paper's Section IV localization problem with
// its default options): what an AgentConfig holds unless told otherwise, and
// what a SessionConfig without a scenario means.
std::shared_ptr<const Scenario> CanonicalScenario();

}  // namespace rbplan

#endif  // RBPLAN_CORE_AGENT_SCENARIO_H_
