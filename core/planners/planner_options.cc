// Validation and text names of the planner options (docs/ARCHITECTURE.md,
// Planners and Invariants: an Options struct whose validation returns a reason).

#include "core/planners/planner_options.h"

#include <cmath>
#include <string>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"

namespace rbplan {
namespace {

absl::Status Invalid(const std::string& field, const std::string& reason) {
  return absl::InvalidArgumentError(absl::StrCat("planner.", field, ": ", reason));
}

// Names come from flags, config files and the wire: case, surrounding blanks
// and '_' for '-' do not matter.
std::string NormalizeName(const std::string& name) {
  return absl::StrReplaceAll(absl::AsciiStrToLower(absl::StripAsciiWhitespace(name)), {{"_", "-"}});
}

constexpr PlannerAlgorithm kAllAlgorithms[] = {
    PlannerAlgorithm::kRbPomcpow, PlannerAlgorithm::kPomcpow, PlannerAlgorithm::kPomcpowRbSampled,
    PlannerAlgorithm::kRbPomcp, PlannerAlgorithm::kPomcp};

constexpr RolloutPolicyKind kAllRolloutPolicies[] = {
    RolloutPolicyKind::kRandom, RolloutPolicyKind::kHeuristic, RolloutPolicyKind::kGuided};

constexpr LeafValueKind kAllLeafValues[] = {LeafValueKind::kRollout, LeafValueKind::kZero,
                                            LeafValueKind::kHeuristic};

bool IsKnownLeafValue(LeafValueKind kind) {
  for (const LeafValueKind known : kAllLeafValues) {
    if (known == kind) return true;
  }
  return false;
}

bool IsKnownAlgorithm(PlannerAlgorithm algorithm) {
  for (const PlannerAlgorithm known : kAllAlgorithms) {
    if (known == algorithm) return true;
  }
  return false;
}

bool IsKnownRolloutPolicy(RolloutPolicyKind kind) {
  for (const RolloutPolicyKind known : kAllRolloutPolicies) {
    if (known == kind) return true;
  }
  return false;
}

bool IsFiniteAtLeast(double value, double lower) { return std::isfinite(value) && value >= lower; }

absl::Status CheckWideningExponent(const std::string& field, double alpha) {
  // α ∈ [0, 1]: α = 0 keeps the number of children at about k; α = 1 lets it
  // grow linearly with the visits (no widening at all).
  if (!(alpha >= 0.0 && alpha <= 1.0)) {
    return Invalid(field, absl::StrCat("must be in [0, 1], got ", alpha));
  }
  return absl::OkStatus();
}

absl::Status CheckWideningFactor(const std::string& field, double k) {
  // k > 0: with k = 0 the test |C| ≤ k N^α would still admit the first child
  // but never a second one, which is a degenerate search, not a setting.
  if (!(std::isfinite(k) && k > 0.0)) {
    return Invalid(field, absl::StrCat("must be a finite number > 0, got ", k));
  }
  return absl::OkStatus();
}

absl::Status CheckQuadrature(const std::string& field, const QuadratureSpec& spec) {
  if (absl::Status status = spec.Validate(); !status.ok()) {
    return Invalid(field, std::string(status.message()));
  }
  return absl::OkStatus();
}

}  // namespace

std::string PlannerAlgorithmName(PlannerAlgorithm algorithm) {
  switch (algorithm) {
    case PlannerAlgorithm::kRbPomcpow:
      return "rb-pomcpow";
    case PlannerAlgorithm::kPomcpow:
      return "pomcpow";
    case PlannerAlgorithm::kPomcpowRbSampled:
      return "pomcpow-rb-sampled";
    case PlannerAlgorithm::kRbPomcp:
      return "rb-pomcp";
    case PlannerAlgorithm::kPomcp:
      return "pomcp";
  }
  return absl::StrCat("invalid-algorithm(", static_cast<int>(algorithm), ")");
}

absl::StatusOr<PlannerAlgorithm> ParsePlannerAlgorithm(const std::string& name) {
  const std::string normalized = NormalizeName(name);
  for (const PlannerAlgorithm algorithm : kAllAlgorithms) {
    if (normalized == PlannerAlgorithmName(algorithm)) return algorithm;
  }
  return Invalid("algorithm",
                 absl::StrCat("unknown algorithm \"", name,
                              "\"; expected one of rb-pomcpow, pomcpow, pomcpow-rb-sampled, "
                              "rb-pomcp, pomcp"));
}

bool IsRaoBlackwellized(PlannerAlgorithm algorithm) {
  return algorithm == PlannerAlgorithm::kRbPomcpow || algorithm == PlannerAlgorithm::kRbPomcp;
}

bool NeedsRbBelief(PlannerAlgorithm algorithm) {
  return IsRaoBlackwellized(algorithm) || algorithm == PlannerAlgorithm::kPomcpowRbSampled;
}

std::string RolloutPolicyName(RolloutPolicyKind kind) {
  switch (kind) {
    case RolloutPolicyKind::kRandom:
      return "random";
    case RolloutPolicyKind::kHeuristic:
      return "heuristic";
    case RolloutPolicyKind::kGuided:
      return "guided";
  }
  return absl::StrCat("invalid-rollout-policy(", static_cast<int>(kind), ")");
}

absl::StatusOr<RolloutPolicyKind> ParseRolloutPolicy(const std::string& name) {
  const std::string normalized = NormalizeName(name);
  for (const RolloutPolicyKind kind : kAllRolloutPolicies) {
    if (normalized == RolloutPolicyName(kind)) return kind;
  }
  return Invalid("rollout_policy", absl::StrCat("unknown rollout policy \"", name,
                                                "\"; expected random, heuristic or guided"));
}

std::string LeafValueName(LeafValueKind kind) {
  switch (kind) {
    case LeafValueKind::kRollout:
      return "rollout";
    case LeafValueKind::kZero:
      return "zero";
    case LeafValueKind::kHeuristic:
      return "heuristic";
  }
  return absl::StrCat("invalid-leaf-value(", static_cast<int>(kind), ")");
}

absl::StatusOr<LeafValueKind> ParseLeafValue(const std::string& name) {
  const std::string normalized = NormalizeName(name);
  for (const LeafValueKind kind : kAllLeafValues) {
    if (normalized == LeafValueName(kind)) return kind;
  }
  return Invalid("leaf_value", absl::StrCat("unknown leaf value \"", name,
                                            "\"; expected rollout, zero or heuristic"));
}

absl::StatusOr<PlannerOptions> PlannerPreset(const std::string& name) {
  const std::string normalized = NormalizeName(name);
  PlannerOptions options;
  if (normalized == "default") return options;
  if (normalized == "paper") {
    options.simulate_quadrature = {QuadratureKind::kSmolyak, 3};
    options.rollout_quadrature = {QuadratureKind::kMean, 1};
    options.rollout_policy = RolloutPolicyKind::kHeuristic;
    options.leaf_value = LeafValueKind::kRollout;
    options.condition_on_survival = false;
    options.max_iterations = 50;
    // The search constants of the first tuning (canonical scenario only).
    options.exploration_constant = 100.0;
    options.action_widening_k = 6.0;
    options.action_widening_alpha = 0.5;
    options.observation_widening_k = 4.0;
    options.observation_widening_alpha = 0.1;
    options.max_depth = 20;
    options.max_rollout_depth = 50;
    options.discount_epsilon = 0.01;
    return options;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("planner.preset: unknown preset \"", name, "\"; expected default or paper"));
}

bool PresetFixesIterationCap(const std::string& name) { return NormalizeName(name) == "paper"; }

absl::Status PlannerOptions::Validate() const {
  if (!IsKnownAlgorithm(algorithm)) {
    return Invalid("algorithm",
                   absl::StrCat(static_cast<int>(algorithm), " is not a PlannerAlgorithm"));
  }
  if (max_iterations < 1 || max_iterations > kMaxIterations) {
    return Invalid("max_iterations",
                   absl::StrCat("must be in [1, ", kMaxIterations, "], got ", max_iterations));
  }
  if (max_depth < 1 || max_depth > kMaxDepth) {
    return Invalid("max_depth", absl::StrCat("must be in [1, ", kMaxDepth, "], got ", max_depth));
  }
  if (!IsFiniteAtLeast(exploration_constant, 0.0)) {
    return Invalid("exploration_constant",
                   absl::StrCat("must be a finite number >= 0, got ", exploration_constant));
  }
  if (absl::Status s = CheckWideningFactor("action_widening_k", action_widening_k); !s.ok()) {
    return s;
  }
  if (absl::Status s = CheckWideningExponent("action_widening_alpha", action_widening_alpha);
      !s.ok()) {
    return s;
  }
  if (absl::Status s = CheckWideningFactor("observation_widening_k", observation_widening_k);
      !s.ok()) {
    return s;
  }
  if (absl::Status s =
          CheckWideningExponent("observation_widening_alpha", observation_widening_alpha);
      !s.ok()) {
    return s;
  }
  // ε ∈ [0, 1): ε ≥ 1 would end every simulation before its first step
  // (γ⁰ = 1 < ε); ε = 0 leaves the depth limits as the only bound.
  if (!(discount_epsilon >= 0.0 && discount_epsilon < 1.0)) {
    return Invalid("discount_epsilon", absl::StrCat("must be in [0, 1), got ", discount_epsilon));
  }
  if (absl::Status s = CheckQuadrature("simulate_quadrature", simulate_quadrature); !s.ok()) {
    return s;
  }
  if (absl::Status s = CheckQuadrature("rollout_quadrature", rollout_quadrature); !s.ok()) {
    return s;
  }
  if (!IsKnownRolloutPolicy(rollout_policy)) {
    return Invalid("rollout_policy",
                   absl::StrCat(static_cast<int>(rollout_policy), " is not a RolloutPolicyKind"));
  }
  if (!IsKnownLeafValue(leaf_value)) {
    return Invalid("leaf_value",
                   absl::StrCat(static_cast<int>(leaf_value), " is not a LeafValueKind"));
  }
  if (max_rollout_depth < 0 || max_rollout_depth > kMaxDepth) {
    return Invalid("max_rollout_depth",
                   absl::StrCat("must be in [0, ", kMaxDepth, "], got ", max_rollout_depth));
  }
  if (!(std::isfinite(observation_key_resolution) && observation_key_resolution > 0.0)) {
    return Invalid("observation_key_resolution",
                   absl::StrCat("must be a finite number > 0, got ", observation_key_resolution));
  }
  if (threads < 1 || threads > kMaxThreads) {
    return Invalid("threads", absl::StrCat("must be in [1, ", kMaxThreads, "], got ", threads));
  }
  return absl::OkStatus();
}

}  // namespace rbplan
