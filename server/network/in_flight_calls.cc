#include "server/network/in_flight_calls.h"

#include <algorithm>

namespace rbplan::server {

std::shared_ptr<std::atomic<bool>> InFlightCalls::NewCallFlag() {
  std::lock_guard lock(mutex_);
  auto flag = std::make_shared<std::atomic<bool>>(cancelled_all_);
  if (cancelled_all_) return flag;
  if (flags_.size() >= prune_at_) {
    flags_.erase(std::remove_if(flags_.begin(), flags_.end(),
                                [](const std::weak_ptr<std::atomic<bool>>& f) { return f.expired(); }),
                 flags_.end());
    // Amortized: the next prune comes after as many new calls as are alive.
    prune_at_ = std::max<size_t>(64, 2 * flags_.size());
  }
  flags_.push_back(flag);
  return flag;
}

void InFlightCalls::CancelAll() {
  std::lock_guard lock(mutex_);
  cancelled_all_ = true;
  for (const std::weak_ptr<std::atomic<bool>>& weak : flags_) {
    if (std::shared_ptr<std::atomic<bool>> flag = weak.lock()) flag->store(true);
  }
  flags_.clear();
}

bool InFlightCalls::cancelled_all() const {
  std::lock_guard lock(mutex_);
  return cancelled_all_;
}

}  // namespace rbplan::server
