#ifndef RBPLAN_CORE_QUADRATURE_RULE_CACHE_H_
#define RBPLAN_CORE_QUADRATURE_RULE_CACHE_H_

#include <map>
#include <memory>
#include <mutex>
#include <tuple>

#include "absl/status/statusor.h"
#include "core/quadrature/quadrature_rule.h"

namespace rbplan {

// Builds each deterministic rule once per (dimension, kind, order) and hands
// out shared immutable copies. Thread-safe. An object, not a global: whoever
// owns the planners (a server, an experiment) owns one cache and passes it.
class QuadratureRuleCache {
 public:
  // INVALID_ARGUMENT for Monte Carlo specs (drawn per use) or invalid specs.
  absl::StatusOr<std::shared_ptr<const QuadratureRule>> Get(int dimension,
                                                            const QuadratureSpec& spec);
  // Number of distinct rules built so far.
  size_t size() const;

 private:
  using Key = std::tuple<int, int, int>;
  mutable std::mutex mutex_;
  std::map<Key, std::shared_ptr<const QuadratureRule>> rules_;
};

}  // namespace rbplan

#endif  // RBPLAN_CORE_QUADRATURE_RULE_CACHE_H_
