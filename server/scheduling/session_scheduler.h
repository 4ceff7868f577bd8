#ifndef RBPLAN_SERVER_SCHEDULING_SESSION_SCHEDULER_H_
#define RBPLAN_SERVER_SCHEDULING_SESSION_SCHEDULER_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/time/time.h"
#include "core/util/clock.h"
#include "server/scheduling/fair_queue.h"
#include "server/metrics/server_metrics.h"
#include "server/scheduling/worker_pool.h"

namespace rbplan::server {

// Where and when the work on sessions runs (docs/ARCHITECTURE.md, A Plan): each session's
// calls one at a time, in arrival order; different sessions in parallel on
// one worker pool, shared fairly between callers (FairQueue); and a call
// that cannot start in time for its deadline refused at once. Keeps what it
// learns about each session (filter-step and plan times) to estimate the
// cost of its next calls, and which sessions have a Run stream attached.
// Local to this process: replicas sharing a durable store each have their
// own. Thread-safe.
class SessionScheduler {
 public:
  // `metrics` may be null. `idle_spin`, `nice`: see WorkerPool.
  // `max_queued_calls`, `max_queued_calls_per_caller`: see FairQueue.
  // `clock` tells the time of queue deadlines and of a session's last use
  // (a test's ManualClock); it must outlive the scheduler.
  SessionScheduler(int workers, absl::Duration idle_spin, int nice, ServerMetrics* metrics,
                   int max_queued_calls = 1024, int max_queued_calls_per_caller = 256,
                   const Clock* clock = Clock::Real());
  // Runs every queued call (accepted calls must answer), then joins.
  ~SessionScheduler();

  SessionScheduler(const SessionScheduler&) = delete;
  SessionScheduler& operator=(const SessionScheduler&) = delete;

  // What a call's work hands back: sends the call's answer (may be empty).
  // The scheduler runs it only after the call has given back its worker and
  // its place in the queue: a client that
  // calls again the moment it has the answer is then admitted against what
  // is really still queued, not against the call it was just answered.
  using SendAnswer = std::function<void()>;

  // Runs `work` on a worker after the session's earlier calls, in fair order
  // between callers, then the SendAnswer it returns; or calls `refuse` at
  // once with RESOURCE_EXHAUSTED when the queue is full or by the estimate
  // the call could not start by `latest_start`. `caller` names who the call
  // comes from (CallContext::caller). `cost` is the worker time the call may
  // take. `work` receives how long it waited.
  void Schedule(const std::string& caller, const std::string& session, absl::Duration cost,
                absl::Time latest_start, std::function<SendAnswer(absl::Duration waited)> work,
                std::function<void(absl::Status)> refuse);

  // A call used the session (eviction counts from the last use).
  void Touch(const std::string& session);
  // FAILED_PRECONDITION when another stream is attached.
  absl::Status AttachStream(const std::string& session);
  void DetachStream(const std::string& session);
  // Drops what is known of a deleted session. Calls already queued keep
  // running (and find it gone).
  void Forget(const std::string& session);

  // Estimated worker time of the session's next filter step (a moving
  // average of the measured ones), and the measurement.
  absl::Duration UpdateCost(const std::string& session);
  void RecordUpdate(const std::string& session, absl::Duration took);
  // Estimated worker time of a plan with this budget and iteration cap: the
  // budget, or less once a plan with no smaller cap stopped on its cap.
  absl::Duration PlanCost(const std::string& session, absl::Duration budget,
                          int64_t max_iterations);
  void RecordCappedPlan(const std::string& session, int64_t max_iterations, absl::Duration took);
  // Any plan's time per iteration, for the server-wide estimate that prices
  // a capped plan of a session that has not run one yet.
  void RecordIterationTime(int64_t iterations, absl::Duration took);

  // For every session idle since before `cutoff` (nothing queued or running,
  // no stream attached), calls `remove(session)` while no call can reach it,
  // and forgets it. Returns how many `remove` accepted.
  int EvictIdle(absl::Time cutoff, const std::function<bool(const std::string&)>& remove);

  // Estimated wait of a call arriving now from a new caller on an idle
  // session.
  absl::Duration EstimatedWait() const { return queue_.EstimatedWait(clock_->Now()); }

 private:
  // The guess for a session's first filter step, before any was measured.
  static constexpr absl::Duration kFirstUpdateCost = absl::Milliseconds(1);
  // The guess for one search iteration before any plan was measured: several
  // times what the canonical scenario takes (docs/PERFORMANCE.md), so that an
  // unmeasured capped plan is priced high rather than low.
  static constexpr absl::Duration kFirstIterationCost = absl::Microseconds(100);

  struct Slot {
    // Held while the session's calls are queued and while it is evicted, so
    // that no call slips in between the idleness test and the removal.
    std::mutex mutex;
    absl::Time last_used ABSL_GUARDED_BY(mutex);
    bool stream_attached ABSL_GUARDED_BY(mutex) = false;
    absl::Duration update_cost ABSL_GUARDED_BY(mutex) = kFirstUpdateCost;
    int64_t capped_plan_iterations ABSL_GUARDED_BY(mutex) = 0;
    absl::Duration capped_plan_time ABSL_GUARDED_BY(mutex);
  };

  std::shared_ptr<Slot> FindOrAdd(const std::string& session);
  // Null when nothing is known of the session: measurements of a session
  // deleted meanwhile are dropped rather than bring it back.
  std::shared_ptr<Slot> Find(const std::string& session);
  // A worker's job: runs the next call in fair order, gives the worker back
  // (readying the session's next call), then sends the answer. One is
  // submitted per call that becomes ready, so each finds one.
  void RunNextCall();

  ServerMetrics* const metrics_;
  const Clock* const clock_;
  FairQueue queue_;
  std::mutex iteration_mutex_;
  // Moving average over all plans of the time per iteration.
  absl::Duration iteration_cost_ ABSL_GUARDED_BY(iteration_mutex_) = kFirstIterationCost;
  std::mutex slots_mutex_;
  std::unordered_map<std::string, std::shared_ptr<Slot>> slots_ ABSL_GUARDED_BY(slots_mutex_);
  // Last: stopped first, while everything its jobs touch is alive.
  WorkerPool pool_;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_SCHEDULING_SESSION_SCHEDULER_H_
