#ifndef RBPLAN_CLIENT_LOAD_SESSION_WORKLOAD_H_
#define RBPLAN_CLIENT_LOAD_SESSION_WORKLOAD_H_

// One session under load and what a "call" on it is, per mode:
//   plan: Plan on the session's belief (which never changes);
//   step: UpdateBelief with the observation a simulated true world gives for
//         the last planned action, then Plan;
//   run:  one step of a Run stream attached to the session.
// Step and run keep a true world per session (world/world.h) so the filter sees
// plausible observations, and start a new session and world when an episode
// ends. Each workload belongs to one load thread: not thread-safe.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "client/load/call_recorder.h"
#include "client/load/load_options.h"
#include "client/rbplan_client.h"

namespace rbplan::load {

// Names of the operations recorded besides the load call itself.
inline constexpr char kCreateSessionOp[] = "CreateSession";
inline constexpr char kDeleteSessionOp[] = "DeleteSession";
inline constexpr char kPlanOp[] = "Plan";
inline constexpr char kUpdateBeliefOp[] = "UpdateBelief";
inline constexpr char kRunStartOp[] = "Run.start";
inline constexpr char kRunStepOp[] = "Run.step";

// What the workloads of one thread share.
struct WorkloadContext {
  client::PlanningClient* client = nullptr;
  const LoadOptions* options = nullptr;
  // The config every session is created with (its seed set per session).
  rbplan::v1::SessionConfig config;
  // Total sessions of the run, to keep the seeds of later episodes apart.
  int total_sessions = 1;
  // When the whole run must be over (--max-time): the deadline of Run
  // streams, which have one deadline for their whole life.
  absl::Time run_deadline = absl::InfiniteFuture();
};

class SessionWorkload {
 public:
  // Creates session `index` (recording CreateSession into `setup`).
  static absl::StatusOr<std::unique_ptr<SessionWorkload>> Create(const WorkloadContext& context,
                                                                 int index, CallRecorder* setup);
  virtual ~SessionWorkload() = default;
  SessionWorkload(const SessionWorkload&) = delete;
  SessionWorkload& operator=(const SessionWorkload&) = delete;

  // Untimed work before a call: stepping the true world, starting a new
  // episode, (re)opening a stream. Its RPCs go to `maintenance`.
  virtual absl::Status Prepare(CallRecorder* maintenance) = 0;
  // One load call; its RPCs are recorded into `recorder`. Returns the call's
  // status (the first failing RPC's).
  virtual absl::Status Call(CallRecorder* recorder) = 0;
  // Closes any stream and deletes the session (recorded into `teardown`).
  virtual absl::Status Close(CallRecorder* teardown);

  const std::string& name() const { return name_; }
  // Episodes started after the first (step and run modes).
  int64_t episodes_restarted() const { return episodes_restarted_; }

 protected:
  SessionWorkload(const WorkloadContext& context, int index)
      : context_(context), index_(index), backoff_(context.options->retry) {}

  // CreateSession for the current episode (the seed depends on it).
  absl::Status CreateRemoteSession(CallRecorder* recorder);
  absl::Status DeleteRemoteSession(CallRecorder* recorder);
  // Seed of episode `episode_number_` of this session, from `base`.
  uint64_t EpisodeSeed(uint64_t base) const;
  client::CallOptions PerCallOptions() const;
  // Records an accepted plan's server-side statistics.
  void RecordPlanStatistics(const rbplan::v1::PlanStatistics& statistics, int64_t latency_nanos,
                            CallRecorder* recorder) const;
  // A lost session (NOT_FOUND, e.g. evicted) is made again before the next call.
  void NoteStatus(const absl::Status& status);
  // Runs `attempt` (one RPC, which records itself into `recorder`) and, while
  // it is refused (RESOURCE_EXHAUSTED or UNAVAILABLE), tries it again as the
  // options' retry policy allows, after the back-off (never past the end of
  // the run), counting each retry for `operation`. The last status.
  absl::Status WithRetries(absl::string_view operation, CallRecorder* recorder,
                           const std::function<absl::Status()>& attempt);
  // One Plan on the session with the options' budget and cap (retried as
  // above), recorded with, when accepted, its server-side figures.
  absl::StatusOr<rbplan::v1::PlanResponse> PlanWithRetries(CallRecorder* recorder);

  const WorkloadContext context_;
  const int index_;
  std::string name_;
  int64_t episode_number_ = 0;
  int64_t episodes_restarted_ = 0;
  bool lost_ = false;

 private:
  client::Backoff backoff_;
};

// Monotonic clock in ns, for latencies.
int64_t MonotonicNanos();

}  // namespace rbplan::load

#endif  // RBPLAN_CLIENT_LOAD_SESSION_WORKLOAD_H_
