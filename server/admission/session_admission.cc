#include "server/admission/session_admission.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "server/store/session_store_errors.h"

namespace rbplan::server {
namespace {

// "1.5" for 1.5 MiB: one decimal is what an operator reads.
std::string Mebibytes(int64_t bytes) {
  return absl::StrFormat("%.1f", static_cast<double>(bytes) / (1024.0 * 1024.0));
}

}  // namespace

SessionAdmission::SessionAdmission(const SessionLimits& limits, const SessionStore* store,
                                   ServerMetrics* metrics, const Clock* clock)
    : limits_(limits), store_(store), metrics_(metrics), clock_(clock), quotas_(limits.quotas) {
  if (metrics_ != nullptr) {
    metrics_->SetSessionMemoryBudget(limits_.session_memory_budget_bytes);
    metrics_->SetSessionsLimit(limits_.max_sessions);
    metrics_->SetReservedSessionMemory(0);
  }
}

void SessionAdmission::CreateReservation::Finish(bool stored) {
  if (finished_.exchange(true)) return;
  --admission_->pending_creates_;
  if (!stored) {
    admission_->ReleaseMemory(memory_);
    admission_->quotas_.Release(PrincipalQuotas::Limit::kSessions, owner_);
  }
}

absl::StatusOr<std::shared_ptr<SessionAdmission::CreateReservation>>
SessionAdmission::ReserveCreate(const AgentConfig& agent, const std::string& owner) {
  // The early check, outside any lock: the store's count (a round trip to a
  // shared store) and this process's creates under way. The store's atomic
  // create decides in the end (CreateWithin).
  const absl::StatusOr<int64_t> stored_sessions = store_->Count();
  if (!stored_sessions.ok()) return stored_sessions.status();
  if (*stored_sessions + pending_creates_.fetch_add(1) >= limits_.max_sessions) {
    --pending_creates_;
    return SessionLimitReached(limits_.max_sessions);
  }
  AgentMemoryEstimate memory = EstimateAgentMemory(agent);
  {
    std::lock_guard lock(memory_mutex_);
    const int64_t needed = reserved_memory_.AddedBy(memory);
    if (reserved_memory_.bytes() + needed > limits_.session_memory_budget_bytes) {
      --pending_creates_;
      return absl::ResourceExhaustedError(absl::StrCat(
          "session_config: a session of ", agent.num_particles(), " ", FilterKindName(agent.filter),
          " particles needs about ", Mebibytes(needed), " MiB, and ",
          Mebibytes(reserved_memory_.bytes()), " of the server's ",
          Mebibytes(limits_.session_memory_budget_bytes),
          " MiB session memory budget are reserved (--session-memory-budget-mib); delete "
          "sessions, use fewer particles or wait for idle ones to expire"));
    }
    reserved_memory_.Add(memory);
    if (metrics_ != nullptr) metrics_->SetReservedSessionMemory(reserved_memory_.bytes());
  }
  if (absl::Status quota = quotas_.Reserve(PrincipalQuotas::Limit::kSessions, owner); !quota.ok()) {
    --pending_creates_;
    ReleaseMemory(memory);
    return Counted(std::move(quota), PrincipalQuotas::Limit::kSessions);
  }
  return std::shared_ptr<CreateReservation>(new CreateReservation(this, std::move(memory), owner));
}

void SessionAdmission::CountStored(const AgentConfig& agent, const std::string& owner) {
  const AgentMemoryEstimate memory = EstimateAgentMemory(agent);
  int64_t reserved;
  {
    std::lock_guard lock(memory_mutex_);
    reserved_memory_.Add(memory);
    reserved = reserved_memory_.bytes();
  }
  if (metrics_ != nullptr) metrics_->SetReservedSessionMemory(reserved);
  quotas_.Reserve(PrincipalQuotas::Limit::kSessions, owner, /*enforce=*/false).IgnoreError();
}

void SessionAdmission::ReleaseStored(const AgentConfig& agent, const std::string& owner) {
  ReleaseMemory(EstimateAgentMemory(agent));
  quotas_.Release(PrincipalQuotas::Limit::kSessions, owner);
}

void SessionAdmission::ReleaseMemory(const AgentMemoryEstimate& memory) {
  int64_t reserved;
  {
    std::lock_guard lock(memory_mutex_);
    reserved_memory_.Remove(memory);
    reserved = reserved_memory_.bytes();
  }
  if (metrics_ != nullptr) metrics_->SetReservedSessionMemory(reserved);
}

absl::Status SessionAdmission::Counted(absl::Status status, PrincipalQuotas::Limit limit) {
  if (!status.ok() && metrics_ != nullptr) {
    metrics_->CountQuotaRefusal(PrincipalQuotas::LimitName(limit));
  }
  return status;
}

absl::Status SessionAdmission::TakePlan(const Principal& principal) {
  return Counted(quotas_.TakePlan(principal, clock_->Now()), PrincipalQuotas::Limit::kPlans);
}

absl::Status SessionAdmission::TakeUpdate(const Principal& principal) {
  return Counted(quotas_.TakeUpdate(principal, clock_->Now()), PrincipalQuotas::Limit::kUpdates);
}

absl::Status SessionAdmission::ReserveStream(const Principal& principal) {
  return Counted(quotas_.Reserve(PrincipalQuotas::Limit::kStreams, principal.name),
                 PrincipalQuotas::Limit::kStreams);
}

void SessionAdmission::ReleaseStream(const Principal& principal) {
  quotas_.Release(PrincipalQuotas::Limit::kStreams, principal.name);
}

}  // namespace rbplan::server
