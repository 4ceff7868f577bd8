// The stream watchdog: fires an expired stream once, never a disarmed one,
// waits in Disarm for an expiry in progress, and expires every reader at
// once on demand. Bounded waits only (never a timing check of the tick).

#include "server/network/stream_watchdog.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "core/util/clock.h"

namespace rbplan::server {
namespace {

constexpr absl::Duration kTick = absl::Milliseconds(5);
constexpr absl::Duration kLongEnough = absl::Seconds(10);

class CountingStream : public WatchedStream {
 public:
  void OnWatchdogExpired(Wait wait) override {
    last_wait = wait;
    fired.fetch_add(1);
    if (block_in_expiry) {
      entered.Notify();
      release.WaitForNotificationWithTimeout(kLongEnough);
    }
    done.Notify();
  }
  std::atomic<int> fired{0};
  Wait last_wait = Wait::kRead;
  bool block_in_expiry = false;
  absl::Notification entered;
  absl::Notification release;
  absl::Notification done;
};

TEST(StreamWatchdogTest, AnExpiredStreamFiresOnceWithItsWait) {
  StreamWatchdog watchdog(kTick);
  CountingStream stream;
  watchdog.Arm(&stream, WatchedStream::Wait::kWrite, absl::Now() + absl::Milliseconds(20));
  ASSERT_TRUE(stream.done.WaitForNotificationWithTimeout(kLongEnough));
  EXPECT_EQ(stream.last_wait, WatchedStream::Wait::kWrite);
  absl::SleepFor(20 * kTick);
  EXPECT_EQ(stream.fired.load(), 1);
  EXPECT_EQ(watchdog.armed(), 0);
}

TEST(StreamWatchdogTest, ADisarmedOrReArmedStreamDoesNotFire) {
  StreamWatchdog watchdog(kTick);
  CountingStream disarmed;
  CountingStream rearmed;
  watchdog.Arm(&disarmed, WatchedStream::Wait::kRead, absl::Now() + absl::Milliseconds(50));
  watchdog.Arm(&rearmed, WatchedStream::Wait::kRead, absl::Now() + absl::Milliseconds(50));
  watchdog.Disarm(&disarmed);
  watchdog.Arm(&rearmed, WatchedStream::Wait::kRead, absl::InfiniteFuture());
  absl::SleepFor(absl::Milliseconds(50) + 30 * kTick);
  EXPECT_EQ(disarmed.fired.load(), 0);
  EXPECT_EQ(rearmed.fired.load(), 0);
  EXPECT_EQ(watchdog.armed(), 1);
}

// Deadlines are the clock's: with a ManualClock a stream armed an hour ahead
// never fires however long the test waits, and fires once the clock passes
// its deadline (no real hour waited).
TEST(StreamWatchdogTest, DeadlinesAreTheInjectedClocks) {
  ManualClock clock;
  StreamWatchdog watchdog(kTick, &clock);
  EXPECT_EQ(watchdog.Now(), clock.Now());
  CountingStream stream;
  watchdog.Arm(&stream, WatchedStream::Wait::kRead, watchdog.Now() + absl::Hours(1));
  absl::SleepFor(20 * kTick);
  EXPECT_EQ(stream.fired.load(), 0);
  clock.Advance(absl::Minutes(59));
  absl::SleepFor(20 * kTick);
  EXPECT_EQ(stream.fired.load(), 0);
  clock.Advance(absl::Minutes(1));
  ASSERT_TRUE(stream.done.WaitForNotificationWithTimeout(kLongEnough));
  EXPECT_EQ(stream.fired.load(), 1);
  EXPECT_EQ(stream.last_wait, WatchedStream::Wait::kRead);
}

// The guarantee the Run stream's OnDone relies on before it deletes itself:
// once Disarm returns, the watchdog is not inside the stream.
TEST(StreamWatchdogTest, DisarmWaitsForAnExpiryInProgress) {
  StreamWatchdog watchdog(kTick);
  CountingStream stream;
  stream.block_in_expiry = true;
  watchdog.Arm(&stream, WatchedStream::Wait::kRead, absl::Now());
  ASSERT_TRUE(stream.entered.WaitForNotificationWithTimeout(kLongEnough));
  std::atomic<bool> disarmed{false};
  std::thread disarming([&] {
    watchdog.Disarm(&stream);
    disarmed = true;
  });
  absl::SleepFor(absl::Milliseconds(50));
  EXPECT_FALSE(disarmed.load());  // still inside the expiry
  stream.release.Notify();
  disarming.join();
  EXPECT_TRUE(disarmed.load());
  EXPECT_TRUE(stream.done.HasBeenNotified());
}

// A stream may disarm itself from inside its expiry (its OnDone can run
// there) without waiting for itself.
class SelfDisarmingStream : public WatchedStream {
 public:
  explicit SelfDisarmingStream(StreamWatchdog* watchdog) : watchdog_(watchdog) {}
  void OnWatchdogExpired(Wait) override {
    watchdog_->Disarm(this);
    done.Notify();
  }
  absl::Notification done;

 private:
  StreamWatchdog* watchdog_;
};

TEST(StreamWatchdogTest, AStreamCanDisarmItselfFromItsExpiry) {
  StreamWatchdog watchdog(kTick);
  SelfDisarmingStream stream(&watchdog);
  watchdog.Arm(&stream, WatchedStream::Wait::kRead, absl::Now());
  EXPECT_TRUE(stream.done.WaitForNotificationWithTimeout(kLongEnough));
}

TEST(StreamWatchdogTest, ExpireAllReadsFiresTheReadersAtOnceAndNotTheWriters) {
  StreamWatchdog watchdog(absl::Seconds(30));  // a tick that would never come
  CountingStream reader;
  CountingStream writer;
  watchdog.Arm(&reader, WatchedStream::Wait::kRead, absl::InfiniteFuture());
  watchdog.Arm(&writer, WatchedStream::Wait::kWrite, absl::InfiniteFuture());
  EXPECT_EQ(watchdog.ExpireAllReads(), 1);
  ASSERT_TRUE(reader.done.WaitForNotificationWithTimeout(kLongEnough));
  EXPECT_EQ(writer.fired.load(), 0);
  EXPECT_EQ(watchdog.armed(), 1);
}

}  // namespace
}  // namespace rbplan::server
