#include "server/worker_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <functional>
#include <memory>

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

}  // namespace
}  // namespace rbplan::server
