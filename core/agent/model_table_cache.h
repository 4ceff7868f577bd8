#ifndef RBPLAN_CORE_AGENT_MODEL_TABLE_CACHE_H_
#define RBPLAN_CORE_AGENT_MODEL_TABLE_CACHE_H_

// The tables a model solves once from its options (the localization map's
// cost-to-go field), shared by every agent whose options give the same
// table: a server with a thousand robots on one map holds one field, not a
// thousand, and a session after the first is made, or loaded from a store,
// without solving it again (docs/ARCHITECTURE.md, Shared model tables).

#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "absl/base/thread_annotations.h"

namespace rbplan {

// Tables by key (Scenario::ModelTableKey: equal keys, equal tables), each
// kept while an agent holds it and dropped with the last. Thread-safe. An
// object, not a global: whoever owns the agents (a server, an experiment)
// owns one and passes it in AgentCaches.
class ModelTableCache {
 public:
  // The table under `key`, built by `build` when no agent holds one now.
  // Two callers that miss at once may both build; one table is kept and
  // both get it (a table is a function of its key, so either is right).
  template <typename Table>
  std::shared_ptr<const Table> GetOrBuild(const std::string& key,
                                          const std::function<std::shared_ptr<const Table>()>& build) {
    return std::static_pointer_cast<const Table>(
        GetOrBuildErased(key, [&build]() -> std::shared_ptr<const void> { return build(); }));
  }

  // Tables held by some agent now.
  size_t live_tables() const;
  // How many times a table was built (a miss).
  int64_t builds() const;

 private:
  std::shared_ptr<const void> GetOrBuildErased(
      const std::string& key, const std::function<std::shared_ptr<const void>()>& build);
  // Drops the entries whose table is gone, when they outnumber the live
  // ones (amortized O(1) a call).
  void PruneLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);

  mutable std::mutex mutex_;
  std::map<std::string, std::weak_ptr<const void>> tables_ ABSL_GUARDED_BY(mutex_);
  size_t prune_at_ ABSL_GUARDED_BY(mutex_) = 16;
  int64_t builds_ ABSL_GUARDED_BY(mutex_) = 0;
};

}  // namespace rbplan

#endif  // RBPLAN_CORE_AGENT_MODEL_TABLE_CACHE_H_
