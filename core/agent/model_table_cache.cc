#include "core/agent/model_table_cache.h"

#include <algorithm>

namespace rbplan {

std::shared_ptr<const void> ModelTableCache::GetOrBuildErased(
    const std::string& key, const std::function<std::shared_ptr<const void>()>& build) {
  {
    std::lock_guard lock(mutex_);
    auto it = tables_.find(key);
    if (it != tables_.end()) {
      if (std::shared_ptr<const void> held = it->second.lock()) return held;
    }
  }
  // Built outside the lock: a solve takes milliseconds, and other keys (and
  // hits) must not wait for it.
  std::shared_ptr<const void> built = build();
  std::lock_guard lock(mutex_);
  ++builds_;
  std::weak_ptr<const void>& slot = tables_[key];
  if (std::shared_ptr<const void> raced = slot.lock()) return raced;
  slot = built;
  PruneLocked();
  return built;
}

void ModelTableCache::PruneLocked() {
  if (tables_.size() < prune_at_) return;
  for (auto it = tables_.begin(); it != tables_.end();) {
    it = it->second.expired() ? tables_.erase(it) : std::next(it);
  }
  prune_at_ = std::max<size_t>(16, 2 * tables_.size());
}

size_t ModelTableCache::live_tables() const {
  std::lock_guard lock(mutex_);
  return static_cast<size_t>(std::count_if(tables_.begin(), tables_.end(),
                                           [](const auto& entry) { return !entry.second.expired(); }));
}

int64_t ModelTableCache::builds() const {
  std::lock_guard lock(mutex_);
  return builds_;
}

}  // namespace rbplan
