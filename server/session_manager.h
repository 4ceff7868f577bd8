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
#include "core/agent/planning_agent.h"
#include "rbplan/v1/planning_service.pb.h"
#include "server/auth/principal.h"
#include "server/plan_budget.h"
#include "server/request_validation.h"
#include "server/server_metrics.h"
#include "server/session_limits.h"
#include "server/session_scheduler.h"
#include "server/session_store.h"
#include "server/stream_watchdog.h"

namespace rbplan::server {

// What the edge knows of a call beyond its request.
struct CallContext {
  absl::Time deadline = absl::InfiniteFuture();
  // Set when the client cancels (or the server gives up on the call at
  // shutdown); plans poll it. May be null.
  std::shared_ptr<std::atomic<bool>> cancelled;
  // Who the call comes from, for fair shares of the workers (FairQueue): its
  // principal when calls are authenticated ("principal:<name>"), else the
  // client's connection (gRPC's peer address).
  std::string caller;
  // Who the call comes from, for session ownership: it sees and drives its
  // own sessions only (an admin also lists, reads and deletes the others').
  Principal principal;
};

// The fair-share caller of a call from `principal` on connection `peer`.
inline std::string FairShareCaller(const Principal& principal, const std::string& peer) {
  return principal.anonymous() ? peer : "principal:" + principal.name;
}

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
  using AgentFactory =
      std::function<absl::StatusOr<std::unique_ptr<PlanningAgent>>(const AgentConfig&)>;

  // The default factory: PlanningAgent::Create with one rule cache shared by
  // every session.
  static AgentFactory DefaultAgentFactory();

  // `metrics` may be null. Starts limits.workers worker threads and, when
  // limits.session_idle_ttl > 0, an evictor thread.
  SessionManager(SessionLimits limits, std::shared_ptr<SessionStore> store,
                 AgentFactory agent_factory, ServerMetrics* metrics);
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
  void UpdateAndPlan(const std::string& name, const UpdateInput& update, const PlanInput& plan,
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
  // The work itself, on a worker.
  absl::StatusOr<v1::Session> BuildSession(const std::string& name,
                                           const SessionSettings& settings,
                                           const CallContext& call);
  // Applies the update, reading again when another replica wrote the
  // session since it was read (TryApplyUpdate's ABORTED).
  absl::StatusOr<v1::UpdateBeliefResponse> ApplyUpdate(const std::string& name,
                                                       const UpdateInput& input);
  absl::StatusOr<v1::UpdateBeliefResponse> TryApplyUpdate(const std::string& name,
                                                          const UpdateInput& input);
  absl::StatusOr<v1::PlanResponse> RunPlan(const std::string& name, const PlanInput& input,
                                           const CallContext& call, absl::Duration queue_wait);

  // The stored record of a session; NOT_FOUND when there is none.
  absl::StatusOr<VersionedRecord> Lookup(const std::string& name) const;
  // A record of the session for checking a call before it is queued: its
  // config and agent kind, which never change (SessionStore::Peek; no store
  // round trip when this process holds the session), and NOT_FOUND unless
  // `principal` owns it. The worker then reads the current version with
  // Lookup.
  absl::StatusOr<VersionedRecord> LookupOwned(const std::string& name,
                                              const Principal& principal) const;
  // The budget rule's inputs for a plan on `record` in `call`.
  BudgetInputs PlanBudgetInputs(const SessionRecord& record, const PlanInput& input,
                                const CallContext& call) const;
  // The iteration cap in force (0: none), as PlanStatistics reports it.
  int64_t PlanIterations(const SessionRecord& record, const PlanInput& input) const;
  // What the search is given for a cap in force.
  static int64_t SearchIterations(int64_t iteration_cap);
  // When a call that needs `work` of worker time must start at the latest.
  absl::Time LatestStart(const CallContext& call, absl::Duration work) const;
  void PublishSessionCount();
  void EvictorLoop();
  // Deletes a stored session and returns its memory reservation; the store's
  // error (NOT_FOUND) when it was not there.
  // `principal` (null: the server itself) must see the session.
  absl::Status RemoveStoredSession(const std::string& name, const Principal* principal);
  // Gives `bytes` of reserved session memory back and publishes the total.
  void ReleaseMemory(int64_t bytes);
  // OK, or the quota refusal (counted) when `principal` may not plan or
  // update now.
  absl::Status TakeQuota(PrincipalQuotas::Limit limit, const Principal& principal);

  const SessionLimits limits_;
  const std::shared_ptr<SessionStore> store_;
  const AgentFactory agent_factory_;
  ServerMetrics* const metrics_;

  std::mutex create_mutex_;
  // Sessions being built, counted against --max-sessions until stored.
  int pending_creates_ ABSL_GUARDED_BY(create_mutex_) = 0;
  // EstimatedAgentMemoryBytes of every stored and pending session, against
  // --session-memory-budget-mib.
  int64_t reserved_memory_bytes_ ABSL_GUARDED_BY(create_mutex_) = 0;

  // Times out Run streams whose client went quiet (run_stream_reactor.h).
  StreamWatchdog stream_watchdog_;
  // Sessions, streams and call rates per principal (SessionLimits::quotas).
  PrincipalQuotas quotas_;

  std::mutex evictor_mutex_;
  std::condition_variable evictor_wake_;
  bool stopping_ ABSL_GUARDED_BY(evictor_mutex_) = false;
  std::thread evictor_;

  // Last: destroyed first, finishing the queued calls while everything they
  // touch is still alive.
  std::unique_ptr<SessionScheduler> scheduler_;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_SESSION_MANAGER_H_
