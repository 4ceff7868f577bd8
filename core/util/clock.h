#ifndef RBPLAN_CORE_UTIL_CLOCK_H_
#define RBPLAN_CORE_UTIL_CLOCK_H_

// What time it is, injectable: the session manager, its scheduler and the
// stream watchdog read the time through a Clock so that their tests can set
// it (ManualClock) instead of waiting real seconds. Reading a clock is not
// I/O; the core itself never reads one (plans measure their own elapsed time
// with a monotonic clock inside the search).

#include <atomic>
#include <cstdint>

#include "absl/time/clock.h"
#include "absl/time/time.h"

namespace rbplan {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual absl::Time Now() const = 0;

  // The wall clock (absl::Now). A stateless singleton: nothing in it changes.
  static const Clock* Real();
};

class RealClock final : public Clock {
 public:
  absl::Time Now() const override { return absl::Now(); }
};

inline const Clock* Clock::Real() {
  // Never destroyed: a thread still reading the time at exit finds it.
  static const RealClock* const clock = new RealClock();
  return clock;
}

// A clock that moves only when told: Now() is the start plus every Advance.
// Thread-safe (readers on other threads see each advance whole).
class ManualClock final : public Clock {
 public:
  explicit ManualClock(absl::Time start = absl::UnixEpoch() + absl::Hours(24 * 365 * 50))
      : nanos_(absl::ToUnixNanos(start)) {}
  absl::Time Now() const override {
    return absl::FromUnixNanos(nanos_.load(std::memory_order_acquire));
  }
  void Advance(absl::Duration by) {
    nanos_.fetch_add(absl::ToInt64Nanoseconds(by), std::memory_order_acq_rel);
  }

 private:
  std::atomic<int64_t> nanos_;
};

}  // namespace rbplan

#endif  // RBPLAN_CORE_UTIL_CLOCK_H_
