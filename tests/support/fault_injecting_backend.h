#ifndef RBPLAN_TESTS_SUPPORT_FAULT_INJECTING_BACKEND_H_
#define RBPLAN_TESTS_SUPPORT_FAULT_INJECTING_BACKEND_H_

// A SessionBackend for tests that injects faults into a real engine's
// operations on a schedule, as LevelDB's fault-injection environment does for
// files: the k-th next call of an operation fails before it is applied,
// fails after it was applied (the answer lost), is slow, or writes a torn or
// corrupted value and says it succeeded. Every other call goes to the engine
// it wraps (a SqliteSessionBackend in the tests), so that what the server
// reads back after a fault is what a real store would hold.

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "absl/time/time.h"
#include "server/store/session_backend.h"

namespace rbplan::testing {

class FaultInjectingBackend final : public server::SessionBackend {
 public:
  enum class Operation { kCreate, kVersion, kRead, kWrite, kDelete, kList, kCount };
  enum class Fault {
    // UNAVAILABLE, and the engine is not called: nothing applied.
    kFailBefore,
    // The engine applies the call, then UNAVAILABLE: the answer is lost.
    kFailAfter,
    // The call waits `slow_by`, then goes to the engine.
    kSlow,
    // Create or Write only: the engine stores the first half of the value and
    // the call reports success.
    kTear,
    // Create or Write only: the engine stores the value with one byte
    // flipped in its middle and the call reports success.
    kCorrupt,
  };

  explicit FaultInjectingBackend(std::unique_ptr<server::SessionBackend> engine,
                                 absl::Duration slow_by = absl::Milliseconds(200))
      : engine_(std::move(engine)), slow_by_(slow_by) {}

  // The `nth` next call (1: the very next) of `operation` meets `fault`.
  void Inject(Operation operation, int nth, Fault fault);
  // Faults injected and met so far.
  int faults_met() const;

  absl::Status CreateWithin(absl::string_view name, absl::string_view bytes,
                            int64_t max_sessions) override;
  absl::StatusOr<int64_t> Version(absl::string_view name) override;
  // Faults as Version's (Operation::kVersion).
  absl::StatusOr<server::ValueStamp> Stamp(absl::string_view name) override;
  absl::StatusOr<server::VersionedBytes> Read(absl::string_view name) override;
  absl::StatusOr<int64_t> Write(absl::string_view name, absl::string_view bytes,
                                int64_t expected_version) override;
  absl::Status Delete(absl::string_view name) override;
  absl::StatusOr<server::NamePage> List(int page_size, absl::string_view after_name) override;
  absl::StatusOr<int64_t> Count() override;
  std::string Describe() const override { return "fault-injecting " + engine_->Describe(); }

 private:
  // Counts the call; the fault it meets, if one is scheduled for it.
  std::optional<Fault> Next(Operation operation);
  // What a torn or corrupted write stores instead of `bytes`.
  static std::string Damaged(absl::string_view bytes, Fault fault);
  absl::Status Lost(absl::string_view what) const;

  const std::unique_ptr<server::SessionBackend> engine_;
  const absl::Duration slow_by_;
  mutable std::mutex mutex_;
  std::map<Operation, int> calls_ ABSL_GUARDED_BY(mutex_);
  // (operation, call number) → fault.
  std::map<std::pair<Operation, int>, Fault> schedule_ ABSL_GUARDED_BY(mutex_);
  int faults_met_ ABSL_GUARDED_BY(mutex_) = 0;
};

}  // namespace rbplan::testing

#endif  // RBPLAN_TESTS_SUPPORT_FAULT_INJECTING_BACKEND_H_
