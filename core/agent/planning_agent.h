#ifndef RBPLAN_CORE_AGENT_PLANNING_AGENT_H_
#define RBPLAN_CORE_AGENT_PLANNING_AGENT_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "absl/types/span.h"
#include "core/agent/agent_caches.h"
#include "core/agent/agent_memory_ledger.h"
#include "core/agent/scenario.h"
#include "core/filters/filter_snapshot.h"
#include "core/filters/filter_step.h"
#include "core/filters/rb_particle_filter.h"
#include "core/filters/sir_particle_filter.h"
#include "core/math/circular_statistics.h"
#include "core/planners/plan_result.h"
#include "core/planners/planner_budget.h"
#include "core/planners/planner_options.h"
#include "core/quadrature/rule_cache.h"

namespace rbplan {

std::string FilterKindName(FilterKind kind);  // "rbpf", "sirpf"
absl::StatusOr<FilterKind> ParseFilterKind(const std::string& name);

// Everything that defines one agent: the scenario (the model's options), the
// belief filter, the planner and the seed. The service's SessionConfig maps
// onto this one to one.
struct AgentConfig {
  // The model and its options (core/agent/scenario.h). Never null in a
  // valid config.
  std::shared_ptr<const Scenario> scenario = CanonicalScenario();
  FilterKind filter = FilterKind::kRbpf;
  RbpfOptions rbpf;    // used when filter == kRbpf
  SirpfOptions sirpf;  // used when filter == kSirpf
  PlannerOptions planner;
  uint64_t seed = 1;

  // OK, or INVALID_ARGUMENT naming the field: every part is validated, and
  // the planner must fit the filter (the Rao-Blackwellized planners and the
  // RBPF-sampled POMCPOW need an RBPF belief).
  absl::Status Validate() const;

  // The particle count of the filter in use.
  int num_particles() const {
    return filter == FilterKind::kRbpf ? rbpf.num_particles : sirpf.num_particles;
  }
};

// A point summary of the belief over the full state, in the model's state
// order (for the canonical scenario: ξ, η, θ).
// Angle components (the heading) have their circular mean, wrapped to
// (−π, π], in `mean`, and their covariance entries are taken with deviations
// wrapped around it (core/math/circular_statistics.h).
// One mapped landmark of a model whose state holds landmarks (search and
// rescue): its merged Gaussian, its victim probability, whether a scan has
// visited it.
struct LandmarkBelief {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  double victim_probability = 0.0;
  bool visited = false;
};

struct BeliefSummary {
  int64_t step = 0;
  int num_particles = 0;
  double normalized_ess = 1.0;
  Eigen::VectorXd mean;
  Eigen::MatrixXd covariance;
  // The state components that are angles, and their circular moments.
  std::vector<int> angle_components;
  std::vector<CircularMoments> angles;
  // Per landmark, for models that map landmarks; empty otherwise.
  std::vector<LandmarkBelief> landmarks;
};

// One particle as the outside world sees it. RBPF: `sampled` is s^π and
// (`mean`, `covariance`) the Gaussian over s^α, covariance row-major. SIRPF:
// `sampled` is the full state and the Gaussian is empty. Angles (the
// heading) are wrapped to (−π, π].
struct ParticleView {
  std::vector<double> sampled;
  double weight = 0.0;
  std::vector<double> mean;
  std::vector<double> covariance;
};

struct ActionInfo {
  std::string name;
  std::vector<double> parameters;  // canonical scenario: (speed, turn rate)
};

// Bytes an agent of `config` holds once it has updated its belief: the
// filter's particle buffers plus a fixed allowance for the model, the
// planner and the service's record of the session (measured,
// docs/PERFORMANCE.md). An estimate for admission against a memory budget,
// not an accounting of every allocation; a plan's search tree is transient
// and not included.
int64_t EstimatedAgentMemoryBytes(const AgentConfig& config);
// The same split into the agent's own bytes and the model table it shares
// with the agents of equal tables (AgentMemoryLedger counts a table once).
AgentMemoryEstimate EstimateAgentMemory(const AgentConfig& config);

// A first guess of the time PlanningAgent::Create takes for `config` (the
// initial belief's draws dominate): what a scheduler reserves for building
// one. Only its order of magnitude matters.
absl::Duration EstimatedAgentBuildTime(const AgentConfig& config);

// An agent: one model, one belief, one planner. The type-erasure boundary
// between the templated core and the service (docs/ARCHITECTURE.md, The
// Rao-Blackwell factorization): the server and
// the simulator hold agents, never a model type.
class PlanningAgent {
 public:
  virtual ~PlanningAgent() = default;

  // Builds the model, draws the initial belief from the scenario and sets up
  // the planner. `caches` may be shared between agents (agents hold
  // references to what they take from them); `caches.rules` must be set.
  static absl::StatusOr<std::unique_ptr<PlanningAgent>> Create(const AgentConfig& config,
                                                               const AgentCaches& caches);
  // The same with quadrature rules shared and no model table cache: every
  // agent solves its own tables.
  static absl::StatusOr<std::unique_ptr<PlanningAgent>> Create(
      const AgentConfig& config, std::shared_ptr<QuadratureRuleCache> rules);

  virtual const AgentConfig& config() const = 0;
  virtual int num_actions() const = 0;
  virtual ActionInfo action(int index) const = 0;
  virtual int observation_dim() const = 0;
  virtual int state_dim() const = 0;
  // Whether `observation` (of observation_dim() values) is one the model's
  // sensors could give after `action` (a valid action index):
  // INVALID_ARGUMENT naming the field when not (localization: a non-finite
  // value, a negative range, a bearing beyond ±2π; search and rescue: an
  // unknown or repeated landmark, a detection after a move, ...).
  // UpdateBelief makes the same check; this lets a caller refuse before
  // queueing.
  virtual absl::Status CheckObservation(int action,
                                        absl::Span<const double> observation) const = 0;

  // One filter step with the action taken and the observation that followed.
  // INVALID_ARGUMENT for an unknown action or a bad observation (wrong length,
  // NaN, Inf), and then the belief is unchanged.
  virtual absl::StatusOr<FilterStepReport> UpdateBelief(int action,
                                                        absl::Span<const double> observation) = 0;

  // Plans from the current belief. The search seed is derived from the
  // agent's seed and the belief's step, so the same session state gives the
  // same plan. Does not change the belief.
  virtual absl::StatusOr<PlanResult> Plan(const PlannerBudget& budget,
                                          int tree_depth = -1) const = 0;

  virtual BeliefSummary Summary() const = 0;
  virtual std::vector<ParticleView> Particles() const = 0;
  virtual int64_t step() const = 0;

  // A deep copy (belief, random state and all).
  virtual std::unique_ptr<PlanningAgent> Clone() const = 0;

  // The belief — particles, weights, the filter's generator, the step — as
  // plain numbers: with the config, everything resuming the agent takes.
  virtual FilterSnapshot Snapshot() const = 0;

  // An agent of `config` whose belief is `snapshot`'s, taken from an agent
  // of the same config: it goes on bit for bit as that one would (the same
  // next belief for the same update; the same plan for the same iteration
  // cap, since the search seed comes from the config's seed and the step).
  // INVALID_ARGUMENT naming the field when the snapshot does not fit the
  // config (particle count, sizes, non-finite values, weights).
  static absl::StatusOr<std::unique_ptr<PlanningAgent>> Restore(
      const AgentConfig& config, const AgentCaches& caches, const FilterSnapshot& snapshot);
  static absl::StatusOr<std::unique_ptr<PlanningAgent>> Restore(
      const AgentConfig& config, std::shared_ptr<QuadratureRuleCache> rules,
      const FilterSnapshot& snapshot);

 protected:
  // Replaces the belief with `snapshot`'s, or leaves it and says why.
  virtual absl::Status RestoreBelief(const FilterSnapshot& snapshot) = 0;
};

}  // namespace rbplan

#endif  // RBPLAN_CORE_AGENT_PLANNING_AGENT_H_
