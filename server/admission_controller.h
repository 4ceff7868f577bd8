#ifndef RBPLAN_SERVER_ADMISSION_CONTROLLER_H_
#define RBPLAN_SERVER_ADMISSION_CONTROLLER_H_

#include <cstdint>
#include <map>
#include <mutex>
#include <optional>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace rbplan::server {

// Decides at once whether a call can still start in time, so that an
// overloaded server answers RESOURCE_EXHAUSTED immediately instead of late
// (DESIGN §4.2). It keeps the cost (the time a task may hold a worker: a
// plan's time budget, a filter step's measured duration) of every task
// admitted and not finished, and estimates a new task's start by scheduling
// the queued ones, in order, on the worker that frees up first. Costs are
// upper bounds (a plan may stop early on its iteration cap), so the estimate
// errs towards refusing. Times are passed in, which keeps it testable.
class AdmissionController {
 public:
  struct Ticket {
    uint64_t id = 0;
    absl::Time admitted;
    absl::Duration estimated_wait;
  };

  // At most `max_outstanding` tasks are admitted and not finished at once
  // (a bounded queue: past it, Admit refuses without estimating).
  explicit AdmissionController(int workers, int max_outstanding = 1024);

  // Admits a task of `cost` that has to wait at least `session_backlog` for
  // earlier calls on its session, unless its estimated start is later than
  // `latest_start` or the queue is full: then RESOURCE_EXHAUSTED saying why.
  absl::StatusOr<Ticket> Admit(absl::Duration cost, absl::Duration session_backlog,
                               absl::Time latest_start, absl::Time now);
  // The task got a worker / gave it back. Every admitted ticket must finish.
  void Started(const Ticket& ticket, absl::Time now);
  void Finished(const Ticket& ticket);

  // Estimated start delay of a task admitted now with no session backlog.
  absl::Duration EstimatedWait(absl::Time now) const;
  int outstanding() const;

 private:
  struct Task {
    absl::Duration cost;
    std::optional<absl::Time> started;
  };
  absl::Duration EstimatedWaitLocked(absl::Time now) const ABSL_SHARED_LOCKS_REQUIRED(mutex_);

  const int workers_;
  const int max_outstanding_;
  mutable std::mutex mutex_;
  uint64_t next_id_ ABSL_GUARDED_BY(mutex_) = 1;
  // Ordered by id, which is the admission (and so the queue) order.
  std::map<uint64_t, Task> tasks_ ABSL_GUARDED_BY(mutex_);
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_ADMISSION_CONTROLLER_H_
