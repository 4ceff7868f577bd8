#ifndef RBPLAN_TESTS_SERVER_MANAGER_TEST_UTIL_H_
#define RBPLAN_TESTS_SERVER_MANAGER_TEST_UTIL_H_

#include <gtest/gtest.h>

#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "server/session_manager.h"

namespace rbplan::server::testing {

// Generous: a bound that only a hung call reaches, never a timing check.
inline constexpr absl::Duration kHangTimeout = absl::Seconds(30);

// absl::Notification on std::mutex: the Debian abseil is not built with
// ThreadSanitizer, so its Mutex is invisible to TSan (scripts/tsan.sh), while
// std::mutex goes through the pthread calls TSan intercepts.
class Notification {
 public:
  void Notify() {
    // Notified under the lock: a waiter that wakes may destroy this object
    // as soon as the lock is free.
    std::lock_guard lock(mutex_);
    notified_ = true;
    changed_.notify_all();
  }
  bool HasBeenNotified() const {
    std::lock_guard lock(mutex_);
    return notified_;
  }
  bool WaitForNotificationWithTimeout(absl::Duration timeout) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, absl::ToChronoNanoseconds(timeout),
                             [this] { return notified_; });
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  bool notified_ = false;
};

// The answer of one asynchronous manager call, waited for.
template <typename T>
class PendingReply {
 public:
  Reply<T> callback() {
    return [this](absl::StatusOr<T> result) {
      {
        std::lock_guard lock(mutex_);
        result_ = std::move(result);
      }
      done_.Notify();
    };
  }
  bool done() const { return done_.HasBeenNotified(); }
  absl::StatusOr<T> Wait() {
    if (!done_.WaitForNotificationWithTimeout(kHangTimeout)) {
      ADD_FAILURE() << "call did not answer";
      return absl::DeadlineExceededError("test: no answer");
    }
    std::lock_guard lock(mutex_);
    return *result_;
  }

 private:
  std::mutex mutex_;
  std::optional<absl::StatusOr<T>> result_;
  Notification done_;
};

// Runs one asynchronous manager call and waits for its answer.
template <typename T>
absl::StatusOr<T> Await(const std::function<void(Reply<T>)>& start) {
  PendingReply<T> pending;
  start(pending.callback());
  return pending.Wait();
}

inline v1::UpdateBeliefRequest UpdateRequest(const std::string& name, int action,
                                             std::vector<double> observation,
                                             std::optional<int64_t> expected_step) {
  v1::UpdateBeliefRequest request;
  request.set_name(name);
  request.set_action(action);
  for (const double value : observation) request.add_observation(value);
  if (expected_step.has_value()) request.set_expected_step(*expected_step);
  return request;
}

}  // namespace rbplan::server::testing

#endif  // RBPLAN_TESTS_SERVER_MANAGER_TEST_UTIL_H_
