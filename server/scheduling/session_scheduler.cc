#include "server/scheduling/session_scheduler.h"

#include <algorithm>
#include <iterator>
#include <optional>
#include <utility>

#include "absl/strings/str_cat.h"

namespace rbplan::server {

SessionScheduler::SessionScheduler(int workers, absl::Duration idle_spin, int nice,
                                   ServerMetrics* metrics, int max_queued_calls,
                                   int max_queued_calls_per_caller, const Clock* clock)
    : metrics_(metrics),
      clock_(clock),
      queue_(FairQueue::Limits{workers, max_queued_calls, max_queued_calls_per_caller}),
      pool_(workers, idle_spin, nice) {}

SessionScheduler::~SessionScheduler() {
  // Explicitly, before any member goes: the jobs use queue_ and the slots.
  pool_.StopAndJoin();
}

std::shared_ptr<SessionScheduler::Slot> SessionScheduler::FindOrAdd(const std::string& session) {
  std::lock_guard lock(slots_mutex_);
  std::shared_ptr<Slot>& slot = slots_[session];
  if (slot == nullptr) {
    slot = std::make_shared<Slot>();
    std::lock_guard slot_lock(slot->mutex);
    slot->last_used = clock_->Now();
  }
  return slot;
}

std::shared_ptr<SessionScheduler::Slot> SessionScheduler::Find(const std::string& session) {
  std::lock_guard lock(slots_mutex_);
  auto it = slots_.find(session);
  return it == slots_.end() ? nullptr : it->second;
}

void SessionScheduler::RunNextCall() {
  std::optional<FairQueue::Dispatched> call = queue_.PopNext(clock_->Now());
  // Cannot happen: every ready call submitted one job.
  if (!call.has_value()) return;
  if (metrics_ != nullptr) metrics_->ObserveQueueWait(call->waited);
  const SendAnswer send_answer = call->work(call->waited);
  // Used until now, before the session can look idle to the evictor.
  if (const std::shared_ptr<Slot> slot = Find(call->session); slot != nullptr) {
    std::lock_guard lock(slot->mutex);
    slot->last_used = clock_->Now();
  }
  // The session's next call takes its turn in fair order, like any other.
  if (queue_.Finish(call->id, clock_->Now())) pool_.Submit([this] { RunNextCall(); });
  // Last: whoever gets the answer may call again at once (see SendAnswer).
  if (send_answer) send_answer();
}

void SessionScheduler::Schedule(const std::string& caller, const std::string& session,
                                absl::Duration cost, absl::Time latest_start,
                                std::function<SendAnswer(absl::Duration)> work,
                                std::function<void(absl::Status)> refuse) {
  const std::shared_ptr<Slot> slot = FindOrAdd(session);
  const absl::Time now = clock_->Now();
  absl::StatusOr<FairQueue::Admitted> admitted;
  {
    // Queued under the session's lock: EvictIdle cannot remove it meanwhile.
    std::lock_guard lock(slot->mutex);
    slot->last_used = now;
    admitted = queue_.Add(caller, session, cost, latest_start, now, std::move(work));
  }
  if (!admitted.ok()) {
    refuse(admitted.status());
    return;
  }
  if (admitted->session_became_ready) pool_.Submit([this] { RunNextCall(); });
}

void SessionScheduler::Touch(const std::string& session) {
  const std::shared_ptr<Slot> slot = FindOrAdd(session);
  std::lock_guard lock(slot->mutex);
  slot->last_used = clock_->Now();
}

absl::Status SessionScheduler::AttachStream(const std::string& session) {
  const std::shared_ptr<Slot> slot = FindOrAdd(session);
  std::lock_guard lock(slot->mutex);
  if (slot->stream_attached) {
    return absl::FailedPreconditionError(absl::StrCat(
        "start.name: session \"", session,
        "\" already has an active Run stream; a session is driven by one stream at a time"));
  }
  slot->stream_attached = true;
  slot->last_used = clock_->Now();
  return absl::OkStatus();
}

void SessionScheduler::DetachStream(const std::string& session) {
  std::lock_guard lock(slots_mutex_);
  auto it = slots_.find(session);
  if (it == slots_.end()) return;
  std::lock_guard slot_lock(it->second->mutex);
  it->second->stream_attached = false;
  it->second->last_used = clock_->Now();
}

void SessionScheduler::Forget(const std::string& session) {
  std::lock_guard lock(slots_mutex_);
  slots_.erase(session);
}

absl::Duration SessionScheduler::UpdateCost(const std::string& session) {
  const std::shared_ptr<Slot> slot = Find(session);
  if (slot == nullptr) return kFirstUpdateCost;
  std::lock_guard lock(slot->mutex);
  return slot->update_cost;
}

void SessionScheduler::RecordUpdate(const std::string& session, absl::Duration took) {
  const std::shared_ptr<Slot> slot = Find(session);
  if (slot == nullptr) return;
  std::lock_guard lock(slot->mutex);
  slot->update_cost = 0.8 * slot->update_cost + 0.2 * took;
}

absl::Duration SessionScheduler::PlanCost(const std::string& session, absl::Duration budget,
                                          int64_t max_iterations) {
  // Without the session's own measurement, a capped plan is priced at twice
  // the server's time per iteration (a cap without a budget runs within
  // --max-budget, which would otherwise be its price, and refuse every
  // deadline-less call behind it).
  absl::Duration by_iterations;
  {
    std::lock_guard lock(iteration_mutex_);
    by_iterations = 2 * iteration_cost_ * std::min<int64_t>(max_iterations, int64_t{1} << 40) +
                    absl::Milliseconds(1);
  }
  const std::shared_ptr<Slot> slot = Find(session);
  if (slot == nullptr) return std::min(budget, by_iterations);
  std::lock_guard lock(slot->mutex);
  // A plan capped by iterations takes about as long whatever its budget;
  // 1.5 times the measured time and 1 ms absorb the noise.
  if (slot->capped_plan_iterations > 0 && max_iterations <= slot->capped_plan_iterations) {
    return std::min(budget, 1.5 * slot->capped_plan_time + absl::Milliseconds(1));
  }
  return std::min(budget, by_iterations);
}

void SessionScheduler::RecordIterationTime(int64_t iterations, absl::Duration took) {
  if (iterations <= 0) return;
  std::lock_guard lock(iteration_mutex_);
  iteration_cost_ = 0.9 * iteration_cost_ + 0.1 * (took / iterations);
}

void SessionScheduler::RecordCappedPlan(const std::string& session, int64_t max_iterations,
                                        absl::Duration took) {
  const std::shared_ptr<Slot> slot = Find(session);
  if (slot == nullptr) return;
  std::lock_guard lock(slot->mutex);
  slot->capped_plan_iterations = max_iterations;
  slot->capped_plan_time = took;
}

int SessionScheduler::EvictIdle(absl::Time cutoff,
                                const std::function<bool(const std::string&)>& remove) {
  int removed = 0;
  std::lock_guard lock(slots_mutex_);
  for (auto it = slots_.begin(); it != slots_.end();) {
    bool idle;
    {
      std::lock_guard slot_lock(it->second->mutex);
      const Slot& slot = *it->second;
      idle = !slot.stream_attached && slot.last_used < cutoff && queue_.SessionIdle(it->first);
      // Removed while both locks are held: no call can slip in between the
      // idleness test and the removal.
      if (idle && remove(it->first)) ++removed;
    }
    it = idle ? slots_.erase(it) : std::next(it);
  }
  return removed;
}

}  // namespace rbplan::server
