#include "server/scheduling/worker_pool.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <thread>

#include "tests/server/manager_test_util.h"

namespace rbplan::server {
namespace {

TEST(WorkerPoolTest, RunsEverySubmittedTask) {
  std::atomic<int> ran{0};
  {
    WorkerPool pool(3);
    EXPECT_EQ(pool.size(), 3);
    for (int i = 0; i < 100; ++i) pool.Submit([&ran] { ++ran; });
  }
  EXPECT_EQ(ran.load(), 100);
}

TEST(WorkerPoolTest, StoppingStillRunsFollowUpsSubmittedByTasks) {
  // A session's next call is submitted by the job before it: shutting down
  // must not drop it.
  std::atomic<int> ran{0};
  WorkerPool pool(2);
  std::function<void(int)> chain = [&](int left) {
    ++ran;
    if (left > 0) pool.Submit([&chain, left] { chain(left - 1); });
  };
  pool.Submit([&chain] { chain(9); });
  pool.StopAndJoin();
  EXPECT_EQ(ran.load(), 10);
  pool.StopAndJoin();  // idempotent
}

// Waits (bounded) until a worker of `pool` is spinning.
bool WaitUntilSpinning(const WorkerPool& pool) {
  for (int i = 0; i < 30000 && !pool.spinning(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return pool.spinning();
}

// Runs one task to its end, then waits until its worker, idle again, spins.
bool RunOneTaskThenWaitUntilSpinning(WorkerPool& pool) {
  testing::Notification done;
  pool.Submit([&done] { done.Notify(); });
  return done.WaitForNotificationWithTimeout(testing::kHangTimeout) && WaitUntilSpinning(pool);
}

TEST(WorkerPoolTest, IdleWorkerSpinsAndTakesTheNextTaskWithoutAWakeUp) {
  // A spin far longer than the test: it cannot time out under it. One
  // worker: with two, the one that is not spinning may still be on its way
  // to park and take the task first (harmless, but not what is counted).
  WorkerPool pool(1, absl::Hours(1));
  ASSERT_TRUE(RunOneTaskThenWaitUntilSpinning(pool));
  const int64_t taken_before = pool.tasks_taken_while_spinning();
  testing::Notification second;
  pool.Submit([&second] { second.Notify(); });
  ASSERT_TRUE(second.WaitForNotificationWithTimeout(testing::kHangTimeout));
  EXPECT_EQ(pool.tasks_taken_while_spinning(), taken_before + 1);
  // Stopping ends the hour-long spin (else the test would hang to its timeout).
  pool.StopAndJoin();
  EXPECT_FALSE(pool.spinning());
}

TEST(WorkerPoolTest, TasksSubmittedToASpinningWorkerStillRunInParallel) {
  // Nobody is woken for a task a spinner will take; a second task submitted
  // meanwhile must still reach the parked worker. Each task waits for the
  // other to start: run one after the other, they would never meet.
  WorkerPool pool(2, absl::Hours(1));
  ASSERT_TRUE(RunOneTaskThenWaitUntilSpinning(pool));
  std::atomic<int> started{0};
  testing::Notification both_started;
  std::atomic<int> met{0};
  auto meet = [&] {
    if (++started == 2) both_started.Notify();
    if (both_started.WaitForNotificationWithTimeout(absl::Seconds(10))) ++met;
  };
  pool.Submit(meet);
  pool.Submit(meet);
  pool.StopAndJoin();
  EXPECT_EQ(met.load(), 2);
}

TEST(WorkerPoolTest, NoWorkerSpinsWhileAnotherComputes) {
  // The spin must not compete for the core with a running task.
  WorkerPool pool(2, absl::Hours(1));
  testing::Notification running;
  testing::Notification release;
  pool.Submit([&] {
    running.Notify();
    release.WaitForNotificationWithTimeout(testing::kHangTimeout);
  });
  ASSERT_TRUE(running.WaitForNotificationWithTimeout(testing::kHangTimeout));
  // The other worker had nothing to do all along: it parked, it never spun.
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_FALSE(pool.spinning());
  release.Notify();
  // Once the task is done, its worker is the last idle one and spins.
  EXPECT_TRUE(WaitUntilSpinning(pool));
}

TEST(WorkerPoolTest, ZeroSpinNeverSpins) {
  WorkerPool pool(1, absl::ZeroDuration());
  std::atomic<int> ran{0};
  for (int i = 0; i < 20; ++i) pool.Submit([&ran] { ++ran; });
  pool.StopAndJoin();
  EXPECT_EQ(ran.load(), 20);
  EXPECT_EQ(pool.tasks_taken_while_spinning(), 0);
}

#if defined(__linux__)
TEST(WorkerPoolTest, WorkersRunAtTheirNiceValue) {
  WorkerPool pool(2, absl::ZeroDuration(), 7);
  std::atomic<int> seen{-100};
  testing::Notification done;
  pool.Submit([&] {
    errno = 0;
    seen = getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)));
    done.Notify();
  });
  ASSERT_TRUE(done.WaitForNotificationWithTimeout(testing::kHangTimeout));
  // Relative to the test's own nice value (0 unless it was started niced).
  EXPECT_EQ(seen.load(), std::min(19, getpriority(PRIO_PROCESS, 0) + 7));
}
#endif

}  // namespace
}  // namespace rbplan::server
