#include "server/session_scheduler.h"

#include <algorithm>
#include <iterator>
#include <utility>

#include "absl/strings/str_cat.h"

namespace rbplan::server {

SessionScheduler::SessionScheduler(int workers, absl::Duration idle_spin, int nice,
                                   ServerMetrics* metrics, int max_queued_calls)
    : metrics_(metrics),
      admission_(workers, max_queued_calls),
      pool_(workers, idle_spin, nice) {}

SessionScheduler::~SessionScheduler() {
  // Explicitly, before any member goes: the jobs use admission_ and slots.
  pool_.StopAndJoin();
}

std::shared_ptr<SessionScheduler::Slot> SessionScheduler::FindOrAdd(const std::string& session) {
  std::lock_guard lock(slots_mutex_);
  std::shared_ptr<Slot>& slot = slots_[session];
  if (slot == nullptr) {
    slot = std::make_shared<Slot>();
    std::lock_guard slot_lock(slot->mutex);
    slot->last_used = absl::Now();
  }
  return slot;
}

std::shared_ptr<SessionScheduler::Slot> SessionScheduler::Find(const std::string& session) {
  std::lock_guard lock(slots_mutex_);
  auto it = slots_.find(session);
  return it == slots_.end() ? nullptr : it->second;
}

std::function<void()> SessionScheduler::MakeJob(std::shared_ptr<Slot> slot, absl::Duration cost,
                                                AdmissionController::Ticket ticket,
                                                std::function<SendAnswer(absl::Duration)> work) {
  return [this, slot = std::move(slot), cost, ticket, work = std::move(work)] {
    const absl::Time start = absl::Now();
    admission_.Started(ticket, start);
    const absl::Duration waited = start - ticket.admitted;
    if (metrics_ != nullptr) metrics_->ObserveQueueWait(waited);
    const SendAnswer send_answer = work(waited);
    admission_.Finished(ticket);
    std::function<void()> next;
    {
      std::lock_guard lock(slot->mutex);
      slot->backlog -= cost;
      slot->last_used = absl::Now();
      if (slot->waiting.empty()) {
        slot->busy = false;
      } else {
        next = std::move(slot->waiting.front());
        slot->waiting.pop_front();
      }
    }
    // The session's next call goes to the back of the pool's queue, so that
    // a busy session cannot starve the others.
    if (next) pool_.Submit(std::move(next));
    // Last: whoever gets the answer may call again at once (see SendAnswer).
    if (send_answer) send_answer();
  };
}

void SessionScheduler::Schedule(const std::string& session, absl::Duration cost,
                                absl::Time latest_start,
                                std::function<SendAnswer(absl::Duration)> work,
                                std::function<void(absl::Status)> refuse) {
  const std::shared_ptr<Slot> slot = FindOrAdd(session);
  const absl::Time now = absl::Now();
  std::function<void()> run_now;
  absl::Status refused;
  {
    std::lock_guard lock(slot->mutex);
    slot->last_used = now;
    // Admitted under the session's lock, so that its backlog is exact.
    absl::StatusOr<AdmissionController::Ticket> ticket =
        admission_.Admit(cost, slot->backlog, latest_start, now);
    if (!ticket.ok()) {
      refused = ticket.status();
    } else {
      slot->backlog += cost;
      std::function<void()> job = MakeJob(slot, cost, *ticket, std::move(work));
      if (slot->busy) {
        slot->waiting.push_back(std::move(job));
      } else {
        slot->busy = true;
        run_now = std::move(job);
      }
    }
  }
  if (!refused.ok()) {
    refuse(refused);
    return;
  }
  if (run_now) pool_.Submit(std::move(run_now));
}

void SessionScheduler::Touch(const std::string& session) {
  const std::shared_ptr<Slot> slot = FindOrAdd(session);
  std::lock_guard lock(slot->mutex);
  slot->last_used = absl::Now();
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
  slot->last_used = absl::Now();
  return absl::OkStatus();
}

void SessionScheduler::DetachStream(const std::string& session) {
  std::lock_guard lock(slots_mutex_);
  auto it = slots_.find(session);
  if (it == slots_.end()) return;
  std::lock_guard slot_lock(it->second->mutex);
  it->second->stream_attached = false;
  it->second->last_used = absl::Now();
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
      idle = !slot.busy && slot.waiting.empty() && !slot.stream_attached && slot.last_used < cutoff;
      // Removed while both locks are held: no call can slip in between the
      // idleness test and the removal.
      if (idle && remove(it->first)) ++removed;
    }
    it = idle ? slots_.erase(it) : std::next(it);
  }
  return removed;
}

}  // namespace rbplan::server
