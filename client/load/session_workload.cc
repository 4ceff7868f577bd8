#include "client/load/session_workload.h"

#include <chrono>
#include <utility>

#include "absl/time/clock.h"
#include "client/load/world_workloads.h"

namespace rbplan::load {
namespace {

absl::Duration Elapsed(int64_t start_nanos) {
  return absl::Nanoseconds(MonotonicNanos() - start_nanos);
}

// Plan mode: the same belief planned again and again. The plan of a session
// at a given step is seeded by that step, so with an iteration cap that binds
// every call does the same work: the cleanest measure of service overhead.
class PlanWorkload final : public SessionWorkload {
 public:
  PlanWorkload(const WorkloadContext& context, int index) : SessionWorkload(context, index) {}

  absl::Status Prepare(CallRecorder* maintenance) override {
    if (lost_) return CreateRemoteSession(maintenance);
    return absl::OkStatus();
  }

  absl::Status Call(CallRecorder* recorder) override { return PlanWithRetries(recorder).status(); }
};

}  // namespace

int64_t MonotonicNanos() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

absl::StatusOr<std::unique_ptr<SessionWorkload>> SessionWorkload::Create(
    const WorkloadContext& context, int index, CallRecorder* setup) {
  std::unique_ptr<SessionWorkload> workload;
  switch (context.options->mode) {
    case LoadMode::kPlan:
      workload = std::make_unique<PlanWorkload>(context, index);
      break;
    case LoadMode::kStep:
      workload = MakeStepWorkload(context, index);
      break;
    case LoadMode::kRun:
      workload = MakeRunWorkload(context, index);
      break;
  }
  if (workload == nullptr) return absl::InternalError("no workload for this mode");
  if (absl::Status created = workload->CreateRemoteSession(setup); !created.ok()) return created;
  return workload;
}

absl::Status SessionWorkload::Close(CallRecorder* teardown) {
  if (name_.empty() || lost_) return absl::OkStatus();
  return DeleteRemoteSession(teardown);
}

uint64_t SessionWorkload::EpisodeSeed(uint64_t base) const {
  // Distinct for every (session, episode) pair of a run.
  return base + static_cast<uint64_t>(index_) +
         static_cast<uint64_t>(episode_number_) * static_cast<uint64_t>(context_.total_sessions);
}

client::CallOptions SessionWorkload::PerCallOptions() const {
  client::CallOptions call;
  call.deadline = context_.options->call_deadline();
  return call;
}

absl::Status SessionWorkload::CreateRemoteSession(CallRecorder* recorder) {
  rbplan::v1::SessionConfig config = context_.config;
  if (context_.options->session.seed) config.set_seed(EpisodeSeed(*context_.options->session.seed));
  // Setup calls get a generous deadline of their own: building a session is
  // not what is being measured, and it must not be refused for a short one.
  client::CallOptions call;
  call.deadline = absl::Seconds(30);
  const int64_t start = MonotonicNanos();
  absl::StatusOr<rbplan::v1::Session> session =
      context_.client->CreateSession(config, /*session_id=*/"", call);
  recorder->Record(kCreateSessionOp, session.status(), absl::ToInt64Nanoseconds(Elapsed(start)));
  if (!session.ok()) return session.status();
  name_ = session->name();
  lost_ = false;
  return absl::OkStatus();
}

absl::Status SessionWorkload::DeleteRemoteSession(CallRecorder* recorder) {
  client::CallOptions call;
  call.deadline = absl::Seconds(10);
  const int64_t start = MonotonicNanos();
  const absl::Status deleted = context_.client->DeleteSession(name_, call);
  recorder->Record(kDeleteSessionOp, deleted, absl::ToInt64Nanoseconds(Elapsed(start)));
  return deleted;
}

void SessionWorkload::RecordPlanStatistics(const rbplan::v1::PlanStatistics& statistics,
                                           int64_t latency_nanos, CallRecorder* recorder) const {
  recorder->RecordPlanServerSide(
      latency_nanos, absl::ToInt64Nanoseconds(client::FromProtoDuration(statistics.elapsed())),
      absl::ToInt64Nanoseconds(client::FromProtoDuration(statistics.queue_wait())),
      statistics.iterations(), statistics.stop_reason() == rbplan::v1::PLAN_STOP_REASON_DEADLINE,
      statistics.stop_reason() == rbplan::v1::PLAN_STOP_REASON_ITERATIONS);
}

void SessionWorkload::NoteStatus(const absl::Status& status) {
  if (absl::IsNotFound(status)) lost_ = true;
}

absl::StatusOr<rbplan::v1::PlanResponse> SessionWorkload::PlanWithRetries(CallRecorder* recorder) {
  client::PlanOptions plan;
  plan.budget = context_.options->budget;
  plan.max_iterations = context_.options->iterations;
  absl::StatusOr<rbplan::v1::PlanResponse> response;
  int64_t latency = 0;
  const absl::Status status = WithRetries(kPlanOp, recorder, [&] {
    const int64_t start = MonotonicNanos();
    response = context_.client->Plan(name_, plan, PerCallOptions());
    latency = MonotonicNanos() - start;
    recorder->Record(kPlanOp, response.status(), latency);
    NoteStatus(response.status());
    return response.status();
  });
  if (status.ok()) RecordPlanStatistics(response->statistics(), latency, recorder);
  return response;
}

absl::Status SessionWorkload::WithRetries(absl::string_view operation, CallRecorder* recorder,
                                          const std::function<absl::Status()>& attempt) {
  backoff_.Reset();
  absl::Status status = attempt();
  while ((absl::IsResourceExhausted(status) || absl::IsUnavailable(status)) &&
         backoff_.CanRetry()) {
    const absl::Duration wait = backoff_.Next();
    if (absl::Now() + wait >= context_.run_deadline) break;  // --max-time comes first
    absl::SleepFor(wait);
    recorder->RecordRetry(operation);
    status = attempt();
  }
  return status;
}

}  // namespace rbplan::load
