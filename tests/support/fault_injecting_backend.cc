#include "tests/support/fault_injecting_backend.h"

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"

namespace rbplan::testing {

using server::NamePage;
using server::ValueStamp;
using server::VersionedBytes;

void FaultInjectingBackend::Inject(Operation operation, int nth, Fault fault) {
  std::lock_guard lock(mutex_);
  schedule_[{operation, calls_[operation] + nth}] = fault;
}

int FaultInjectingBackend::faults_met() const {
  std::lock_guard lock(mutex_);
  return faults_met_;
}

std::optional<FaultInjectingBackend::Fault> FaultInjectingBackend::Next(Operation operation) {
  std::optional<Fault> fault;
  {
    std::lock_guard lock(mutex_);
    const int call = ++calls_[operation];
    const auto it = schedule_.find({operation, call});
    if (it == schedule_.end()) return std::nullopt;
    fault = it->second;
    schedule_.erase(it);
    ++faults_met_;
  }
  if (*fault == Fault::kSlow) absl::SleepFor(slow_by_);
  return fault;
}

std::string FaultInjectingBackend::Damaged(absl::string_view bytes, Fault fault) {
  if (fault == Fault::kTear) return std::string(bytes.substr(0, bytes.size() / 2));
  std::string flipped(bytes);
  if (!flipped.empty()) flipped[flipped.size() / 2] ^= 0x5a;
  return flipped;
}

absl::Status FaultInjectingBackend::Lost(absl::string_view what) const {
  return absl::UnavailableError(
      absl::StrCat("session store ", Describe(), ": ", what, ": injected fault"));
}

absl::Status FaultInjectingBackend::CreateWithin(absl::string_view name, absl::string_view bytes,
                                                 int64_t max_sessions) {
  const std::optional<Fault> fault = Next(Operation::kCreate);
  if (fault == Fault::kFailBefore) return Lost("creating a session");
  if (fault == Fault::kTear || fault == Fault::kCorrupt) {
    return engine_->CreateWithin(name, Damaged(bytes, *fault), max_sessions);
  }
  absl::Status status = engine_->CreateWithin(name, bytes, max_sessions);
  if (fault == Fault::kFailAfter && status.ok()) return Lost("creating a session");
  return status;
}

absl::StatusOr<int64_t> FaultInjectingBackend::Version(absl::string_view name) {
  const std::optional<Fault> fault = Next(Operation::kVersion);
  if (fault == Fault::kFailBefore || fault == Fault::kFailAfter) return Lost("reading a version");
  return engine_->Version(name);
}

absl::StatusOr<ValueStamp> FaultInjectingBackend::Stamp(absl::string_view name) {
  const std::optional<Fault> fault = Next(Operation::kVersion);
  if (fault == Fault::kFailBefore || fault == Fault::kFailAfter) return Lost("reading a version");
  return engine_->Stamp(name);
}

absl::StatusOr<VersionedBytes> FaultInjectingBackend::Read(absl::string_view name) {
  const std::optional<Fault> fault = Next(Operation::kRead);
  if (fault == Fault::kFailBefore || fault == Fault::kFailAfter) return Lost("reading a session");
  return engine_->Read(name);
}

absl::StatusOr<int64_t> FaultInjectingBackend::Write(absl::string_view name,
                                                     absl::string_view bytes,
                                                     int64_t expected_version) {
  const std::optional<Fault> fault = Next(Operation::kWrite);
  if (fault == Fault::kFailBefore) return Lost("writing a session");
  if (fault == Fault::kTear || fault == Fault::kCorrupt) {
    return engine_->Write(name, Damaged(bytes, *fault), expected_version);
  }
  absl::StatusOr<int64_t> version = engine_->Write(name, bytes, expected_version);
  if (fault == Fault::kFailAfter && version.ok()) return Lost("writing a session");
  return version;
}

absl::Status FaultInjectingBackend::Delete(absl::string_view name) {
  const std::optional<Fault> fault = Next(Operation::kDelete);
  if (fault == Fault::kFailBefore) return Lost("deleting a session");
  absl::Status status = engine_->Delete(name);
  if (fault == Fault::kFailAfter && status.ok()) return Lost("deleting a session");
  return status;
}

absl::StatusOr<NamePage> FaultInjectingBackend::List(int page_size, absl::string_view after_name) {
  const std::optional<Fault> fault = Next(Operation::kList);
  if (fault == Fault::kFailBefore || fault == Fault::kFailAfter) return Lost("listing sessions");
  return engine_->List(page_size, after_name);
}

absl::StatusOr<int64_t> FaultInjectingBackend::Count() {
  const std::optional<Fault> fault = Next(Operation::kCount);
  if (fault == Fault::kFailBefore || fault == Fault::kFailAfter) return Lost("counting sessions");
  return engine_->Count();
}

}  // namespace rbplan::testing
