#ifndef RBPLAN_SERVER_ADMISSION_SESSION_ADMISSION_H_
#define RBPLAN_SERVER_ADMISSION_SESSION_ADMISSION_H_

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/agent/planning_agent.h"
#include "core/util/clock.h"
#include "server/admission/principal_quotas.h"
#include "server/admission/session_limits.h"
#include "server/auth/principal.h"
#include "server/metrics/server_metrics.h"
#include "server/store/session_store.h"

namespace rbplan::server {

// Whether a call may have what it asks for (docs/ARCHITECTURE.md, The
// server's rooms): a new session within --max-sessions, this process's
// session memory budget and its principal's session quota; a plan, an update
// or a stream within its principal's quotas. Refusals are RESOURCE_EXHAUSTED
// naming the limit and its flag, counted in the metrics.
//
// --max-sessions counts the store's sessions: the store refuses the create
// that would pass it in the same atomic step that writes the session
// (SessionStore::CreateWithin), so that every replica on one store shares
// one count. ReserveCreate checks it early as well (no agent is built for a
// create that cannot be stored), reading the count outside any lock. The
// memory budget is this process's, as the memory is. Thread-safe.
class SessionAdmission {
 public:
  // `store` and `metrics` (may be null) and `clock` must outlive this.
  SessionAdmission(const SessionLimits& limits, const SessionStore* store, ServerMetrics* metrics,
                   const Clock* clock);

  SessionAdmission(const SessionAdmission&) = delete;
  SessionAdmission& operator=(const SessionAdmission&) = delete;

  // A session being built, holding its place, its memory and its owner's
  // share until Finish: kept when the session was stored, given back when
  // not. Finish runs once; later calls do nothing.
  class CreateReservation {
   public:
    void Finish(bool stored);
    ~CreateReservation() { Finish(false); }

   private:
    friend class SessionAdmission;
    CreateReservation(SessionAdmission* admission, AgentMemoryEstimate memory, std::string owner)
        : admission_(admission), memory_(std::move(memory)), owner_(std::move(owner)) {}

    SessionAdmission* const admission_;
    const AgentMemoryEstimate memory_;
    const std::string owner_;
    std::atomic<bool> finished_{false};
  };

  // A place for a session of `agent` owned by `owner`, or the refusal.
  absl::StatusOr<std::shared_ptr<CreateReservation>> ReserveCreate(const AgentConfig& agent,
                                                                   const std::string& owner);
  // A session the store held at start: its memory and its owner's share
  // count from now on.
  void CountStored(const AgentConfig& agent, const std::string& owner);
  // A stored session was deleted: its memory and its owner's share come back.
  void ReleaseStored(const AgentConfig& agent, const std::string& owner);

  // OK, or the quota refusal (counted) when `principal` may not plan or
  // update now (one token of PrincipalQuotas' bucket).
  absl::Status TakePlan(const Principal& principal);
  absl::Status TakeUpdate(const Principal& principal);
  // A Run stream of `principal`'s, within --principal-max-streams.
  absl::Status ReserveStream(const Principal& principal);
  void ReleaseStream(const Principal& principal);

 private:
  void ReleaseMemory(const AgentMemoryEstimate& memory);
  absl::Status Counted(absl::Status status, PrincipalQuotas::Limit limit);

  const SessionLimits limits_;
  const SessionStore* const store_;
  ServerMetrics* const metrics_;
  const Clock* const clock_;
  PrincipalQuotas quotas_;

  // Sessions being built in this process, counted against --max-sessions
  // with the store's until stored (the early check).
  std::atomic<int64_t> pending_creates_{0};
  std::mutex memory_mutex_;
  // The estimated memory of every stored and pending session of this
  // process, against --session-memory-budget-mib: each session's own bytes,
  // and each map's cost-to-go field once (the sessions of one map share it,
  // ModelTableCache).
  AgentMemoryLedger reserved_memory_ ABSL_GUARDED_BY(memory_mutex_);
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_ADMISSION_SESSION_ADMISSION_H_
