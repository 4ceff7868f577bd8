// A per-owner cache of deterministic quadrature rules (docs/ARCHITECTURE.md,
// Quadrature: rules are built once per (d, kind, level); the planner never
// rebuilds them in its loop).

#include "core/quadrature/rule_cache.h"

#include <memory>
#include <mutex>
#include <utility>

namespace rbplan {

absl::StatusOr<std::shared_ptr<const QuadratureRule>> QuadratureRuleCache::Get(
    int dimension, const QuadratureSpec& spec) {
  if (absl::Status status = spec.Validate(); !status.ok()) return status;
  // kAuto is the rule it resolves to in this dimension, and the mean and the
  // cubature do not depend on `order`: one entry each for all of them.
  const QuadratureSpec resolved = ResolveAutoQuadrature(dimension, spec);
  const bool order_free =
      resolved.kind == QuadratureKind::kMean || resolved.kind == QuadratureKind::kCubature;
  const Key key(dimension, static_cast<int>(resolved.kind), order_free ? 0 : resolved.order);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (const auto it = rules_.find(key); it != rules_.end()) return it->second;
  }

  // Build outside the lock so that a large rule does not stall callers that
  // want other, already built rules. Two threads that miss the same key at
  // once both build it, but only the first insertion is kept and returned to
  // everyone, so each key still maps to one rule. Errors (Monte Carlo, a bad
  // dimension, too many points) come from BuildQuadratureRule and are not
  // cached.
  absl::StatusOr<QuadratureRule> built = BuildQuadratureRule(dimension, resolved);
  if (!built.ok()) return built.status();
  auto rule = std::make_shared<const QuadratureRule>(*std::move(built));

  std::lock_guard<std::mutex> lock(mutex_);
  return rules_.emplace(key, std::move(rule)).first->second;
}

size_t QuadratureRuleCache::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return rules_.size();
}

}  // namespace rbplan
