// What a shutdown uses to stop calls from the inside: InFlightCalls sets the
// flag of every live call (and of later ones) and forgets finished ones; the
// stream watchdog, once draining, expires every read at once, including
// reads armed later.

#include "server/network/in_flight_calls.h"

#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <vector>

#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "server/network/stream_watchdog.h"

namespace rbplan::server {
namespace {

TEST(InFlightCallsTest, CancelAllSetsTheFlagsOfLiveCallsAndOfLaterOnes) {
  InFlightCalls calls;
  std::vector<std::shared_ptr<std::atomic<bool>>> live;
  // Enough finished calls to be pruned along the way.
  for (int i = 0; i < 1000; ++i) {
    std::shared_ptr<std::atomic<bool>> flag = calls.NewCallFlag();
    EXPECT_FALSE(flag->load());
    if (i % 100 == 0) live.push_back(flag);
  }
  EXPECT_FALSE(calls.cancelled_all());
  calls.CancelAll();
  EXPECT_TRUE(calls.cancelled_all());
  for (const auto& flag : live) EXPECT_TRUE(flag->load());
  EXPECT_TRUE(calls.NewCallFlag()->load());
}

class ExpiringStream : public WatchedStream {
 public:
  void OnWatchdogExpired(Wait wait) override {
    if (wait == Wait::kRead) read_expired.Notify();
  }
  absl::Notification read_expired;
};

TEST(StreamWatchdogDrainTest, ReadsExpireAtOnceOnceDraining) {
  StreamWatchdog watchdog(absl::Milliseconds(5));
  ExpiringStream waiting;
  ExpiringStream writing;
  watchdog.Arm(&waiting, WatchedStream::Wait::kRead, absl::InfiniteFuture());
  watchdog.Arm(&writing, WatchedStream::Wait::kWrite, absl::InfiniteFuture());
  EXPECT_FALSE(watchdog.draining());
  watchdog.BeginDrain();
  EXPECT_TRUE(watchdog.draining());
  EXPECT_TRUE(waiting.read_expired.WaitForNotificationWithTimeout(absl::Seconds(10)));
  // A write in progress is left alone...
  EXPECT_FALSE(writing.read_expired.HasBeenNotified());
  // ...and the read it arms next expires at once.
  watchdog.Arm(&writing, WatchedStream::Wait::kRead, absl::Now() + absl::Hours(1));
  EXPECT_TRUE(writing.read_expired.WaitForNotificationWithTimeout(absl::Seconds(10)));
  watchdog.Disarm(&waiting);
  watchdog.Disarm(&writing);
}

}  // namespace
}  // namespace rbplan::server
