#include "server/store/store_reachability_probe.h"

#include <chrono>
#include <utility>

namespace rbplan::server {

StoreReachabilityProbe::StoreReachabilityProbe(std::shared_ptr<const SessionStore> store,
                                               absl::Duration interval, Listener on_change)
    : store_(std::move(store)),
      interval_(interval),
      on_change_(std::move(on_change)),
      thread_([this] { Loop(); }) {}

StoreReachabilityProbe::~StoreReachabilityProbe() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  stop_requested_.notify_all();
  thread_.join();
}

void StoreReachabilityProbe::Loop() {
  bool reachable = true;
  const auto interval = absl::ToChronoNanoseconds(interval_);
  while (true) {
    {
      std::unique_lock lock(mutex_);
      if (stop_requested_.wait_for(lock, interval, [this] { return stopping_; })) return;
    }
    // Outside the lock: a check may take the store's whole timeout, and the
    // destructor must not wait for the lock meanwhile (only for the join).
    const absl::Status status = store_->CheckReachable();
    if (status.ok() != reachable) {
      reachable = status.ok();
      on_change_(status);
    }
  }
}

}  // namespace rbplan::server
