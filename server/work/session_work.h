#ifndef RBPLAN_SERVER_WORK_SESSION_WORK_H_
#define RBPLAN_SERVER_WORK_SESSION_WORK_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "core/agent/planning_agent.h"
#include "core/util/clock.h"
#include "rbplan/v1/planning_service.pb.h"
#include "server/admission/session_limits.h"
#include "server/auth/principal.h"
#include "server/metrics/server_metrics.h"
#include "server/scheduling/plan_budget.h"
#include "server/scheduling/session_scheduler.h"
#include "server/store/session_store.h"
#include "wire/request_validation.h"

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

inline bool IsCancelled(const CallContext& call) {
  return call.cancelled != nullptr && call.cancelled->load(std::memory_order_relaxed);
}

inline absl::Status CancelledBeforeStart() {
  return absl::CancelledError("the call was cancelled before it reached a worker");
}

// The work on a session that runs on a worker (docs/ARCHITECTURE.md, The
// server's rooms): building its agent, a filter step, a plan, a belief dump.
// Each reads the session's current version from the store and writes back
// by compare-and-set; the SessionManager decides whether and when they run.
// Thread-safe; calls on one session are serialized by the scheduler.
class SessionWork {
 public:
  using AgentFactory =
      std::function<absl::StatusOr<std::unique_ptr<PlanningAgent>>(const AgentConfig&)>;

  // Everything must outlive this; `metrics` may be null.
  SessionWork(const SessionLimits& limits, SessionStore* store, AgentFactory agent_factory,
              SessionScheduler* scheduler, ServerMetrics* metrics, const Clock* clock);

  // Builds and stores the session `name`: RESOURCE_EXHAUSTED when the store
  // already holds --max-sessions (counted by the store, across replicas).
  absl::StatusOr<v1::Session> BuildSession(const std::string& name, const SessionSettings& settings,
                                           const CallContext& call, const std::string& owner);
  // Whether a create that failed with `status` stored the session all the
  // same: an UNAVAILABLE store may have applied the write and lost the
  // answer, so the session is read back (and counts as stored when it is
  // there and `owner`'s).
  bool StoredDespite(const absl::Status& status, const std::string& name,
                     const std::string& owner) const;
  // Applies the update, reading again when another replica wrote the
  // session since it was read (ABORTED from the store).
  absl::StatusOr<v1::UpdateBeliefResponse> ApplyUpdate(const std::string& name,
                                                       const UpdateInput& input);
  absl::StatusOr<v1::PlanResponse> RunPlan(const std::string& name, const PlanInput& input,
                                           const CallContext& call, absl::Duration queue_wait);
  absl::StatusOr<v1::Belief> DumpBelief(const std::string& name, const CallContext& call);

  // The budget rule's inputs for a plan on `record` in `call`.
  BudgetInputs PlanBudgetInputs(const SessionRecord& record, const PlanInput& input,
                                const CallContext& call) const;
  // The iteration cap in force (0: none), as PlanStatistics reports it.
  static int64_t PlanIterations(const SessionRecord& record, const PlanInput& input);
  // What the search is given for a cap in force.
  static int64_t SearchIterations(int64_t iteration_cap);

 private:
  absl::StatusOr<v1::UpdateBeliefResponse> TryApplyUpdate(const std::string& name,
                                                          const UpdateInput& input);

  const SessionLimits& limits_;
  SessionStore* const store_;
  const AgentFactory agent_factory_;
  SessionScheduler* const scheduler_;
  ServerMetrics* const metrics_;
  const Clock* const clock_;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_WORK_SESSION_WORK_H_
