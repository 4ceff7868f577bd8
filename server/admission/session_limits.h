#ifndef RBPLAN_SERVER_ADMISSION_SESSION_LIMITS_H_
#define RBPLAN_SERVER_ADMISSION_SESSION_LIMITS_H_

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "server/admission/principal_quotas.h"
#include "wire/config_conversion.h"

namespace rbplan::server {

// The limits the service enforces on sessions and calls (the --max-* flags).
// Every limit travels in this struct; nothing reads the flags but main. The
// limits a session config must fit are its base (wire/config_conversion.h).
struct SessionLimits : ConfigLimits {
  int max_sessions = 10000;
  // Sessions are admitted while the estimated memory of all of them
  // (EstimatedAgentMemoryBytes) fits in this (--session-memory-budget-mib).
  int64_t session_memory_budget_bytes = int64_t{4096} * 1024 * 1024;
  // Kept free between the end of a plan and the call's deadline, for the
  // answer to travel back.
  absl::Duration deadline_margin = absl::Milliseconds(5);
  // A Run stream waiting this long for its client's next message ends with
  // DEADLINE_EXCEEDED (--stream-idle-timeout); one whose client does not take
  // an answer this long is cancelled (--stream-send-timeout). Either way the
  // session is released.
  absl::Duration stream_idle_timeout = absl::Minutes(2);
  absl::Duration stream_send_timeout = absl::Seconds(20);
  // How long a call without a deadline may wait for a worker: one that would
  // wait longer is refused at once (--max-queue-wait). And the most calls
  // queued or running at once, in all (--max-queued-calls) and from one
  // caller (--max-queued-calls-per-caller: no client fills the queue alone).
  absl::Duration max_queue_wait = absl::Seconds(2);
  int max_queued_calls = 1024;
  int max_queued_calls_per_caller = 256;
  // What each authenticated principal may use (docs/SECURITY.md, quotas).
  QuotaLimits quotas;
  // Sessions unused for this long are deleted. Zero: never.
  absl::Duration session_idle_ttl = absl::Hours(1);
  // How long the last worker to go idle polls for the next call before it
  // parks (WorkerPool): saves a thread wake-up on calls that follow an
  // answer at once. Zero: park at once.
  absl::Duration worker_idle_spin = absl::Milliseconds(1);
  // Added to the worker threads' nice value (WorkerPool): > 0 lets gRPC's
  // threads, which carry answers and refusals, take a core from a computing
  // worker at once. 0 to 19.
  int worker_nice = 10;

  // OK, or INVALID_ARGUMENT naming the flag.
  absl::Status Validate() const;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_ADMISSION_SESSION_LIMITS_H_
