#ifndef RBPLAN_CLIENT_LOAD_LOAD_DRIVER_H_
#define RBPLAN_CLIENT_LOAD_LOAD_DRIVER_H_

// Runs a load: connects, creates the sessions, drives calls from a fixed set
// of threads (each owning its sessions and keeping one call in flight), then
// deletes the sessions. Closed loop by default; with a rate, open loop on a
// fixed schedule.

#include <cstdint>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "client/load/call_recorder.h"
#include "client/load/load_options.h"

namespace rbplan::load {

// The operation name of one load call (whatever the mode makes of it).
inline constexpr char kCallOp[] = "call";

struct LoadResult {
  LoadOptions options;
  // The measured calls ("call") and their RPCs ("Plan", "UpdateBelief",
  // "Run.step"); the span of "call" gives the run's total time.
  CallRecorder measured;
  // Session creation and deletion, stream opening, episode restarts.
  CallRecorder setup;
  int64_t warmup_calls = 0;
  int64_t episodes_restarted = 0;
  // Open loop: measured calls that started later than scheduled because every
  // thread was busy (their latency counts from the scheduled time).
  int64_t late_starts = 0;
  absl::Duration setup_time;
  absl::Duration teardown_time;
  // The run stopped on --max-time before its calls or duration were done.
  bool truncated = false;
  // Server VmRSS (KiB) when server_pid is set: before the sessions were
  // created, after, and after the run (before they were deleted).
  std::optional<int64_t> rss_before_kib;
  std::optional<int64_t> rss_after_setup_kib;
  std::optional<int64_t> rss_after_run_kib;
  std::string rss_error;  // why the figures are missing, when asked for

  // From the first measured call's start to the last one's end.
  absl::Duration total_time() const;
};

// Fails (and deletes what it created) when the server cannot be reached or a
// session cannot be created; call failures are results, not errors.
absl::StatusOr<LoadResult> RunLoad(const LoadOptions& options);

}  // namespace rbplan::load

#endif  // RBPLAN_CLIENT_LOAD_LOAD_DRIVER_H_
