#include "server/scheduling/worker_pool.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <utility>

namespace rbplan::server {
namespace {

// Tells the core that this is a spin-wait (frees the pipeline for a sibling
// hyperthread, saves power).
inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

// Adds `nice` to the calling thread's nice value (Linux nice values are per
// thread; 0 means the calling one). Raising one's own nice value is always
// permitted, so this cannot fail for lack of privilege; elsewhere it is a
// no-op.
void LowerThisThreadsPriority(int nice) {
  if (nice <= 0) return;
#if defined(__linux__)
  const int current = getpriority(PRIO_PROCESS, 0);
  setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), std::min(19, current + nice));
#endif
}

}  // namespace

WorkerPool::WorkerPool(int threads, absl::Duration idle_spin, int nice) : idle_spin_(idle_spin) {
  threads_.reserve(threads);
  for (int i = 0; i < threads; ++i) {
    threads_.emplace_back([this, nice] {
      LowerThisThreadsPriority(nice);
      Work();
    });
  }
}

WorkerPool::~WorkerPool() { StopAndJoin(); }

void WorkerPool::StopAndJoin() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    stop_requested_.store(true);
  }
  work_or_stop_.notify_all();
  for (std::thread& thread : threads_) {
    if (thread.joinable()) thread.join();
  }
}

void WorkerPool::Submit(std::function<void()> task) {
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(std::move(task));
    queued_.fetch_add(1);
  }
  // A spinning worker takes it without a wake-up. No wake-up is lost: the
  // spinner clears spinner_ before it locks the mutex to park, so either it
  // finds this task under the lock or this load sees it gone and notifies.
  if (!spinner_.load()) work_or_stop_.notify_one();
}

bool WorkerPool::SpinForWork() {
  if (idle_spin_ <= absl::ZeroDuration() || running_.load() != 0 || spinner_.exchange(true)) {
    return false;
  }
  const auto until = std::chrono::steady_clock::now() + absl::ToChronoNanoseconds(idle_spin_);
  bool found = false;
  while (!found) {
    for (int i = 0; i < 64 && !found; ++i) {
      found = queued_.load(std::memory_order_relaxed) > 0 || stop_requested_.load();
      CpuRelax();
    }
    // Another worker started computing: stop competing with it for the core.
    if (!found && (std::chrono::steady_clock::now() >= until || running_.load() != 0)) break;
  }
  spinner_.store(false);
  return found;
}

void WorkerPool::Work() {
  while (true) {
    const bool woke_by_spinning = SpinForWork();
    std::function<void()> task;
    bool found_waiting;
    {
      std::unique_lock lock(mutex_);
      found_waiting = woke_by_spinning && !queue_.empty();
      work_or_stop_.wait(lock, [this] { return !queue_.empty() || stopping_; });
      // Drain before stopping: a queued task is an accepted call that must
      // answer, and tasks may submit follow-ups (a session's next call).
      if (queue_.empty()) return;
      task = std::move(queue_.front());
      queue_.pop_front();
      queued_.fetch_sub(1);
      running_.fetch_add(1);
      // Tasks submitted while a worker was spinning woke nobody: pass the
      // rest on so that they run in parallel.
      if (!queue_.empty()) work_or_stop_.notify_one();
    }
    if (found_waiting) taken_while_spinning_.fetch_add(1);
    task();
    running_.fetch_sub(1);
  }
}

}  // namespace rbplan::server
