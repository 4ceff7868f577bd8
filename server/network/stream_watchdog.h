#ifndef RBPLAN_SERVER_NETWORK_STREAM_WATCHDOG_H_
#define RBPLAN_SERVER_NETWORK_STREAM_WATCHDOG_H_

#include <condition_variable>
#include <map>
#include <mutex>
#include <thread>

#include "absl/base/thread_annotations.h"
#include "absl/time/time.h"
#include "core/util/clock.h"

namespace rbplan::server {

// Something a watchdog can time out: a stream waiting for its client.
class WatchedStream {
 public:
  enum class Wait { kRead, kWrite };
  virtual ~WatchedStream() = default;
  // Called once per expired Arm, on the watchdog's thread, never while the
  // stream is disarmed or after Disarm returned.
  virtual void OnWatchdogExpired(Wait wait) = 0;
};

// One thread that times out streams whose client went quiet: a Run stream
// waiting for a client's next message longer than the idle timeout, or for a
// client to take an answer (a receive window that never opens) longer than
// the send timeout (issue 12: a slow consumer otherwise stalled its stream
// and pinned its session forever). gRPC's callback API has no timers, and a
// grpc::Alarm's callback may outlive the reactor it would call; this one
// never calls a stream after Disarm returned.
class StreamWatchdog {
 public:
  // `tick`: how often deadlines are checked (a timeout fires up to one tick
  // late). `clock` tells the time deadlines are compared with (a test's
  // ManualClock moves them without waiting); it must outlive the watchdog.
  explicit StreamWatchdog(absl::Duration tick = absl::Milliseconds(100),
                          const Clock* clock = Clock::Real());
  ~StreamWatchdog();

  StreamWatchdog(const StreamWatchdog&) = delete;
  StreamWatchdog& operator=(const StreamWatchdog&) = delete;

  // (Re)arms `stream` to expire at `deadline` (InfiniteFuture: never).
  void Arm(WatchedStream* stream, WatchedStream::Wait wait, absl::Time deadline);
  // After it returns the watchdog will not call `stream` (it waits for a call
  // in progress, unless called from within that call).
  void Disarm(WatchedStream* stream);
  // Expires now every stream waiting for a read (shutdown: idle streams
  // close at once). Returns how many.
  int ExpireAllReads();
  // Shutdown: ExpireAllReads, and from now on a read expires as soon as it
  // is armed, so that a stream closes whenever it waits for its client.
  void BeginDrain();
  bool draining() const;

  int armed() const;
  // The time deadlines are measured against: callers arm with Now() + timeout.
  absl::Time Now() const { return clock_->Now(); }

 private:
  struct Entry {
    WatchedStream::Wait wait;
    absl::Time deadline;
  };
  void Loop();
  // Fires `stream` with the lock released; `lock` is held on entry and exit.
  void Fire(std::unique_lock<std::mutex>& lock, WatchedStream* stream, WatchedStream::Wait wait)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);

  const absl::Duration tick_;
  const Clock* const clock_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::map<WatchedStream*, Entry> armed_ ABSL_GUARDED_BY(mutex_);
  WatchedStream* firing_ ABSL_GUARDED_BY(mutex_) = nullptr;
  bool stopping_ ABSL_GUARDED_BY(mutex_) = false;
  bool draining_ ABSL_GUARDED_BY(mutex_) = false;
  std::thread thread_;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_NETWORK_STREAM_WATCHDOG_H_
