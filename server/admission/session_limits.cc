#include "server/admission/session_limits.h"

#include "absl/strings/str_cat.h"

namespace rbplan::server {

absl::Status SessionLimits::Validate() const {
  if (max_sessions < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("--max-sessions: must be >= 1, got ", max_sessions));
  }
  if (session_memory_budget_bytes < 1024 * 1024) {
    return absl::InvalidArgumentError(
        absl::StrCat("--session-memory-budget-mib: must be >= 1, got ",
                     session_memory_budget_bytes / (1024 * 1024)));
  }
  if (max_particles < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("--max-particles: must be >= 1, got ", max_particles));
  }
  if (max_budget <= absl::ZeroDuration() || max_budget == absl::InfiniteDuration()) {
    return absl::InvalidArgumentError(absl::StrCat("--max-budget: must be finite and > 0, got ",
                                                   absl::FormatDuration(max_budget)));
  }
  if (default_budget <= absl::ZeroDuration() || default_budget == absl::InfiniteDuration()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--default-budget: must be finite and > 0, got ",
                     absl::FormatDuration(default_budget)));
  }
  if (deadline_margin < absl::ZeroDuration() || deadline_margin == absl::InfiniteDuration()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--deadline-margin: must be finite and >= 0, got ", absl::FormatDuration(deadline_margin)));
  }
  for (const auto& [flag, value] :
       {std::pair<const char*, absl::Duration>{"--stream-idle-timeout", stream_idle_timeout},
        {"--stream-send-timeout", stream_send_timeout}}) {
    if (value <= absl::ZeroDuration() || value == absl::InfiniteDuration()) {
      return absl::InvalidArgumentError(
          absl::StrCat(flag, ": must be finite and > 0, got ", absl::FormatDuration(value)));
    }
  }
  if (max_queue_wait < absl::ZeroDuration() || max_queue_wait == absl::InfiniteDuration()) {
    return absl::InvalidArgumentError(absl::StrCat("--max-queue-wait: must be finite and >= 0, got ",
                                                   absl::FormatDuration(max_queue_wait)));
  }
  if (max_queued_calls < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("--max-queued-calls: must be >= 1, got ", max_queued_calls));
  }
  if (max_queued_calls_per_caller < 1) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--max-queued-calls-per-caller: must be >= 1, got ", max_queued_calls_per_caller));
  }
  if (session_idle_ttl < absl::ZeroDuration()) {
    return absl::InvalidArgumentError(absl::StrCat("--session-idle-ttl: must be >= 0, got ",
                                                   absl::FormatDuration(session_idle_ttl)));
  }
  if (workers < 1) {
    return absl::InvalidArgumentError(absl::StrCat("--workers: must be >= 1, got ", workers));
  }
  if (worker_nice < 0 || worker_nice > 19) {
    return absl::InvalidArgumentError(
        absl::StrCat("--worker-nice: must be between 0 and 19, got ", worker_nice));
  }
  if (worker_idle_spin < absl::ZeroDuration() || worker_idle_spin > absl::Milliseconds(100)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--worker-idle-spin: must be between 0 and 100ms, got ",
                     absl::FormatDuration(worker_idle_spin)));
  }
  if (absl::Status status = quotas.Validate(); !status.ok()) return status;
  return absl::OkStatus();
}

}  // namespace rbplan::server
