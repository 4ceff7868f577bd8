#include "server/scheduling/fair_queue.h"

#include <algorithm>
#include <vector>

#include "absl/strings/str_cat.h"

namespace rbplan::server {

FairQueue::FairQueue(Limits limits) : limits_(limits) {}

absl::Duration FairQueue::FluidStart(absl::Duration work, absl::Time now) const {
  // When each worker frees up, relative to now: a running call after the
  // rest of its cost (at once when it overran), an idle worker at once.
  std::vector<absl::Duration> free_at;
  for (const auto& [id, call] : running_) {
    free_at.push_back(std::max(absl::ZeroDuration(), call.cost - (now - call.started)));
  }
  const size_t workers = static_cast<size_t>(std::max(1, limits_.workers));
  std::sort(free_at.begin(), free_at.end());
  free_at.resize(std::min(free_at.size(), workers));
  free_at.insert(free_at.begin(), workers - free_at.size(), absl::ZeroDuration());
  // Fill the work in from the first free worker on: between the j-th and the
  // (j+1)-th to free up, j workers drain it. Greedy dispatch of the same
  // work starts the next call no later than this.
  absl::Duration start = free_at[0];
  absl::Duration left = work;
  for (size_t j = 1; j <= workers; ++j) {
    if (j == workers) return start + left / static_cast<int64_t>(j);
    const absl::Duration span = free_at[j] - start;
    if (left <= span * static_cast<int64_t>(j)) return start + left / static_cast<int64_t>(j);
    left -= span * static_cast<int64_t>(j);
    start = free_at[j];
  }
  return start;
}

absl::Duration FairQueue::EstimatedWaitLocked(const std::string* caller, const std::string* session,
                                              absl::Time now) const {
  auto own = caller == nullptr ? callers_.end() : callers_.find(*caller);
  const absl::Duration own_queued =
      own == callers_.end() ? absl::ZeroDuration() : own->second.queued_cost;
  const absl::Duration own_start =
      own == callers_.end() ? virtual_now_ : std::max(own->second.tag, virtual_now_);
  // The call's own virtual start: after all its caller's queued work.
  const absl::Duration call_tag = own_start + own_queued;
  absl::Duration ahead = own_queued;
  for (const auto& [key, other] : callers_) {
    if (own != callers_.end() && &other == &own->second) continue;
    if (other.queued_cost <= absl::ZeroDuration()) continue;
    const absl::Duration other_start = std::max(other.tag, virtual_now_);
    if (other_start > call_tag) continue;
    // Its calls that start virtually before this one, the straddling one
    // (or one with an equal tag) included.
    ahead += std::min(other.queued_cost, call_tag - other_start + other.last_cost);
  }
  absl::Duration wait = FluidStart(ahead, now);
  // And no earlier than the session's earlier calls are done: the running
  // one and the queued ones after it, and its last queued call's estimated
  // end (it may be someone else's, with its own wait).
  if (auto found = session == nullptr ? sessions_.end() : sessions_.find(*session);
      found != sessions_.end()) {
    const SessionState& state = found->second;
    absl::Duration session_backlog = state.queued_cost;
    if (state.running.has_value()) {
      const RunningCall& running = running_.at(*state.running);
      session_backlog += std::max(absl::ZeroDuration(), running.cost - (now - running.started));
    }
    if (!state.queued.empty())
      session_backlog = std::max(session_backlog, state.queued_until - now);
    wait = std::max(wait, session_backlog);
  }
  return wait;
}

absl::StatusOr<FairQueue::Admitted> FairQueue::Add(const std::string& caller,
                                                   const std::string& session, absl::Duration cost,
                                                   absl::Time latest_start, absl::Time now,
                                                   Work work) {
  std::lock_guard lock(mutex_);
  // First and cheap: the bounds refuse without an estimate, so that a flood
  // is shed in constant time.
  if (outstanding_ >= limits_.max_queued_calls) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "server overloaded: ", outstanding_,
        " calls are queued or running, the most it admits (--max-queued-calls); retry later"));
  }
  auto found = callers_.find(caller);
  if (found != callers_.end() && found->second.outstanding >= limits_.max_queued_calls_per_caller) {
    return absl::ResourceExhaustedError(
        absl::StrCat("server overloaded for this client: ", found->second.outstanding,
                     " of its calls are queued or running, the most one client may have "
                     "(--max-queued-calls-per-caller); retry when some are answered"));
  }
  const absl::Duration wait = EstimatedWaitLocked(&caller, &session, now);
  if (now + wait > latest_start) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "server overloaded: the call would wait about ", absl::FormatDuration(wait),
        " for a worker but must start within ",
        absl::FormatDuration(std::max(absl::ZeroDuration(), latest_start - now)),
        " (its deadline, or --max-queue-wait for a call without one); retry later or with a "
        "longer deadline"));
  }
  const uint64_t id = next_id_++;
  SessionState& state = sessions_[session];
  const bool became_ready = !state.running.has_value() && state.queued.empty();
  state.queued.push_back(QueuedCall{id, caller, cost, now, std::move(work)});
  state.queued_cost += cost;
  state.queued_until = now + wait + cost;
  if (found == callers_.end()) {
    found = callers_.emplace(caller, CallerState{}).first;
    found->second.tag = virtual_now_;
  }
  found->second.queued_cost += cost;
  found->second.last_cost = cost;
  ++found->second.outstanding;
  ++outstanding_;
  if (became_ready) MakeReady(caller, session);
  return Admitted{id, wait, became_ready};
}

void FairQueue::MakeReady(const std::string& caller, const std::string& session) {
  CallerState& state = callers_.at(caller);
  if (state.ready_sessions.empty()) {
    // Back from having nothing ready: from the current virtual time on, so
    // that a caller cannot save up its share.
    state.tag = std::max(state.tag, virtual_now_);
    ready_callers_.emplace(state.tag, caller);
  }
  state.ready_sessions.emplace(sessions_.at(session).queued.front().id, session);
}

std::optional<FairQueue::Dispatched> FairQueue::PopNext(absl::Time now) {
  std::lock_guard lock(mutex_);
  if (ready_callers_.empty()) return std::nullopt;
  const auto [tag, caller] = *ready_callers_.begin();
  ready_callers_.erase(ready_callers_.begin());
  virtual_now_ = std::max(virtual_now_, tag);
  CallerState& caller_state = callers_.at(caller);
  std::string session = std::move(caller_state.ready_sessions.begin()->second);
  caller_state.ready_sessions.erase(caller_state.ready_sessions.begin());
  SessionState& session_state = sessions_.at(session);
  QueuedCall call = std::move(session_state.queued.front());
  session_state.queued.pop_front();
  session_state.queued_cost -= call.cost;
  session_state.running = call.id;
  caller_state.queued_cost -= call.cost;
  caller_state.tag = tag + call.cost;
  // Its other ready sessions wait for the caller's next turn.
  if (!caller_state.ready_sessions.empty()) ready_callers_.emplace(caller_state.tag, caller);
  running_.emplace(call.id, RunningCall{caller, session, call.cost, now});
  return Dispatched{call.id, std::move(session), now - call.admitted, std::move(call.work)};
}

bool FairQueue::Finish(uint64_t id, absl::Time now) {
  std::lock_guard lock(mutex_);
  auto found = running_.find(id);
  if (found == running_.end()) return false;
  const RunningCall call = std::move(found->second);
  running_.erase(found);
  --outstanding_;
  CallerState& caller_state = callers_.at(call.caller);
  // Charged what the call really took (a plan that stopped on its cap used
  // less than its budget), so that shares are of worker time.
  const absl::Duration corrected = caller_state.tag + ((now - call.started) - call.cost);
  if (!caller_state.ready_sessions.empty()) {
    ready_callers_.erase({caller_state.tag, call.caller});
    ready_callers_.emplace(corrected, call.caller);
  }
  caller_state.tag = corrected;
  if (--caller_state.outstanding == 0) callers_.erase(call.caller);

  SessionState& session_state = sessions_.at(call.session);
  session_state.running.reset();
  if (session_state.queued.empty()) {
    sessions_.erase(call.session);
    return false;
  }
  MakeReady(session_state.queued.front().caller, call.session);
  return true;
}

absl::Duration FairQueue::EstimatedWait(absl::Time now) const {
  std::lock_guard lock(mutex_);
  return EstimatedWaitLocked(nullptr, nullptr, now);
}

bool FairQueue::SessionIdle(const std::string& session) const {
  std::lock_guard lock(mutex_);
  return sessions_.find(session) == sessions_.end();
}

int FairQueue::outstanding() const {
  std::lock_guard lock(mutex_);
  return outstanding_;
}

}  // namespace rbplan::server
