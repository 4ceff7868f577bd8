#ifndef RBPLAN_SERVER_SESSION_MANAGER_H_
#define RBPLAN_SERVER_SESSION_MANAGER_H_

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "core/util/clock.h"
#include "rbplan/v1/planning_service.pb.h"
#include "server/admission/session_admission.h"
#include "server/admission/session_limits.h"
#include "server/metrics/server_metrics.h"
#include "server/network/stream_watchdog.h"
#include "server/scheduling/session_scheduler.h"
#include "server/store/session_store.h"
#include "server/work/session_work.h"

namespace rbplan::server {

template <typename T>
using Reply = std::function<void(absl::StatusOr<T>)>;

// Sessions and the work on them. Calls on one session run one at a time, in
// arrival order (a per-session queue feeding the pool); calls on different
// sessions run in parallel on the worker pool. Filter steps, plans, belief
// dumps and agent construction run on the pool, never on the caller's
// thread; the quick reads (GetSession, ListSessions, DeleteSession) answer
// directly. Asynchronous methods call `reply` exactly once: at once (on the
// caller's thread) when the call is refused, else on a worker.
class SessionManager {
 public:
  using AgentFactory = SessionWork::AgentFactory;

  // The default factory: PlanningAgent::Create with `caches` (quadrature
  // rules, model tables) shared by every session.
  static AgentFactory DefaultAgentFactory(AgentCaches caches);
  // The same with caches of its own.
  static AgentFactory DefaultAgentFactory();

  // `metrics` may be null. Starts limits.workers worker threads and, when
  // limits.session_idle_ttl > 0, an evictor thread. `clock` tells the time
  // of deadlines, idle TTLs, quotas and the resources' times (a test's
  // ManualClock); it must outlive the manager.
  SessionManager(SessionLimits limits, std::shared_ptr<SessionStore> store,
                 AgentFactory agent_factory, ServerMetrics* metrics,
                 const Clock* clock = Clock::Real());
  // Finishes every queued call, then stops the threads.
  ~SessionManager();

  SessionManager(const SessionManager&) = delete;
  SessionManager& operator=(const SessionManager&) = delete;

  void CreateSession(const v1::CreateSessionRequest& request, const CallContext& call,
                     Reply<v1::Session> reply);
  // The quick reads answer for `principal`: its own sessions (an admin's:
  // every one); another principal's is NOT_FOUND, as a missing one.
  absl::StatusOr<v1::Session> GetSession(const v1::GetSessionRequest& request,
                                         const Principal& principal = Principal());
  absl::StatusOr<v1::ListSessionsResponse> ListSessions(const v1::ListSessionsRequest& request,
                                                        const Principal& principal = Principal());
  absl::Status DeleteSession(const v1::DeleteSessionRequest& request,
                             const Principal& principal = Principal());
  void UpdateBelief(const v1::UpdateBeliefRequest& request, const CallContext& call,
                    Reply<v1::UpdateBeliefResponse> reply);
  void Plan(const v1::PlanRequest& request, const CallContext& call, Reply<v1::PlanResponse> reply);
  void GetBelief(const v1::GetBeliefRequest& request, const CallContext& call,
                 Reply<v1::Belief> reply);

  // The Run stream's parts. A session has at most one attached stream:
  // AttachStream is FAILED_PRECONDITION when another is attached, NOT_FOUND
  // for an unknown session. DetachStream releases it (and deletes the session
  // when asked). PlanSession plans from the current belief; UpdateAndPlan
  // applies a step and plans from the result as one call on the session, so
  // nothing can come between the two.
  absl::Status AttachStream(const std::string& name, const Principal& principal = Principal());
  void DetachStream(const std::string& name, bool delete_session,
                    const Principal& principal = Principal());
  void PlanSession(const std::string& name, const PlanInput& input, const CallContext& call,
                   Reply<v1::PlanResponse> reply);
  void UpdateAndPlan(const std::string& name, UpdateInput update, const PlanInput& plan,
                     const CallContext& call, Reply<v1::RunResponse> reply);
  // The session resource of `name` (for the first Run answer).
  absl::StatusOr<v1::Session> SessionResource(const std::string& name);

  // Deletes sessions unused for longer than the idle TTL and idle now (no
  // queued call, no attached stream). Returns how many. Called by the
  // evictor thread; public for tests.
  int EvictIdleSessions(absl::Time now);

  const SessionLimits& limits() const { return limits_; }
  absl::StatusOr<int64_t> session_count() const { return store_->Count(); }
  StreamWatchdog* stream_watchdog() { return &stream_watchdog_; }
  // Estimated queue wait of a call arriving now on an idle session.
  absl::Duration EstimatedWait() const { return scheduler_->EstimatedWait(); }

 private:
  // The stored record of a session; NOT_FOUND when there is none.
  absl::StatusOr<VersionedRecord> Lookup(const std::string& name) const;
  // A record of the session for checking a call before it is queued: its
  // config and agent kind, which never change (SessionStore::Peek; no store
  // round trip when this process holds the session), and NOT_FOUND unless
  // `principal` owns it. The worker then reads the current version.
  absl::StatusOr<VersionedRecord> LookupOwned(const std::string& name,
                                              const Principal& principal) const;
  // When a call that needs `work` of worker time must start at the latest.
  absl::Time LatestStart(const CallContext& call, absl::Duration work) const;
  void PublishSessionCount();
  void EvictorLoop();
  // Deletes a stored session and gives its admission back; the store's
  // error (NOT_FOUND) when it was not there. `principal` (null: the server
  // itself) must see the session.
  absl::Status RemoveStoredSession(const std::string& name, const Principal* principal);

  const SessionLimits limits_;
  const std::shared_ptr<SessionStore> store_;
  ServerMetrics* const metrics_;
  const Clock* const clock_;

  // Session counts, the memory budget, quotas (server/admission).
  SessionAdmission admission_;
  // Times out Run streams whose client went quiet (run_stream_reactor.h).
  StreamWatchdog stream_watchdog_;

  std::mutex evictor_mutex_;
  std::condition_variable evictor_wake_;
  bool stopping_ ABSL_GUARDED_BY(evictor_mutex_) = false;
  std::thread evictor_;

  // The work the scheduler runs (server/work). Made once the scheduler is
  // (it records costs there) and outlives it: the destructor resets the
  // scheduler first, finishing the queued calls while everything they touch
  // is still alive.
  std::unique_ptr<SessionWork> work_;
  std::unique_ptr<SessionScheduler> scheduler_;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_SESSION_MANAGER_H_
