#include "server/work/session_work.h"

#include <algorithm>
#include <cstring>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/planners/planner_options.h"
#include "wire/config_conversion.h"
#include "wire/proto_time.h"
#include "wire/result_conversion.h"

namespace rbplan::server {
namespace {

bool SameObservation(const std::vector<double>& a, const std::vector<double>& b) {
  // Bit for bit: a retry carries the same bytes; a changed value, even by
  // rounding, is a different observation.
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](double x, double y) {
           return std::memcmp(&x, &y, sizeof(double)) == 0;
         });
}

}  // namespace

SessionWork::SessionWork(const SessionLimits& limits, SessionStore* store,
                         AgentFactory agent_factory, SessionScheduler* scheduler,
                         ServerMetrics* metrics, const Clock* clock)
    : limits_(limits),
      store_(store),
      agent_factory_(std::move(agent_factory)),
      scheduler_(scheduler),
      metrics_(metrics),
      clock_(clock) {}

// ---- create ---------------------------------------------------------------

absl::StatusOr<v1::Session> SessionWork::BuildSession(const std::string& name,
                                                      const SessionSettings& settings,
                                                      const CallContext& call,
                                                      const std::string& owner) {
  if (IsCancelled(call)) return CancelledBeforeStart();
  absl::StatusOr<std::unique_ptr<PlanningAgent>> agent = agent_factory_(settings.agent);
  if (!agent.ok()) return agent.status();
  auto record = std::make_shared<SessionRecord>();
  record->resource.set_name(name);
  *record->resource.mutable_config() = SessionSettingsToProto(settings, limits_.models);
  FillSessionFromAgent(**agent, &record->resource);
  const absl::Time now = clock_->Now();
  TimeToProto(now, record->resource.mutable_create_time());
  TimeToProto(now, record->resource.mutable_update_time());
  record->settings = settings;
  record->agent = std::move(*agent);
  record->owner = owner;
  // The store counts and writes in one step: every replica on it shares
  // --max-sessions.
  if (absl::Status stored = store_->CreateWithin(record, limits_.max_sessions); !stored.ok()) {
    return stored;
  }
  return record->resource;
}

bool SessionWork::StoredDespite(const absl::Status& status, const std::string& name,
                                const std::string& owner) const {
  if (!absl::IsUnavailable(status)) return false;
  const absl::StatusOr<VersionedRecord> found = store_->Get(name);
  return found.ok() && found->record->owner == owner;
}

// ---- belief updates ---------------------------------------------------------

absl::StatusOr<v1::UpdateBeliefResponse> SessionWork::ApplyUpdate(const std::string& name,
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

absl::StatusOr<v1::UpdateBeliefResponse> SessionWork::TryApplyUpdate(const std::string& name,
                                                                     const UpdateInput& input) {
  absl::StatusOr<VersionedRecord> found = store_->Get(name);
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
  const absl::Time start = clock_->Now();
  absl::StatusOr<FilterStepReport> report = next->UpdateBelief(input.action, input.observation);
  const absl::Duration took = clock_->Now() - start;
  if (metrics_ != nullptr) metrics_->ObserveFilterUpdate(took);
  scheduler_->RecordUpdate(name, took);
  if (!report.ok()) return report.status();

  const BeliefSummary summary = next->Summary();
  v1::UpdateBeliefResponse response = UpdateBeliefResponseFromReport(*report, summary);
  if (metrics_ != nullptr && response.ess_collapsed()) metrics_->CountEssCollapse();
  auto updated = std::make_shared<SessionRecord>(record);
  updated->resource.set_step(next->step());
  *updated->resource.mutable_belief() = response.belief();
  TimeToProto(clock_->Now(), updated->resource.mutable_update_time());
  updated->last_update = AppliedUpdate{expected, input.action, input.observation, response};
  updated->agent = std::move(next);
  // ABORTED if another writer got there first (a store shared by replicas).
  absl::StatusOr<int64_t> version = store_->Put(std::move(updated), found->version);
  if (!version.ok()) return version.status();
  return response;
}

// ---- plans ----------------------------------------------------------------

// The budget rule (docs/API.md): a plan that names no budget takes the
// session's default — unless it names an iteration cap, which then bounds it
// alone (within --max-budget), so that a capped plan is repeatable.
BudgetInputs SessionWork::PlanBudgetInputs(const SessionRecord& record, const PlanInput& input,
                                           const CallContext& call) const {
  const bool capped_by_request = input.max_iterations.value_or(0) > 0;
  return BudgetInputs{input.budget,
                      capped_by_request ? limits_.max_budget : record.settings.default_budget,
                      limits_.max_budget, call.deadline, limits_.deadline_margin};
}

int64_t SessionWork::PlanIterations(const SessionRecord& record, const PlanInput& input) {
  return input.max_iterations.value_or(record.settings.iteration_cap);
}

int64_t SessionWork::SearchIterations(int64_t iteration_cap) {
  // No cap: the budget stops the search; the largest cap a caller may ask
  // for still bounds it.
  return iteration_cap > 0 ? iteration_cap : PlannerOptions::kMaxIterations;
}

absl::StatusOr<v1::PlanResponse> SessionWork::RunPlan(const std::string& name,
                                                      const PlanInput& input,
                                                      const CallContext& call,
                                                      absl::Duration queue_wait) {
  if (IsCancelled(call)) return CancelledBeforeStart();
  absl::StatusOr<VersionedRecord> found = store_->Get(name);
  if (!found.ok()) return found.status();
  const SessionRecord& record = *found->record;
  // The budget rule, evaluated now that the plan starts: queueing came off it.
  absl::StatusOr<absl::Duration> budget =
      EffectiveBudget(PlanBudgetInputs(record, input, call), clock_->Now());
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

// ---- belief dumps ---------------------------------------------------------

absl::StatusOr<v1::Belief> SessionWork::DumpBelief(const std::string& name,
                                                   const CallContext& call) {
  if (IsCancelled(call)) return CancelledBeforeStart();
  absl::StatusOr<VersionedRecord> found = store_->Get(name);
  if (!found.ok()) return found.status();
  return BeliefToProto(name, *found->record->agent);
}

}  // namespace rbplan::server
