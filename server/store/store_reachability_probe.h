#ifndef RBPLAN_SERVER_STORE_STORE_REACHABILITY_PROBE_H_
#define RBPLAN_SERVER_STORE_STORE_REACHABILITY_PROBE_H_

#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/time/time.h"
#include "server/store/session_store.h"

namespace rbplan::server {

// Asks a store every `interval` whether its engine answers
// (SessionStore::CheckReachable) and tells `on_change` each time the answer
// changes: the failure when the store stops answering, OK when it answers
// again. The server reports NOT_SERVING in between, so that a load balancer
// checking gRPC health moves the sessions of a replica cut from a shared
// store to replicas that still reach it (docs/SCALING.md, Partitions),
// instead of their clients waiting out the cut on this one.
//
// One thread; a check takes at most the store's own timeout
// (--store-timeout). Stopped and joined by the destructor.
class StoreReachabilityProbe {
 public:
  using Listener = std::function<void(const absl::Status& reachable)>;

  // The first check comes one interval after the start (the store was
  // reached when it was opened). `interval` > 0.
  StoreReachabilityProbe(std::shared_ptr<const SessionStore> store, absl::Duration interval,
                         Listener on_change);
  ~StoreReachabilityProbe();

  StoreReachabilityProbe(const StoreReachabilityProbe&) = delete;
  StoreReachabilityProbe& operator=(const StoreReachabilityProbe&) = delete;

 private:
  void Loop();

  const std::shared_ptr<const SessionStore> store_;
  const absl::Duration interval_;
  const Listener on_change_;

  std::mutex mutex_;
  std::condition_variable stop_requested_;
  bool stopping_ ABSL_GUARDED_BY(mutex_) = false;
  // Last, so that it starts once everything it reads is set.
  std::thread thread_;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_STORE_STORE_REACHABILITY_PROBE_H_
