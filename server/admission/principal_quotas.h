#ifndef RBPLAN_SERVER_ADMISSION_PRINCIPAL_QUOTAS_H_
#define RBPLAN_SERVER_ADMISSION_PRINCIPAL_QUOTAS_H_

#include <map>
#include <mutex>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/time/time.h"
#include "server/auth/principal.h"

namespace rbplan::server {

// What one authenticated principal may use (--principal-* flags; 0: no
// limit). The anonymous principal — a server without authentication — has
// none: the server-wide limits bound it.
struct QuotaLimits {
  int max_sessions = 0;
  int max_streams = 0;
  // Token buckets: sustained calls per second, with bursts of up to
  // rate × burst.
  double plans_per_second = 0.0;
  double updates_per_second = 0.0;
  absl::Duration burst = absl::Seconds(1);

  // INVALID_ARGUMENT naming the flag.
  absl::Status Validate() const;
};

// A token bucket: `rate` tokens a second, at most `capacity`, starting full.
class TokenBucket {
 public:
  TokenBucket(double rate, double capacity, absl::Time now)
      : rate_(rate), capacity_(capacity), tokens_(capacity), updated_(now) {}
  // Takes one token if there is one at `now`.
  bool TryTake(absl::Time now);

 private:
  double rate_;
  double capacity_;
  double tokens_;
  absl::Time updated_;
};

// The per-principal counts and buckets behind QuotaLimits. Thread-safe.
// Every refusal is RESOURCE_EXHAUSTED naming the principal, the limit and
// its flag.
class PrincipalQuotas {
 public:
  enum class Limit { kSessions, kStreams, kPlans, kUpdates };
  static const char* LimitName(Limit limit);

  explicit PrincipalQuotas(QuotaLimits limits) : limits_(limits) {}

  // A plan or an update of `principal` starting now.
  absl::Status TakePlan(const Principal& principal, absl::Time now = absl::Now());
  absl::Status TakeUpdate(const Principal& principal, absl::Time now = absl::Now());
  // A session (or a stream) more for `principal`, refused at its maximum;
  // Release gives it back. Counts go through these whatever the limits, so
  // that raising a limit later counts right.
  // `enforce` false counts without refusing (sessions found in a store at
  // start).
  absl::Status Reserve(Limit limit, const std::string& principal, bool enforce = true);
  void Release(Limit limit, const std::string& principal);
  int count(Limit limit, const std::string& principal) const;

 private:
  absl::Status Take(const Principal& principal, Limit limit, absl::Time now);

  const QuotaLimits limits_;
  mutable std::mutex mutex_;
  std::map<std::string, int> sessions_ ABSL_GUARDED_BY(mutex_);
  std::map<std::string, int> streams_ ABSL_GUARDED_BY(mutex_);
  std::map<std::string, TokenBucket> plans_ ABSL_GUARDED_BY(mutex_);
  std::map<std::string, TokenBucket> updates_ ABSL_GUARDED_BY(mutex_);
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_ADMISSION_PRINCIPAL_QUOTAS_H_
