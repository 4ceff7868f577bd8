#ifndef RBPLAN_SERVER_WORKER_POOL_H_
#define RBPLAN_SERVER_WORKER_POOL_H_

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"

namespace rbplan::server {

// A fixed set of threads that run filter steps and plans in FIFO order, so
// that gRPC's own threads only ever hand work over and never compute
// (DESIGN §4.2). Sized to the cores by the caller.
class WorkerPool {
 public:
  explicit WorkerPool(int threads);
  // StopAndJoin().
  ~WorkerPool();

  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Queues `task`. After the destructor has started, tasks are still run
  // (they may be continuations of accepted calls that must answer).
  void Submit(std::function<void()> task);

  // Runs everything submitted, including what running tasks submit while
  // it waits, then joins the threads. The pool stays usable for Submit from
  // its own tasks until they are all done. Idempotent.
  void StopAndJoin();

  int size() const { return static_cast<int>(threads_.size()); }

 private:
  void Work();

  std::mutex mutex_;
  std::condition_variable work_or_stop_;
  std::deque<std::function<void()>> queue_ ABSL_GUARDED_BY(mutex_);
  bool stopping_ ABSL_GUARDED_BY(mutex_) = false;
  std::vector<std::thread> threads_;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_WORKER_POOL_H_
