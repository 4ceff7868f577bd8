#ifndef RBPLAN_CLIENT_RETRY_POLICY_H_
#define RBPLAN_CLIENT_RETRY_POLICY_H_

// Capped exponential back-off with full jitter, for the tools that retry
// calls (rbplan-sim, rbplan-load): retry r (from 1) waits a time drawn
// uniformly from [0, min(max_backoff, initial_backoff × multiplier^(r−1))].
// Full jitter spreads the retries of many clients that failed at the same
// moment (a server restart) instead of bringing them back in waves. Which
// codes are worth a retry is the caller's choice.

#include <cstdint>
#include <random>
#include <string>

#include "absl/status/status.h"
#include "absl/time/time.h"

namespace rbplan::client {

struct RetryPolicy {
  // Retries after the first attempt; 0: none.
  int max_retries = 0;
  absl::Duration initial_backoff = absl::Milliseconds(100);
  absl::Duration max_backoff = absl::Seconds(10);
  double multiplier = 2.0;

  // OK, or INVALID_ARGUMENT naming the field by the flag the tools give it:
  // max_retries, retry_initial_backoff, retry_max_backoff, retry_multiplier.
  absl::Status Validate() const;
  // The upper end of the wait before retry `retry` (1-based), capped.
  absl::Duration Ceiling(int retry) const;
};

// The waits of one operation's retries. Not thread-safe: one per caller.
class Backoff {
 public:
  // `seed` 0 draws one from std::random_device (jitter need not repeat).
  explicit Backoff(RetryPolicy policy, uint64_t seed = 0);

  // True while another retry is allowed.
  bool CanRetry() const { return retries_ < policy_.max_retries; }
  // Counts a retry and returns how long to wait before it.
  absl::Duration Next();
  // After a success: the next failure starts from the initial back-off.
  void Reset() { retries_ = 0; }
  int retries() const { return retries_; }
  const RetryPolicy& policy() const { return policy_; }

 private:
  RetryPolicy policy_;
  std::mt19937_64 random_;
  int retries_ = 0;
};

}  // namespace rbplan::client

#endif  // RBPLAN_CLIENT_RETRY_POLICY_H_
