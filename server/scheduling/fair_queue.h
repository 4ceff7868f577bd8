#ifndef RBPLAN_SERVER_SCHEDULING_FAIR_QUEUE_H_
#define RBPLAN_SERVER_SCHEDULING_FAIR_QUEUE_H_

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace rbplan::server {

// The order in which admitted calls get a worker, and the admission decision
// that depends on that order (docs/ARCHITECTURE.md, A Plan).
//
// Order. A session's calls run one at a time, in arrival order. Between
// callers (who a call comes from: its client connection, until calls are
// authenticated) it is start-time fair queueing on worker time: each caller
// has a tag, the virtual start of its next call; the ready caller with the
// smallest tag goes next and its tag grows by the call's cost, corrected to
// the time the call really took once it ends. A caller with nothing queued
// re-enters at the current virtual time (the tag of the last call started),
// so idling banks no credit. Between the sessions of one caller: arrival
// order (its calls are its own to order; a later one never overtakes an
// earlier one that can run). So callers with work each get an equal share
// of the workers however many sessions or Run streams each drives, and a
// call from a caller whose tag is not ahead waits for the workers to free
// up, not for the others' backlogs.
//
// Admission. A call is refused at once with RESOURCE_EXHAUSTED when the
// queue holds max_queued_calls calls, or its caller max_queued_calls_per_caller
// (no single client fills the queue for everyone else), or when by the
// estimate it could not start by its latest start. The estimate takes the
// work fair order puts before the call — its caller's queued work, and of
// each other caller the queued work whose virtual start comes first, plus
// the call that straddles it — spreads it over the workers as they free up,
// and keeps it no earlier than the estimated end of the session's queued and
// running calls: O(callers + workers) per call. Costs are upper bounds, so
// the estimate errs towards refusing. It cannot foresee arrivals: a caller
// that comes later still gets its share, so its calls may overtake a queued
// call of a caller that is ahead (tests/server/fair_queue_test.cc measures
// the estimate against the order).
//
// Times are passed in, which keeps it testable. Thread-safe.
class FairQueue {
 public:
  // What a dispatched call runs; it receives how long the call waited and
  // returns what to do once its worker is given back (may be empty).
  using Work = std::function<std::function<void()>(absl::Duration waited)>;

  struct Limits {
    int workers = 1;
    // Calls queued or running at once, over all callers and per caller.
    int max_queued_calls = 1024;
    int max_queued_calls_per_caller = 256;
  };

  struct Admitted {
    uint64_t id = 0;
    absl::Duration estimated_wait;
    // The session had nothing queued or running, so one more call is ready:
    // a worker has to come for it (PopNext).
    bool session_became_ready = false;
  };

  struct Dispatched {
    uint64_t id = 0;
    std::string session;
    absl::Duration waited;
    Work work;
  };

  explicit FairQueue(Limits limits);

  FairQueue(const FairQueue&) = delete;
  FairQueue& operator=(const FairQueue&) = delete;

  // Queues `work` of `cost` (the worker time it may take) from `caller` on
  // `session`, or refuses it with RESOURCE_EXHAUSTED saying why.
  absl::StatusOr<Admitted> Add(const std::string& caller, const std::string& session,
                               absl::Duration cost, absl::Time latest_start, absl::Time now,
                               Work work);
  // The next call in fair order, marked running; nullopt when no session is
  // ready.
  std::optional<Dispatched> PopNext(absl::Time now);
  // The running call `id` gave its worker back. True when its session has
  // another call queued, which is ready now (one more PopNext).
  bool Finish(uint64_t id, absl::Time now);

  // Estimated wait of a call arriving now from a caller with nothing queued,
  // on an idle session.
  absl::Duration EstimatedWait(absl::Time now) const;
  // Nothing of the session's is queued or running.
  bool SessionIdle(const std::string& session) const;
  // Calls queued or running.
  int outstanding() const;

 private:
  struct QueuedCall {
    uint64_t id;
    std::string caller;
    absl::Duration cost;
    absl::Time admitted;
    Work work;
  };
  struct RunningCall {
    std::string caller;
    std::string session;
    absl::Duration cost;
    absl::Time started;
  };
  struct SessionState {
    std::deque<QueuedCall> queued;
    absl::Duration queued_cost;
    // When its last queued call is estimated to end: a call behind it waits
    // for it however fair order places it.
    absl::Time queued_until = absl::InfinitePast();
    std::optional<uint64_t> running;
  };
  struct CallerState {
    // Virtual start of the caller's next call.
    absl::Duration tag;
    // Sessions whose first queued call is this caller's and may start now,
    // by that call's id (arrival order). Non-empty exactly when the caller
    // is in ready_callers_.
    std::map<uint64_t, std::string> ready_sessions;
    absl::Duration queued_cost;
    // The cost of its latest call: the size of the call that straddles a
    // virtual time, for the estimate.
    absl::Duration last_cost;
    int outstanding = 0;
  };

  // Null `caller`: one with nothing queued; null `session`: an idle one.
  absl::Duration EstimatedWaitLocked(const std::string* caller, const std::string* session,
                                     absl::Time now) const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);
  // When the workers will have done `work` more, as a fluid spread over them
  // from when each frees up.
  absl::Duration FluidStart(absl::Duration work, absl::Time now) const
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);
  // The session's first queued call (of `caller`) may start.
  void MakeReady(const std::string& caller, const std::string& session)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);

  const Limits limits_;
  mutable std::mutex mutex_;
  uint64_t next_id_ ABSL_GUARDED_BY(mutex_) = 1;
  int outstanding_ ABSL_GUARDED_BY(mutex_) = 0;
  // The tag of the last call started.
  absl::Duration virtual_now_ ABSL_GUARDED_BY(mutex_);
  std::unordered_map<std::string, SessionState> sessions_ ABSL_GUARDED_BY(mutex_);
  // Callers with calls queued or running.
  std::unordered_map<std::string, CallerState> callers_ ABSL_GUARDED_BY(mutex_);
  // (tag, caller) of every caller with a ready session: the smallest goes
  // next.
  std::set<std::pair<absl::Duration, std::string>> ready_callers_ ABSL_GUARDED_BY(mutex_);
  std::map<uint64_t, RunningCall> running_ ABSL_GUARDED_BY(mutex_);
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_SCHEDULING_FAIR_QUEUE_H_
