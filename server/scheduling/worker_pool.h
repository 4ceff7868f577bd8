#ifndef RBPLAN_SERVER_SCHEDULING_WORKER_POOL_H_
#define RBPLAN_SERVER_SCHEDULING_WORKER_POOL_H_

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/time/time.h"

namespace rbplan::server {

// A fixed set of threads that run filter steps and plans in FIFO order, so
// that gRPC's own threads only ever hand work over and never compute
// (docs/ARCHITECTURE.md, A Plan). Sized to the cores by the caller.
//
// Idle spin: waking a parked thread costs tens of microseconds on a virtual
// machine (35–70 µs per hand-off measured here, docs/PERFORMANCE.md), which
// is most of what a call adds to a short plan. So the last worker to go idle
// (no other worker running a task) first polls the queue for `idle_spin`
// before it parks: a call that follows its predecessor's answer at once
// (UpdateBelief then Plan, a client's next step) is picked up without a
// wake-up. Only one worker spins, and never while another computes, so the
// spin does not slow a running plan (a sibling hyperthread would).
//
// Niceness: the workers compute for whole budgets while gRPC's threads (and,
// on a shared machine, the clients) only need the CPU for a fraction of a
// millisecond per call. With `nice` > 0 (Linux: a per-thread nice value) a
// thread that wakes to carry an answer or a refusal gets a core at once
// instead of waiting for a worker's time slice to end; the plan loses that
// fraction of a millisecond and, being anytime, still ends on time.
class WorkerPool {
 public:
  // `nice`: added to the creating thread's nice value (at most 19): 0 runs
  // the workers as the rest of the process, 19 yields most.
  explicit WorkerPool(int threads, absl::Duration idle_spin = absl::ZeroDuration(), int nice = 0);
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
  // Whether a worker is polling for work right now.
  bool spinning() const { return spinner_.load(); }
  // Tasks a spinning worker took without being woken.
  int64_t tasks_taken_while_spinning() const { return taken_while_spinning_.load(); }

 private:
  void Work();
  // Polls for up to idle_spin_ while no other worker computes. True when
  // work (or stop) showed up meanwhile.
  bool SpinForWork();

  const absl::Duration idle_spin_;
  std::mutex mutex_;
  std::condition_variable work_or_stop_;
  std::deque<std::function<void()>> queue_ ABSL_GUARDED_BY(mutex_);
  bool stopping_ ABSL_GUARDED_BY(mutex_) = false;
  // Lock-free mirrors for the spinning worker.
  std::atomic<int> queued_{0};
  std::atomic<bool> stop_requested_{false};
  std::atomic<int> running_{0};
  std::atomic<bool> spinner_{false};
  std::atomic<int64_t> taken_while_spinning_{0};
  std::vector<std::thread> threads_;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_SCHEDULING_WORKER_POOL_H_
