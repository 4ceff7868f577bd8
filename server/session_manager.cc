#include "server/session_manager.h"

#include <algorithm>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/quadrature/rule_cache.h"
#include "server/store/session_listing.h"
#include "wire/config_conversion.h"
#include "wire/session_name.h"

namespace rbplan::server {
namespace {

// A plan is admitted only if, by the estimate, it can still search for a
// quarter of its cost (and at least 1 ms) before its deadline: one squeezed
// to a handful of iterations is refused instead, so that the caller can retry
// elsewhere while its deadline still allows.
absl::Duration MinUsefulPlanTime(absl::Duration cost) {
  return std::min(cost, std::max(absl::Milliseconds(1), cost / 4));
}

template <typename T>
std::function<void(absl::Status)> RefuseWith(Reply<T> reply) {
  return [reply = std::move(reply)](absl::Status status) { reply(std::move(status)); };
}

// Sends `answer` when the scheduler calls it, after the call has released its
// worker and its admission (SessionScheduler::SendAnswer).
template <typename T>
SessionScheduler::SendAnswer AnswerLater(Reply<T> reply, absl::StatusOr<T> answer) {
  return [reply = std::move(reply), answer = std::move(answer)]() mutable {
    reply(std::move(answer));
  };
}

}  // namespace

SessionManager::AgentFactory SessionManager::DefaultAgentFactory(AgentCaches caches) {
  return [caches = std::move(caches)](const AgentConfig& config) {
    return PlanningAgent::Create(config, caches);
  };
}

SessionManager::AgentFactory SessionManager::DefaultAgentFactory() {
  return DefaultAgentFactory(AgentCaches::Fresh());
}

SessionManager::SessionManager(SessionLimits limits, std::shared_ptr<SessionStore> store,
                               AgentFactory agent_factory, ServerMetrics* metrics,
                               const Clock* clock)
    : limits_(std::move(limits)),
      store_(std::move(store)),
      metrics_(metrics),
      clock_(clock),
      admission_(limits_, store_.get(), metrics, clock),
      stream_watchdog_(absl::Milliseconds(100), clock),
      scheduler_(std::make_unique<SessionScheduler>(
          limits_.workers, limits_.worker_idle_spin, limits_.worker_nice, metrics,
          limits_.max_queued_calls, limits_.max_queued_calls_per_caller, clock)) {
  work_ = std::make_unique<SessionWork>(limits_, store_.get(), std::move(agent_factory),
                                        scheduler_.get(), metrics, clock);
  // Sessions a store already holds count against the memory budget too,
  // and start their idle TTL now (a restart does not expire them at once).
  // A store that cannot be read now counts what it gave.
  // Read as a listing, beliefs not decoded: a replica starts in a store
  // read, not in rebuilding every agent (each decoded at its first use).
  ForEachStoredSession(*store_, [this](const ListedSession& listed) {
    admission_.CountStored(listed.settings.agent, listed.owner);
    scheduler_->Touch(listed.resource.name());
  });
  if (limits_.session_idle_ttl > absl::ZeroDuration() && !store_->ExpiresIdleSessions()) {
    evictor_ = std::thread([this] { EvictorLoop(); });
  }
  PublishSessionCount();
}

SessionManager::~SessionManager() {
  {
    std::lock_guard lock(evictor_mutex_);
    stopping_ = true;
  }
  evictor_wake_.notify_all();
  if (evictor_.joinable()) evictor_.join();
  // Finishes the queued calls now, while the store and the factory they use
  // are alive.
  scheduler_.reset();
}

// ---- helpers --------------------------------------------------------------

absl::StatusOr<VersionedRecord> SessionManager::Lookup(const std::string& name) const {
  return store_->Get(name);
}

absl::StatusOr<VersionedRecord> SessionManager::LookupOwned(const std::string& name,
                                                            const Principal& principal) const {
  absl::StatusOr<VersionedRecord> found = store_->Peek(name);
  if (!found.ok()) return found.status();
  // Another principal's session answers as a missing one: no leak of its
  // existence (its owner never changes, so the held version tells).
  if (!principal.Owns(found->record->owner)) return SessionNotFound(name);
  return found;
}

void SessionManager::PublishSessionCount() {
  if (metrics_ == nullptr) return;
  if (absl::StatusOr<int64_t> count = store_->Count(); count.ok()) metrics_->SetSessions(*count);
}

absl::Time SessionManager::LatestStart(const CallContext& call, absl::Duration work) const {
  // A call without a deadline may queue for --max-queue-wait: a flood of
  // them would otherwise hold every later caller back for as long as it
  // pleased (issue 12).
  if (call.deadline == absl::InfiniteFuture()) return clock_->Now() + limits_.max_queue_wait;
  return call.deadline - limits_.deadline_margin - work;
}

// ---- reads ----------------------------------------------------------------

absl::StatusOr<v1::Session> SessionManager::GetSession(const v1::GetSessionRequest& request,
                                                       const Principal& principal) {
  absl::StatusOr<std::string> name = ParseSessionName(request.name(), "name");
  if (!name.ok()) return name.status();
  absl::StatusOr<VersionedRecord> found = Lookup(*name);
  if (!found.ok()) return found.status();
  if (!principal.Sees(found->record->owner)) return SessionNotFound(*name);
  scheduler_->Touch(*name);
  return found->record->resource;
}

absl::StatusOr<v1::Session> SessionManager::SessionResource(const std::string& name) {
  absl::StatusOr<VersionedRecord> found = Lookup(name);
  if (!found.ok()) return found.status();
  scheduler_->Touch(name);
  return found->record->resource;
}

absl::StatusOr<v1::ListSessionsResponse> SessionManager::ListSessions(
    const v1::ListSessionsRequest& request, const Principal& principal) {
  return ListVisibleSessions(*store_, request,
                             [&](const std::string& owner) { return principal.Sees(owner); });
}

absl::Status SessionManager::DeleteSession(const v1::DeleteSessionRequest& request,
                                           const Principal& principal) {
  absl::StatusOr<std::string> name = ParseSessionName(request.name(), "name");
  if (!name.ok()) return name.status();
  if (absl::Status status = RemoveStoredSession(*name, &principal); !status.ok()) return status;
  scheduler_->Forget(*name);
  PublishSessionCount();
  return absl::OkStatus();
}

absl::Status SessionManager::RemoveStoredSession(const std::string& name,
                                                 const Principal* principal) {
  absl::StatusOr<VersionedRecord> found = Lookup(name);
  // A stored value that cannot be decoded has no owner to check and no
  // memory reserved here: the server, an admin or (authentication off)
  // anyone may still delete it, so that it can be cleaned up.
  if (absl::IsDataLoss(found.status()) &&
      (principal == nullptr || principal->admin || principal->anonymous())) {
    return store_->Delete(name);
  }
  if (!found.ok()) return found.status();
  if (principal != nullptr && !principal->Sees(found->record->owner)) {
    return SessionNotFound(name);
  }
  // Of two concurrent deletes only one succeeds, and only it releases.
  if (absl::Status status = store_->Delete(name); !status.ok()) return status;
  admission_.ReleaseStored(found->record->settings.agent, found->record->owner);
  return absl::OkStatus();
}

// ---- create ---------------------------------------------------------------

void SessionManager::CreateSession(const v1::CreateSessionRequest& request, const CallContext& call,
                                   Reply<v1::Session> reply) {
  absl::StatusOr<SessionSettings> settings =
      SessionSettingsFromProto(request.session_config(), limits_, NewRandomSeed());
  if (!settings.ok()) return reply(settings.status());
  std::string name;
  if (request.session_id().empty()) {
    name = SessionName(NewSessionId());
  } else {
    if (absl::Status status = ValidateSessionId(request.session_id(), "session_id"); !status.ok()) {
      return reply(status);
    }
    name = SessionName(request.session_id());
    if (Lookup(name).ok()) {
      return reply(absl::AlreadyExistsError(
          absl::StrCat("session_id: session \"", name, "\" already exists")));
    }
  }
  absl::StatusOr<std::shared_ptr<SessionAdmission::CreateReservation>> reservation =
      admission_.ReserveCreate(settings->agent, call.principal.name);
  if (!reservation.ok()) return reply(reservation.status());
  const absl::Duration cost = EstimatedAgentBuildTime(settings->agent);
  scheduler_->Schedule(
      call.caller, name, cost, LatestStart(call, cost),
      [this, name, settings = *std::move(settings), reply, reservation = *reservation,
       call](absl::Duration) {
        absl::StatusOr<v1::Session> created =
            work_->BuildSession(name, settings, call, call.principal.name);
        // A create whose answer the store lost may have stored the session:
        // then it keeps its place, its memory and its owner's share.
        const bool stored =
            created.ok() || work_->StoredDespite(created.status(), name, call.principal.name);
        reservation->Finish(stored);
        if (stored) PublishSessionCount();
        return AnswerLater(reply, std::move(created));
      },
      [reply, reservation = *reservation](absl::Status status) {
        reservation->Finish(false);
        reply(status);
      });
}

// ---- belief updates ---------------------------------------------------------

void SessionManager::UpdateBelief(const v1::UpdateBeliefRequest& request, const CallContext& call,
                                  Reply<v1::UpdateBeliefResponse> reply) {
  absl::StatusOr<std::string> name = ParseSessionName(request.name(), "name");
  if (!name.ok()) return reply(name.status());
  absl::StatusOr<UpdateInput> input = ReadUpdateInput(
      request.has_action() ? std::optional<int32_t>(request.action()) : std::nullopt,
      request.observation(),
      request.has_landmark_observation() ? &request.landmark_observation() : nullptr,
      request.has_expected_step() ? std::optional<int64_t>(request.expected_step()) : std::nullopt,
      /*expected_step_required=*/true, "");
  if (!input.ok()) return reply(input.status());
  absl::StatusOr<VersionedRecord> found = LookupOwned(*name, call.principal);
  if (!found.ok()) return reply(found.status());
  if (absl::Status status = ResolveUpdateAgainstAgent(&*input, *found->record->agent, "");
      !status.ok()) {
    return reply(status);
  }
  if (absl::Status quota = admission_.TakeUpdate(call.principal); !quota.ok()) return reply(quota);
  const absl::Duration cost = scheduler_->UpdateCost(*name);
  scheduler_->Schedule(
      call.caller, *name, cost, LatestStart(call, cost),
      [this, name = *name, input = *std::move(input), call, reply](absl::Duration) {
        if (IsCancelled(call)) {
          return AnswerLater<v1::UpdateBeliefResponse>(reply, CancelledBeforeStart());
        }
        return AnswerLater(reply, work_->ApplyUpdate(name, input));
      },
      RefuseWith(reply));
}

// ---- plans ----------------------------------------------------------------

void SessionManager::Plan(const v1::PlanRequest& request, const CallContext& call,
                          Reply<v1::PlanResponse> reply) {
  absl::StatusOr<std::string> name = ParseSessionName(request.name(), "name");
  if (!name.ok()) return reply(name.status());
  absl::StatusOr<PlanInput> input = ReadPlanInput(
      request.has_budget() ? &request.budget() : nullptr,
      request.has_max_iterations() ? std::optional<int64_t>(request.max_iterations())
                                   : std::nullopt,
      request.has_tree_depth() ? std::optional<int32_t>(request.tree_depth()) : std::nullopt, "");
  if (!input.ok()) return reply(input.status());
  PlanSession(*name, *input, call, std::move(reply));
}

void SessionManager::PlanSession(const std::string& name, const PlanInput& input,
                                 const CallContext& call, Reply<v1::PlanResponse> reply) {
  absl::StatusOr<VersionedRecord> found = LookupOwned(name, call.principal);
  if (!found.ok()) return reply(found.status());
  if (absl::Status quota = admission_.TakePlan(call.principal); !quota.ok()) return reply(quota);
  // The budget the plan would get if it started now bounds its worker time;
  // what the session's earlier plans took may bound it better.
  absl::StatusOr<absl::Duration> budget =
      EffectiveBudget(work_->PlanBudgetInputs(*found->record, input, call), clock_->Now());
  if (!budget.ok()) return reply(budget.status());
  const absl::Duration cost = scheduler_->PlanCost(
      name, *budget,
      SessionWork::SearchIterations(SessionWork::PlanIterations(*found->record, input)));
  scheduler_->Schedule(
      call.caller, name, cost, LatestStart(call, MinUsefulPlanTime(cost)),
      [this, name, input, call, reply](absl::Duration waited) {
        return AnswerLater(reply, work_->RunPlan(name, input, call, waited));
      },
      RefuseWith(reply));
}

void SessionManager::UpdateAndPlan(const std::string& name, UpdateInput update,
                                   const PlanInput& plan, const CallContext& call,
                                   Reply<v1::RunResponse> reply) {
  absl::StatusOr<VersionedRecord> found = LookupOwned(name, call.principal);
  if (!found.ok()) return reply(found.status());
  if (absl::Status status = ResolveUpdateAgainstAgent(&update, *found->record->agent, "step.");
      !status.ok()) {
    return reply(status);
  }
  if (absl::Status quota = admission_.TakeUpdate(call.principal); !quota.ok()) return reply(quota);
  if (absl::Status quota = admission_.TakePlan(call.principal); !quota.ok()) return reply(quota);
  const absl::Duration update_cost = scheduler_->UpdateCost(name);
  const BudgetInputs budget_inputs = work_->PlanBudgetInputs(*found->record, plan, call);
  const absl::Time plan_start = clock_->Now() + update_cost;
  absl::StatusOr<absl::Duration> plan_budget = EffectiveBudget(budget_inputs, plan_start);
  if (!plan_budget.ok()) return reply(plan_budget.status());
  const absl::Duration plan_cost = scheduler_->PlanCost(
      name, *plan_budget,
      SessionWork::SearchIterations(SessionWork::PlanIterations(*found->record, plan)));
  scheduler_->Schedule(
      call.caller, name, update_cost + plan_cost,
      LatestStart(call, update_cost + MinUsefulPlanTime(plan_cost)),
      [this, name, update, plan, call, reply](absl::Duration waited) {
        return AnswerLater(reply, [&]() -> absl::StatusOr<v1::RunResponse> {
          if (IsCancelled(call)) return CancelledBeforeStart();
          absl::StatusOr<v1::UpdateBeliefResponse> updated = work_->ApplyUpdate(name, update);
          if (!updated.ok()) return updated.status();
          absl::StatusOr<v1::PlanResponse> planned = work_->RunPlan(name, plan, call, waited);
          if (!planned.ok()) return planned.status();
          v1::RunResponse response;
          *response.mutable_update() = *std::move(updated);
          *response.mutable_plan() = *std::move(planned);
          return response;
        }());
      },
      RefuseWith(reply));
}

// ---- belief dumps ---------------------------------------------------------

void SessionManager::GetBelief(const v1::GetBeliefRequest& request, const CallContext& call,
                               Reply<v1::Belief> reply) {
  absl::StatusOr<std::string> name = ParseBeliefName(request.name(), "name");
  if (!name.ok()) return reply(name.status());
  if (absl::StatusOr<VersionedRecord> found = LookupOwned(*name, call.principal); !found.ok()) {
    return reply(found.status());
  }
  // Copying the particles costs about what a filter step does.
  const absl::Duration cost = scheduler_->UpdateCost(*name);
  scheduler_->Schedule(
      call.caller, *name, cost, LatestStart(call, cost),
      [this, name = *name, call, reply](absl::Duration) {
        return AnswerLater(reply, work_->DumpBelief(name, call));
      },
      RefuseWith(reply));
}

// ---- Run streams ------------------------------------------------------------

absl::Status SessionManager::AttachStream(const std::string& name, const Principal& principal) {
  if (absl::StatusOr<VersionedRecord> found = LookupOwned(name, principal); !found.ok()) {
    return found.status();
  }
  if (absl::Status quota = admission_.ReserveStream(principal); !quota.ok()) return quota;
  absl::Status attached = scheduler_->AttachStream(name);
  if (!attached.ok()) admission_.ReleaseStream(principal);
  return attached;
}

void SessionManager::DetachStream(const std::string& name, bool delete_session,
                                  const Principal& principal) {
  scheduler_->DetachStream(name);
  admission_.ReleaseStream(principal);
  if (delete_session) {
    // NOT_FOUND (already deleted) is fine: the caller wanted it gone. The
    // stream was attached by the session's owner.
    if (RemoveStoredSession(name, nullptr).ok()) {
      scheduler_->Forget(name);
      PublishSessionCount();
    }
  }
}

// ---- eviction -------------------------------------------------------------

int SessionManager::EvictIdleSessions(absl::Time now) {
  if (limits_.session_idle_ttl <= absl::ZeroDuration()) return 0;
  const int evicted =
      scheduler_->EvictIdle(now - limits_.session_idle_ttl, [this](const std::string& name) {
        if (!RemoveStoredSession(name, nullptr).ok()) return false;
        if (metrics_ != nullptr) metrics_->CountEviction();
        return true;
      });
  if (evicted > 0) PublishSessionCount();
  return evicted;
}

void SessionManager::EvictorLoop() {
  const absl::Duration period =
      std::clamp(limits_.session_idle_ttl / 4, absl::Milliseconds(10), absl::Seconds(10));
  std::unique_lock lock(evictor_mutex_);
  while (!evictor_wake_.wait_for(lock, absl::ToChronoNanoseconds(period),
                                 [this] { return stopping_; })) {
    lock.unlock();
    EvictIdleSessions(clock_->Now());
    lock.lock();
  }
}

}  // namespace rbplan::server
