#ifndef RBPLAN_CORE_PLANNERS_PLANNER_OPTIONS_H_
#define RBPLAN_CORE_PLANNERS_PLANNER_OPTIONS_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/quadrature/quadrature_rule.h"

namespace rbplan {

enum class PlannerAlgorithm {
  kRbPomcpow,         // Algorithm 2 over RBPF particles (the paper's method)
  kPomcpow,           // POMCPOW over full-state particles (the SIRPF baseline)
  kPomcpowRbSampled,  // POMCPOW fed full states sampled from RBPF particles
  kRbPomcp,           // the appendix's RB-POMCP over RBPF particles
  kPomcp,             // POMCP over full-state particles
};

// "rb-pomcpow", "pomcpow", "pomcpow-rb-sampled", "rb-pomcp", "pomcp".
std::string PlannerAlgorithmName(PlannerAlgorithm algorithm);
absl::StatusOr<PlannerAlgorithm> ParsePlannerAlgorithm(const std::string& name);
// True for the algorithms that search over Rao-Blackwellized particles.
bool IsRaoBlackwellized(PlannerAlgorithm algorithm);
// True for the algorithms that need an RBPF belief (RB ones and the sampled arm).
bool NeedsRbBelief(PlannerAlgorithm algorithm);

enum class RolloutPolicyKind {
  kRandom,     // uniform over the model's actions
  kHeuristic,  // the model's HeuristicAction from the particle's mean (goal-seeking,
               // blind to what ends an episode badly)
  kGuided,     // the model's GuidedAction from the particle's mean (steers around it)
};
std::string RolloutPolicyName(RolloutPolicyKind kind);
absl::StatusOr<RolloutPolicyKind> ParseRolloutPolicy(const std::string& name);

// How a new leaf of the tree is valued (Algorithm 2, line 40).
enum class LeafValueKind {
  kRollout,    // Rollout(p', hao, d − 1) with rollout_policy and rollout_quadrature
  kZero,       // 0: the tree alone estimates values
  kHeuristic,  // the model's HeuristicValue (an analytic cost-to-go estimate),
               // integrated over the leaf Gaussian with rollout_quadrature
};
std::string LeafValueName(LeafValueKind kind);
absl::StatusOr<LeafValueKind> ParseLeafValue(const std::string& name);

// Every knob of the tree search. The defaults are the values tuned on the
// tuning maps of the map family (world/maps/map_family.h) at matched cost and
// reported on every map (docs/PLANNER_TUNING.md); they are shared by every
// algorithm (each planner's best, as it happens), so that comparisons are
// fair. PlannerPreset("paper") keeps the paper's own configuration.
struct PlannerOptions {
  PlannerAlgorithm algorithm = PlannerAlgorithm::kRbPomcpow;
  // Iteration cap when the caller gives none (Algorithm 2, line 2: N).
  int max_iterations = 50;
  // d_max: the depth of the tree part of a simulation.
  int max_depth = 20;
  // UCB exploration constant c (Algorithm 2, line 10). With heuristic leaf
  // values the Q estimates are already close; POMCPOW wants c ≤ 30, the
  // RB-POMCPOW returns are flat from 10 to 300.
  double exploration_constant = 10.0;
  // Action progressive widening |C(h)| ≤ k_a N(h)^α_a (Algorithm 2, line 7).
  double action_widening_k = 6.0;
  double action_widening_alpha = 0.5;
  // Observation widening |C(ha)| ≤ k_o N(ha)^α_o (Algorithm 2, line 29).
  double observation_widening_k = 4.0;
  double observation_widening_alpha = 0.1;
  // Rollouts and POMCP simulations stop when γ^depth < ε.
  double discount_epsilon = 0.01;
  // Independent rules for E[G(p, a)] in Simulate and in Rollout (the paper
  // uses the sparse grid in Simulate and the mean in Rollout). Gauss–Hermite
  // 3×3 in Simulate: positive weights, so that the goal and obstacle
  // indicators integrate to possible values (docs/ARCHITECTURE.md, Planners); the rollout rule
  // also integrates the heuristic leaf value over the leaf's Gaussian
  // (2×2 points: the uncertainty of the leaf lowers its value). "auto":
  // these tensor rules while they have at most 81 points, the 2d-point
  // spherical-radial cubature beyond (a plug-in model's many analytic
  // dimensions; docs/ARCHITECTURE.md, Quadrature) — the tensor rules on
  // every built-in model.
  QuadratureSpec simulate_quadrature = {QuadratureKind::kAuto, 3};
  QuadratureSpec rollout_quadrature = {QuadratureKind::kAuto, 2};
  // Used when leaf_value is kRollout.
  RolloutPolicyKind rollout_policy = RolloutPolicyKind::kGuided;
  LeafValueKind leaf_value = LeafValueKind::kHeuristic;
  // Continue a step that may end the episode with the Gaussian of the
  // surviving mass (expected_transition.h); false: the unconditioned one.
  bool condition_on_survival = true;
  // Longest rollout, on top of the γ^depth < ε test.
  int max_rollout_depth = 50;
  // POMCP and RB-POMCP key continuous observations by rounding each component
  // to this grid (in the observation's units).
  double observation_key_resolution = 1.0;
  // Root parallelism: independent trees whose root statistics are merged.
  int threads = 1;

  static constexpr int kMaxIterations = 10000000;
  static constexpr int kMaxDepth = 1000;
  static constexpr int kMaxThreads = 256;

  // OK, or INVALID_ARGUMENT naming the field and the reason.
  absl::Status Validate() const;
};

// Named configurations. "default": PlannerOptions() as tuned on the map
// family (docs/PLANNER_TUNING.md). "paper": the paper's own RB-POMCPOW setup
// (Smolyak q = 3 in Simulate, the mean in Rollout, a goal-seeking rollout,
// 50 iterations, no survival conditioning), kept so that both stories can
// be rerun (docs/RESULTS.md).
absl::StatusOr<PlannerOptions> PlannerPreset(const std::string& name);

// Whether a preset's max_iterations is part of its definition ("paper": the
// paper's N = 50) rather than the fallback cap every PlannerOptions carries.
// False for unknown names.
bool PresetFixesIterationCap(const std::string& name);


}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_PLANNER_OPTIONS_H_
