#include "client/retry_policy.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace rbplan::client {

absl::Status RetryPolicy::Validate() const {
  // A bound keeps a typo from retrying for days.
  if (max_retries < 0 || max_retries > 1000) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_retries: must be in [0, 1000], got ", max_retries));
  }
  if (initial_backoff < absl::ZeroDuration() || initial_backoff == absl::InfiniteDuration()) {
    return absl::InvalidArgumentError(
        absl::StrCat("retry_initial_backoff: must be finite and >= 0, got ",
                     absl::FormatDuration(initial_backoff)));
  }
  if (max_backoff < initial_backoff || max_backoff == absl::InfiniteDuration()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "retry_max_backoff: must be finite and >= the initial back-off (",
        absl::FormatDuration(initial_backoff), "), got ", absl::FormatDuration(max_backoff)));
  }
  if (!(multiplier >= 1.0) || !std::isfinite(multiplier)) {
    return absl::InvalidArgumentError(
        absl::StrCat("retry_multiplier: must be finite and >= 1, got ", multiplier));
  }
  return absl::OkStatus();
}

absl::Duration RetryPolicy::Ceiling(int retry) const {
  absl::Duration ceiling = initial_backoff;
  // Multiplying step by step stops at the cap, so no power overflows.
  for (int r = 1; r < retry && ceiling < max_backoff; ++r) ceiling = ceiling * multiplier;
  return std::min(ceiling, max_backoff);
}

Backoff::Backoff(RetryPolicy policy, uint64_t seed)
    : policy_(policy), random_(seed != 0 ? seed : std::random_device{}()) {}

absl::Duration Backoff::Next() {
  ++retries_;
  const int64_t ceiling = absl::ToInt64Nanoseconds(policy_.Ceiling(retries_));
  if (ceiling <= 0) return absl::ZeroDuration();
  std::uniform_int_distribution<int64_t> jitter(0, ceiling);
  return absl::Nanoseconds(jitter(random_));
}

}  // namespace rbplan::client
