#include "server/admission/principal_quotas.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace rbplan::server {

absl::Status QuotaLimits::Validate() const {
  if (max_sessions < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--principal-max-sessions: must be >= 0 (0: no limit), got ", max_sessions));
  }
  if (max_streams < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--principal-max-streams: must be >= 0 (0: no limit), got ", max_streams));
  }
  if (!(plans_per_second >= 0.0) || !std::isfinite(plans_per_second)) {
    return absl::InvalidArgumentError(
        "--principal-plans-per-second: must be a finite number >= 0 (0: no limit)");
  }
  if (!(updates_per_second >= 0.0) || !std::isfinite(updates_per_second)) {
    return absl::InvalidArgumentError(
        "--principal-updates-per-second: must be a finite number >= 0 (0: no limit)");
  }
  if (burst <= absl::ZeroDuration() || burst == absl::InfiniteDuration()) {
    return absl::InvalidArgumentError("--principal-burst: must be finite and > 0");
  }
  return absl::OkStatus();
}

bool TokenBucket::TryTake(absl::Time now) {
  if (now > updated_) {
    tokens_ = std::min(capacity_, tokens_ + rate_ * absl::ToDoubleSeconds(now - updated_));
    updated_ = now;
  }
  if (tokens_ < 1.0) return false;
  tokens_ -= 1.0;
  return true;
}

const char* PrincipalQuotas::LimitName(Limit limit) {
  switch (limit) {
    case Limit::kSessions:
      return "sessions";
    case Limit::kStreams:
      return "streams";
    case Limit::kPlans:
      return "plans";
    case Limit::kUpdates:
      return "updates";
  }
  return "?";
}

absl::Status PrincipalQuotas::TakePlan(const Principal& principal, absl::Time now) {
  return Take(principal, Limit::kPlans, now);
}

absl::Status PrincipalQuotas::TakeUpdate(const Principal& principal, absl::Time now) {
  return Take(principal, Limit::kUpdates, now);
}

absl::Status PrincipalQuotas::Take(const Principal& principal, Limit limit, absl::Time now) {
  const double rate =
      limit == Limit::kPlans ? limits_.plans_per_second : limits_.updates_per_second;
  if (principal.anonymous() || rate <= 0.0) return absl::OkStatus();
  std::map<std::string, TokenBucket>& buckets = limit == Limit::kPlans ? plans_ : updates_;
  // At least one call may always go: a burst below one token would refuse
  // every call.
  const double capacity = std::max(1.0, rate * absl::ToDoubleSeconds(limits_.burst));
  std::lock_guard lock(mutex_);
  auto it = buckets.try_emplace(principal.name, rate, capacity, now).first;
  if (it->second.TryTake(now)) return absl::OkStatus();
  const char* flag = limit == Limit::kPlans ? "--principal-plans-per-second"
                                            : "--principal-updates-per-second";
  return absl::ResourceExhaustedError(absl::StrFormat(
      "principal \"%s\" is over its quota of %g %s per second (%s; bursts of %g): slow down "
      "or retry with back-off",
      principal.name, rate, LimitName(limit), flag, capacity));
}

absl::Status PrincipalQuotas::Reserve(Limit limit, const std::string& principal, bool enforce) {
  const int max = limit == Limit::kSessions ? limits_.max_sessions : limits_.max_streams;
  std::lock_guard lock(mutex_);
  int& count = (limit == Limit::kSessions ? sessions_ : streams_)[principal];
  if (enforce && !principal.empty() && max > 0 && count >= max) {
    return absl::ResourceExhaustedError(absl::StrCat(
        "principal \"", principal, "\" holds its maximum of ", max, " ", LimitName(limit),
        limit == Limit::kSessions ? " (--principal-max-sessions); delete sessions first"
                                  : " (--principal-max-streams); close a stream first"));
  }
  ++count;
  return absl::OkStatus();
}

void PrincipalQuotas::Release(Limit limit, const std::string& principal) {
  std::lock_guard lock(mutex_);
  std::map<std::string, int>& counts = limit == Limit::kSessions ? sessions_ : streams_;
  auto it = counts.find(principal);
  if (it == counts.end()) return;
  if (--it->second <= 0) counts.erase(it);
}

int PrincipalQuotas::count(Limit limit, const std::string& principal) const {
  std::lock_guard lock(mutex_);
  const std::map<std::string, int>& counts = limit == Limit::kSessions ? sessions_ : streams_;
  auto it = counts.find(principal);
  return it == counts.end() ? 0 : it->second;
}

}  // namespace rbplan::server
