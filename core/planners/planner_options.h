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
  kHeuristic,  // the model's HeuristicAction from the particle's mean
};
std::string RolloutPolicyName(RolloutPolicyKind kind);
absl::StatusOr<RolloutPolicyKind> ParseRolloutPolicy(const std::string& name);

// Every knob of the tree search. The defaults are the values tuned for the
// canonical scenario (docs/PLANNER_TUNING.md) and are shared by every
// algorithm so that comparisons are fair.
struct PlannerOptions {
  PlannerAlgorithm algorithm = PlannerAlgorithm::kRbPomcpow;
  // Iteration cap when the caller gives none (Algorithm 2, line 2: N).
  int max_iterations = 50;
  // d_max: the depth of the tree part of a simulation.
  int max_depth = 20;
  // UCB exploration constant c (Algorithm 2, line 10).
  double exploration_constant = 100.0;
  // Action progressive widening |C(h)| ≤ k_a N(h)^α_a (Algorithm 2, line 7).
  double action_widening_k = 6.0;
  double action_widening_alpha = 0.5;
  // Observation widening |C(ha)| ≤ k_o N(ha)^α_o (Algorithm 2, line 28).
  double observation_widening_k = 4.0;
  double observation_widening_alpha = 0.1;
  // Rollouts and POMCP simulations stop when γ^depth < ε.
  double discount_epsilon = 0.01;
  // Independent rules for E[G(p, a)] in Simulate and in Rollout (the paper
  // uses the sparse grid in Simulate and the mean in Rollout).
  QuadratureSpec simulate_quadrature = {QuadratureKind::kSmolyak, 3};
  QuadratureSpec rollout_quadrature = {QuadratureKind::kMean, 1};
  RolloutPolicyKind rollout_policy = RolloutPolicyKind::kHeuristic;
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

}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_PLANNER_OPTIONS_H_
