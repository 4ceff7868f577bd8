#ifndef RBPLAN_SERVER_NETWORK_IN_FLIGHT_CALLS_H_
#define RBPLAN_SERVER_NETWORK_IN_FLIGHT_CALLS_H_

#include <atomic>
#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

#include "absl/base/thread_annotations.h"

namespace rbplan::server {

// The cancellation flags (CallContext::cancelled) of the calls in flight, so
// that a shutdown can stop them from the inside when its grace ends
// (docs/OPERATIONS.md, "Shutdown"): a running plan polls its flag, stops and
// answers with what it found (stop reason CANCELLED, status OK), and queued
// work answers when it reaches a worker: UNAVAILABLE, since the client did
// not cancel (WorkerUnaryReactor tells the two apart). Cancelling through gRPC
// instead (TryCancel, or grpc::Server::Shutdown's deadline) would discard
// those answers: the client would see UNAVAILABLE. Thread-safe.
class InFlightCalls {
 public:
  InFlightCalls() = default;
  InFlightCalls(const InFlightCalls&) = delete;
  InFlightCalls& operator=(const InFlightCalls&) = delete;

  // The flag of a new call. Already set once CancelAll has run.
  std::shared_ptr<std::atomic<bool>> NewCallFlag();
  // Sets the flag of every call still in flight, and of every later one.
  void CancelAll();
  bool cancelled_all() const;

 private:
  mutable std::mutex mutex_;
  // A call's flag lives as long as the call; expired entries are pruned as
  // the list grows, so it stays proportional to the calls in flight.
  std::vector<std::weak_ptr<std::atomic<bool>>> flags_ ABSL_GUARDED_BY(mutex_);
  size_t prune_at_ ABSL_GUARDED_BY(mutex_) = 64;
  bool cancelled_all_ ABSL_GUARDED_BY(mutex_) = false;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_NETWORK_IN_FLIGHT_CALLS_H_
