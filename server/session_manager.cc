#include "server/session_manager.h"

#include <algorithm>
#include <cstring>
#include <utility>
#include <vector>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/quadrature/rule_cache.h"
#include "server/config_conversion.h"
#include "server/proto_time.h"
#include "server/result_conversion.h"
#include "server/session_name.h"

namespace rbplan::server {
namespace {

constexpr int kDefaultPageSize = 50;
constexpr int kMaxPageSize = 1000;

// A plan is admitted only if, by the estimate, it can still search for a
// quarter of its cost (and at least 1 ms) before its deadline: one squeezed
// to a handful of iterations is refused instead, so that the caller can retry
// elsewhere while its deadline still allows.
absl::Duration MinUsefulPlanTime(absl::Duration cost) {
  return std::min(cost, std::max(absl::Milliseconds(1), cost / 4));
}

// First guess of the worker time to build an agent (admission only needs the
// order of magnitude).
int ParticleCount(const AgentConfig& config) {
  return config.filter == FilterKind::kRbpf ? config.rbpf.num_particles
                                            : config.sirpf.num_particles;
}

absl::Duration EstimatedBuildCost(const AgentConfig& config) {
  return absl::Microseconds(100) + ParticleCount(config) * absl::Microseconds(2);
}

// "1.5" for 1.5 MiB: one decimal is what an operator reads.
std::string Mebibytes(int64_t bytes) {
  return absl::StrFormat("%.1f", static_cast<double>(bytes) / (1024.0 * 1024.0));
}

bool SameObservation(const std::vector<double>& a, const std::vector<double>& b) {
  // Bit for bit: a retry carries the same bytes; a changed value, even by
  // rounding, is a different observation.
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](double x, double y) {
           return std::memcmp(&x, &y, sizeof(double)) == 0;
         });
}

bool IsCancelled(const CallContext& call) {
  return call.cancelled != nullptr && call.cancelled->load(std::memory_order_relaxed);
}

absl::Status CancelledBeforeStart() {
  return absl::CancelledError("the call was cancelled before it reached a worker");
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

SessionManager::AgentFactory SessionManager::DefaultAgentFactory() {
  auto rules = std::make_shared<QuadratureRuleCache>();
  return [rules](const AgentConfig& config) { return PlanningAgent::Create(config, rules); };
}

SessionManager::SessionManager(SessionLimits limits, std::shared_ptr<SessionStore> store,
                               AgentFactory agent_factory, ServerMetrics* metrics)
    : limits_(std::move(limits)),
      store_(std::move(store)),
      agent_factory_(std::move(agent_factory)),
      metrics_(metrics),
      quotas_(limits_.quotas),
      scheduler_(std::make_unique<SessionScheduler>(limits_.workers, limits_.worker_idle_spin,
                                                    limits_.worker_nice, metrics,
                                                    limits_.max_queued_calls,
                                                    limits_.max_queued_calls_per_caller)) {
  // Sessions a store already holds count against the memory budget too,
  // and start their idle TTL now (a restart does not expire them at once).
  // A store that cannot be read now counts what it gave.
  int64_t reserved = 0;
  std::string after;
  for (absl::StatusOr<SessionPage> page = store_->List(kMaxPageSize, after);
       page.ok() && !page->records.empty(); page = store_->List(kMaxPageSize, after)) {
    for (const std::shared_ptr<const SessionRecord>& record : page->records) {
      reserved += EstimatedAgentMemoryBytes(record->settings.agent);
      quotas_.Reserve(PrincipalQuotas::Limit::kSessions, record->owner, /*enforce=*/false)
          .IgnoreError();
      scheduler_->Touch(record->resource.name());
    }
    if (!page->more) break;
    after = page->records.back()->resource.name();
  }
  {
    std::lock_guard lock(create_mutex_);
    reserved_memory_bytes_ = reserved;
  }
  if (metrics_ != nullptr) {
    metrics_->SetSessionMemoryBudget(limits_.session_memory_budget_bytes);
    metrics_->SetSessionsLimit(limits_.max_sessions);
    metrics_->SetReservedSessionMemory(reserved);
  }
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
  if (call.deadline == absl::InfiniteFuture()) return absl::Now() + limits_.max_queue_wait;
  return call.deadline - limits_.deadline_margin - work;
}

// The budget rule (docs/API.md): a plan that names no budget takes the
// session's default — unless it names an iteration cap, which then bounds it
// alone (within --max-budget), so that a capped plan is repeatable.
BudgetInputs SessionManager::PlanBudgetInputs(const SessionRecord& record, const PlanInput& input,
                                              const CallContext& call) const {
  const bool capped_by_request = input.max_iterations.value_or(0) > 0;
  return BudgetInputs{input.budget,
                      capped_by_request ? limits_.max_budget : record.settings.default_budget,
                      limits_.max_budget, call.deadline, limits_.deadline_margin};
}

int64_t SessionManager::PlanIterations(const SessionRecord& record, const PlanInput& input) const {
  return input.max_iterations.value_or(record.settings.iteration_cap);
}

int64_t SessionManager::SearchIterations(int64_t iteration_cap) {
  // No cap: the budget stops the search; the largest cap a caller may ask
  // for still bounds it.
  return iteration_cap > 0 ? iteration_cap : PlannerOptions::kMaxIterations;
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
  if (request.page_size() < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("page_size: must be >= 0, got ", request.page_size()));
  }
  // AIP-158: 0 means the default, and a size over the maximum is coerced.
  const int page_size =
      request.page_size() == 0 ? kDefaultPageSize : std::min(request.page_size(), kMaxPageSize);
  std::string after;
  if (!request.page_token().empty()) {
    if (!absl::WebSafeBase64Unescape(request.page_token(), &after) ||
        !ParseSessionName(after, "page_token").ok()) {
      return absl::InvalidArgumentError(
          "page_token: not a next_page_token returned by ListSessions");
    }
  }
  // The caller's own sessions only (an admin's: all), read page by page from
  // the store until this page is full or the store ends; the token names
  // the last session listed, never one the caller may not see.
  v1::ListSessionsResponse response;
  bool more = true;
  while (more && response.sessions_size() < page_size) {
    const absl::StatusOr<SessionPage> page = store_->List(page_size, after);
    if (!page.ok()) return page.status();
    more = page->more;
    for (const std::shared_ptr<const SessionRecord>& record : page->records) {
      after = record->resource.name();
      if (!principal.Sees(record->owner)) continue;
      if (response.sessions_size() == page_size) {
        more = true;
        break;
      }
      *response.add_sessions() = record->resource;
    }
    if (page->records.empty()) break;
  }
  if (more && response.sessions_size() > 0) {
    response.set_next_page_token(
        absl::WebSafeBase64Escape(response.sessions(response.sessions_size() - 1).name()));
  }
  return response;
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
  if (!found.ok()) return found.status();
  if (principal != nullptr && !principal->Sees(found->record->owner)) {
    return SessionNotFound(name);
  }
  // Of two concurrent deletes only one succeeds, and only it releases.
  if (absl::Status status = store_->Delete(name); !status.ok()) return status;
  ReleaseMemory(EstimatedAgentMemoryBytes(found->record->settings.agent));
  quotas_.Release(PrincipalQuotas::Limit::kSessions, found->record->owner);
  return absl::OkStatus();
}

absl::Status SessionManager::TakeQuota(PrincipalQuotas::Limit limit, const Principal& principal) {
  absl::Status status = limit == PrincipalQuotas::Limit::kPlans ? quotas_.TakePlan(principal)
                                                                : quotas_.TakeUpdate(principal);
  if (!status.ok() && metrics_ != nullptr) {
    metrics_->CountQuotaRefusal(PrincipalQuotas::LimitName(limit));
  }
  return status;
}

void SessionManager::ReleaseMemory(int64_t bytes) {
  int64_t reserved;
  {
    std::lock_guard lock(create_mutex_);
    reserved_memory_bytes_ -= bytes;
    reserved = reserved_memory_bytes_;
  }
  if (metrics_ != nullptr) metrics_->SetReservedSessionMemory(reserved);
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
  const int64_t memory = EstimatedAgentMemoryBytes(settings->agent);
  {
    std::lock_guard lock(create_mutex_);
    // Read under the lock, so that two creates cannot both take the last
    // place.
    const absl::StatusOr<int64_t> stored_sessions = store_->Count();
    if (!stored_sessions.ok()) return reply(stored_sessions.status());
    if (*stored_sessions + pending_creates_ >= limits_.max_sessions) {
      return reply(absl::ResourceExhaustedError(
          absl::StrCat("the server holds its maximum of ", limits_.max_sessions,
                       " sessions (--max-sessions); delete sessions or wait for idle ones to "
                       "expire (--session-idle-ttl)")));
    }
    if (reserved_memory_bytes_ + memory > limits_.session_memory_budget_bytes) {
      return reply(absl::ResourceExhaustedError(absl::StrCat(
          "session_config: a session of ", ParticleCount(settings->agent), " ",
          FilterKindName(settings->agent.filter), " particles needs about ", Mebibytes(memory),
          " MiB, and ", Mebibytes(reserved_memory_bytes_), " of the server's ",
          Mebibytes(limits_.session_memory_budget_bytes),
          " MiB session memory budget are reserved (--session-memory-budget-mib); delete "
          "sessions, use fewer particles or wait for idle ones to expire")));
    }
    ++pending_creates_;
    reserved_memory_bytes_ += memory;
    if (metrics_ != nullptr) metrics_->SetReservedSessionMemory(reserved_memory_bytes_);
  }
  if (absl::Status quota = quotas_.Reserve(PrincipalQuotas::Limit::kSessions,
                                           call.principal.name);
      !quota.ok()) {
    if (metrics_ != nullptr) metrics_->CountQuotaRefusal("sessions");
    {
      std::lock_guard lock(create_mutex_);
      --pending_creates_;
    }
    ReleaseMemory(memory);
    return reply(quota);
  }
  // The count comes off once the session is stored (or not); the memory and
  // the principal's share only if it was not.
  auto release_reservation = [this, memory, owner = call.principal.name](bool stored) {
    {
      std::lock_guard lock(create_mutex_);
      --pending_creates_;
    }
    if (!stored) {
      ReleaseMemory(memory);
      quotas_.Release(PrincipalQuotas::Limit::kSessions, owner);
    }
  };
  const absl::Duration cost = EstimatedBuildCost(settings->agent);
  scheduler_->Schedule(
      call.caller, name, cost, LatestStart(call, cost),
      [this, name, settings = *std::move(settings), reply, release_reservation,
       call](absl::Duration) {
        absl::StatusOr<v1::Session> created = BuildSession(name, settings, call);
        release_reservation(created.ok());
        if (created.ok()) PublishSessionCount();
        return AnswerLater(reply, std::move(created));
      },
      [reply, release_reservation](absl::Status status) {
        release_reservation(false);
        reply(status);
      });
}

absl::StatusOr<v1::Session> SessionManager::BuildSession(const std::string& name,
                                                         const SessionSettings& settings,
                                                         const CallContext& call) {
  if (IsCancelled(call)) return CancelledBeforeStart();
  absl::StatusOr<std::unique_ptr<PlanningAgent>> agent = agent_factory_(settings.agent);
  if (!agent.ok()) return agent.status();
  auto record = std::make_shared<SessionRecord>();
  record->resource.set_name(name);
  *record->resource.mutable_config() = SessionSettingsToProto(settings);
  FillSessionFromAgent(**agent, &record->resource);
  const absl::Time now = absl::Now();
  TimeToProto(now, record->resource.mutable_create_time());
  TimeToProto(now, record->resource.mutable_update_time());
  record->settings = settings;
  record->agent = std::move(*agent);
  record->owner = call.principal.name;
  // Stored before the caller releases its reservation, so that the session
  // is counted against --max-sessions all along.
  if (absl::Status stored = store_->Create(record); !stored.ok()) return stored;
  return record->resource;
}

// ---- belief updates ---------------------------------------------------------

absl::StatusOr<v1::UpdateBeliefResponse> SessionManager::ApplyUpdate(const std::string& name,
                                                                     const UpdateInput& input) {
  // A store shared by replicas: another one wrote the session between our
  // read and our write (ABORTED). Read again and decide again — most often
  // it applied this very update (a client's retry through another replica),
  // which is then answered as a replay; a write that keeps losing is ABORTED
  // for the client to retry.
  constexpr int kAttempts = 3;
  absl::StatusOr<v1::UpdateBeliefResponse> applied = TryApplyUpdate(name, input);
  for (int attempt = 1; attempt < kAttempts && absl::IsAborted(applied.status()); ++attempt) {
    applied = TryApplyUpdate(name, input);
  }
  return applied;
}

absl::StatusOr<v1::UpdateBeliefResponse> SessionManager::TryApplyUpdate(
    const std::string& name, const UpdateInput& input) {
  absl::StatusOr<VersionedRecord> found = Lookup(name);
  if (!found.ok()) return found.status();
  const SessionRecord& record = *found->record;
  const int64_t step = record.agent->step();
  const int64_t expected = input.expected_step.value_or(step);
  if (expected != step) {
    // The retry of the update that made this step: answer it again, apply
    // nothing.
    if (expected == step - 1 && record.last_update.has_value() &&
        record.last_update->expected_step == expected &&
        record.last_update->action == input.action &&
        SameObservation(record.last_update->observation, input.observation)) {
      v1::UpdateBeliefResponse replay = record.last_update->response;
      replay.set_replayed(true);
      return replay;
    }
    if (expected == step - 1) {
      return absl::FailedPreconditionError(absl::StrCat(
          "expected_step: step ", expected,
          " was already applied with a different action or observation; the session is at "
          "step ",
          step, " (send expected_step ", step, " for the next update)"));
    }
    return absl::FailedPreconditionError(
        absl::StrCat("expected_step: ", expected, " does not match the session, which is at step ",
                     step, " (", expected > step ? "ahead of it" : "behind it", ")"));
  }

  // Copy on write: the step runs on a clone, so that a failed step leaves
  // the stored belief exactly as it was and readers of the old record are
  // undisturbed.
  std::unique_ptr<PlanningAgent> next = record.agent->Clone();
  const absl::Time start = absl::Now();
  absl::StatusOr<FilterStepReport> report = next->UpdateBelief(input.action, input.observation);
  const absl::Duration took = absl::Now() - start;
  if (metrics_ != nullptr) metrics_->ObserveFilterUpdate(took);
  scheduler_->RecordUpdate(name, took);
  if (!report.ok()) return report.status();

  const BeliefSummary summary = next->Summary();
  v1::UpdateBeliefResponse response = UpdateBeliefResponseFromReport(*report, summary);
  if (metrics_ != nullptr && response.ess_collapsed()) metrics_->CountEssCollapse();
  auto updated = std::make_shared<SessionRecord>(record);
  updated->resource.set_step(next->step());
  *updated->resource.mutable_belief() = response.belief();
  TimeToProto(absl::Now(), updated->resource.mutable_update_time());
  updated->last_update = AppliedUpdate{expected, input.action, input.observation, response};
  updated->agent = std::move(next);
  // ABORTED if another writer got there first (a store shared by replicas).
  absl::StatusOr<int64_t> version = store_->Put(std::move(updated), found->version);
  if (!version.ok()) return version.status();
  return response;
}

void SessionManager::UpdateBelief(const v1::UpdateBeliefRequest& request, const CallContext& call,
                                  Reply<v1::UpdateBeliefResponse> reply) {
  absl::StatusOr<std::string> name = ParseSessionName(request.name(), "name");
  if (!name.ok()) return reply(name.status());
  absl::StatusOr<UpdateInput> input = ReadUpdateInput(
      request.has_action() ? std::optional<int32_t>(request.action()) : std::nullopt,
      request.observation(),
      request.has_expected_step() ? std::optional<int64_t>(request.expected_step()) : std::nullopt,
      /*expected_step_required=*/true, "");
  if (!input.ok()) return reply(input.status());
  absl::StatusOr<VersionedRecord> found = LookupOwned(*name, call.principal);
  if (!found.ok()) return reply(found.status());
  if (absl::Status status = CheckUpdateAgainstAgent(*input, *found->record->agent, "");
      !status.ok()) {
    return reply(status);
  }
  if (absl::Status quota = TakeQuota(PrincipalQuotas::Limit::kUpdates, call.principal);
      !quota.ok()) {
    return reply(quota);
  }
  const absl::Duration cost = scheduler_->UpdateCost(*name);
  scheduler_->Schedule(
      call.caller, *name, cost, LatestStart(call, cost),
      [this, name = *name, input = *std::move(input), call, reply](absl::Duration) {
        if (IsCancelled(call)) {
          return AnswerLater<v1::UpdateBeliefResponse>(reply, CancelledBeforeStart());
        }
        return AnswerLater(reply, ApplyUpdate(name, input));
      },
      RefuseWith(reply));
}

// ---- plans ----------------------------------------------------------------

absl::StatusOr<v1::PlanResponse> SessionManager::RunPlan(const std::string& name,
                                                         const PlanInput& input,
                                                         const CallContext& call,
                                                         absl::Duration queue_wait) {
  if (IsCancelled(call)) return CancelledBeforeStart();
  absl::StatusOr<VersionedRecord> found = Lookup(name);
  if (!found.ok()) return found.status();
  const SessionRecord& record = *found->record;
  // The budget rule, evaluated now that the plan starts: queueing came off it.
  absl::StatusOr<absl::Duration> budget =
      EffectiveBudget(PlanBudgetInputs(record, input, call), absl::Now());
  if (!budget.ok()) return budget.status();
  const int64_t max_iterations = PlanIterations(record, input);

  PlannerBudget planner_budget;
  planner_budget.max_iterations = SearchIterations(max_iterations);
  planner_budget.time_budget_nanos = absl::ToInt64Nanoseconds(*budget);
  planner_budget.cancelled = call.cancelled.get();
  absl::StatusOr<PlanResult> result = record.agent->Plan(planner_budget, input.tree_depth);
  if (!result.ok()) return result.status();
  const absl::Duration took = absl::Nanoseconds(result->elapsed_nanos);
  if (metrics_ != nullptr) metrics_->ObservePlan(took, result->iterations);
  scheduler_->RecordIterationTime(result->iterations, took);
  if (result->stop_reason == PlanStopReason::kIterations) {
    scheduler_->RecordCappedPlan(name, planner_budget.max_iterations, took);
  }
  return PlanResponseFromResult(*result, *record.agent,
                                {record.agent->step(), *budget, max_iterations, queue_wait});
}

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
  if (absl::Status quota = TakeQuota(PrincipalQuotas::Limit::kPlans, call.principal);
      !quota.ok()) {
    return reply(quota);
  }
  // The budget the plan would get if it started now bounds its worker time;
  // what the session's earlier plans took may bound it better.
  absl::StatusOr<absl::Duration> budget =
      EffectiveBudget(PlanBudgetInputs(*found->record, input, call), absl::Now());
  if (!budget.ok()) return reply(budget.status());
  const absl::Duration cost =
      scheduler_->PlanCost(name, *budget, SearchIterations(PlanIterations(*found->record, input)));
  scheduler_->Schedule(
      call.caller, name, cost, LatestStart(call, MinUsefulPlanTime(cost)),
      [this, name, input, call, reply](absl::Duration waited) {
        return AnswerLater(reply, RunPlan(name, input, call, waited));
      },
      RefuseWith(reply));
}

void SessionManager::UpdateAndPlan(const std::string& name, const UpdateInput& update,
                                   const PlanInput& plan, const CallContext& call,
                                   Reply<v1::RunResponse> reply) {
  absl::StatusOr<VersionedRecord> found = LookupOwned(name, call.principal);
  if (!found.ok()) return reply(found.status());
  if (absl::Status status = CheckUpdateAgainstAgent(update, *found->record->agent, "step.");
      !status.ok()) {
    return reply(status);
  }
  for (PrincipalQuotas::Limit limit :
       {PrincipalQuotas::Limit::kUpdates, PrincipalQuotas::Limit::kPlans}) {
    if (absl::Status quota = TakeQuota(limit, call.principal); !quota.ok()) return reply(quota);
  }
  const absl::Duration update_cost = scheduler_->UpdateCost(name);
  const BudgetInputs budget_inputs = PlanBudgetInputs(*found->record, plan, call);
  const absl::Time plan_start = absl::Now() + update_cost;
  absl::StatusOr<absl::Duration> plan_budget = EffectiveBudget(budget_inputs, plan_start);
  if (!plan_budget.ok()) return reply(plan_budget.status());
  const absl::Duration plan_cost =
      scheduler_->PlanCost(name, *plan_budget,
                           SearchIterations(PlanIterations(*found->record, plan)));
  scheduler_->Schedule(
      call.caller, name, update_cost + plan_cost, LatestStart(call, update_cost + MinUsefulPlanTime(plan_cost)),
      [this, name, update, plan, call, reply](absl::Duration waited) {
        return AnswerLater(reply, [&]() -> absl::StatusOr<v1::RunResponse> {
          if (IsCancelled(call)) return CancelledBeforeStart();
          absl::StatusOr<v1::UpdateBeliefResponse> updated = ApplyUpdate(name, update);
          if (!updated.ok()) return updated.status();
          absl::StatusOr<v1::PlanResponse> planned = RunPlan(name, plan, call, waited);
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
        return AnswerLater(reply, [&]() -> absl::StatusOr<v1::Belief> {
          if (IsCancelled(call)) return CancelledBeforeStart();
          absl::StatusOr<VersionedRecord> found = Lookup(name);
          if (!found.ok()) return found.status();
          return BeliefToProto(name, *found->record->agent);
        }());
      },
      RefuseWith(reply));
}

// ---- Run streams ------------------------------------------------------------

absl::Status SessionManager::AttachStream(const std::string& name, const Principal& principal) {
  if (absl::StatusOr<VersionedRecord> found = LookupOwned(name, principal); !found.ok()) {
    return found.status();
  }
  if (absl::Status quota = quotas_.Reserve(PrincipalQuotas::Limit::kStreams, principal.name);
      !quota.ok()) {
    if (metrics_ != nullptr) metrics_->CountQuotaRefusal("streams");
    return quota;
  }
  absl::Status attached = scheduler_->AttachStream(name);
  if (!attached.ok()) quotas_.Release(PrincipalQuotas::Limit::kStreams, principal.name);
  return attached;
}

void SessionManager::DetachStream(const std::string& name, bool delete_session,
                                  const Principal& principal) {
  scheduler_->DetachStream(name);
  quotas_.Release(PrincipalQuotas::Limit::kStreams, principal.name);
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
    EvictIdleSessions(absl::Now());
    lock.lock();
  }
}

}  // namespace rbplan::server
