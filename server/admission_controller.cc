#include "server/admission_controller.h"

#include <algorithm>
#include <functional>
#include <queue>
#include <vector>

#include "absl/strings/str_cat.h"

namespace rbplan::server {

AdmissionController::AdmissionController(int workers, int max_outstanding)
    : workers_(std::max(1, workers)), max_outstanding_(std::max(1, max_outstanding)) {}

absl::Duration AdmissionController::EstimatedWaitLocked(absl::Time now) const {
  // When each worker becomes free, relative to now: running tasks free theirs
  // after their remaining cost, idle workers are free at once.
  std::priority_queue<absl::Duration, std::vector<absl::Duration>, std::greater<>> free_at;
  std::vector<absl::Duration> queued;
  for (const auto& [id, task] : tasks_) {
    if (task.started.has_value()) {
      free_at.push(std::max(absl::ZeroDuration(), task.cost - (now - *task.started)));
    } else {
      queued.push_back(task.cost);
    }
  }
  // More running tasks than workers cannot happen with one pool, but a
  // continuation may start before its predecessor's Finished: count it once.
  while (static_cast<int>(free_at.size()) > workers_) free_at.pop();
  while (static_cast<int>(free_at.size()) < workers_) free_at.push(absl::ZeroDuration());
  for (const absl::Duration cost : queued) {
    const absl::Duration start = free_at.top();
    free_at.pop();
    free_at.push(start + cost);
  }
  return free_at.top();
}

absl::StatusOr<AdmissionController::Ticket> AdmissionController::Admit(
    absl::Duration cost, absl::Duration session_backlog, absl::Time latest_start, absl::Time now) {
  std::lock_guard lock(mutex_);
  // First and cheap: a full queue refuses without an estimate, so that a
  // flood is shed in constant time.
  if (static_cast<int>(tasks_.size()) >= max_outstanding_) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "server overloaded: ", tasks_.size(),
        " calls are queued or running, the most it admits (--max-queued-calls); retry later"));
  }
  const absl::Duration wait = std::max(EstimatedWaitLocked(now), session_backlog);
  if (now + wait > latest_start) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "server overloaded: the call would wait about ", absl::FormatDuration(wait),
        " for a worker but must start within ",
        absl::FormatDuration(std::max(absl::ZeroDuration(), latest_start - now)),
        " (its deadline, or --max-queue-wait for a call without one); retry later or with a "
        "longer deadline"));
  }
  Ticket ticket{next_id_++, now, wait};
  tasks_.emplace(ticket.id, Task{cost, std::nullopt});
  return ticket;
}

void AdmissionController::Started(const Ticket& ticket, absl::Time now) {
  std::lock_guard lock(mutex_);
  auto it = tasks_.find(ticket.id);
  if (it != tasks_.end()) it->second.started = now;
}

void AdmissionController::Finished(const Ticket& ticket) {
  std::lock_guard lock(mutex_);
  tasks_.erase(ticket.id);
}

absl::Duration AdmissionController::EstimatedWait(absl::Time now) const {
  std::lock_guard lock(mutex_);
  return EstimatedWaitLocked(now);
}

int AdmissionController::outstanding() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(tasks_.size());
}

}  // namespace rbplan::server
