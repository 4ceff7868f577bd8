#include "server/in_memory_session_store.h"

#include <utility>

#include "absl/strings/str_cat.h"

namespace rbplan::server {
namespace {

absl::Status NotFound(absl::string_view name) {
  return absl::NotFoundError(absl::StrCat("name: session \"", name, "\" not found"));
}

}  // namespace

absl::Status InMemorySessionStore::Create(std::shared_ptr<const SessionRecord> record) {
  const std::string& name = record->resource.name();
  std::lock_guard lock(mutex_);
  if (records_.count(name) > 0) {
    return absl::AlreadyExistsError(absl::StrCat("session \"", name, "\" already exists"));
  }
  records_.emplace(name, VersionedRecord{std::move(record), 1});
  return absl::OkStatus();
}

absl::StatusOr<VersionedRecord> InMemorySessionStore::Get(absl::string_view name) const {
  std::shared_lock lock(mutex_);
  auto it = records_.find(name);
  if (it == records_.end()) return NotFound(name);
  return it->second;
}

absl::StatusOr<int64_t> InMemorySessionStore::Put(std::shared_ptr<const SessionRecord> record,
                                                  int64_t expected_version) {
  const std::string& name = record->resource.name();
  std::lock_guard lock(mutex_);
  auto it = records_.find(name);
  if (it == records_.end()) return NotFound(name);
  if (it->second.version != expected_version) {
    return absl::AbortedError(
        absl::StrCat("session \"", name, "\" was modified concurrently (at version ",
                     it->second.version, ", expected ", expected_version, "); re-read and retry"));
  }
  it->second = VersionedRecord{std::move(record), expected_version + 1};
  return expected_version + 1;
}

absl::Status InMemorySessionStore::Delete(absl::string_view name) {
  std::lock_guard lock(mutex_);
  auto it = records_.find(name);
  if (it == records_.end()) return NotFound(name);
  records_.erase(it);
  return absl::OkStatus();
}

SessionPage InMemorySessionStore::List(int page_size, absl::string_view after_name) const {
  SessionPage page;
  std::shared_lock lock(mutex_);
  auto it = after_name.empty() ? records_.begin() : records_.upper_bound(after_name);
  for (; it != records_.end() && static_cast<int>(page.records.size()) < page_size; ++it) {
    page.records.push_back(it->second.record);
  }
  page.more = it != records_.end();
  return page;
}

int64_t InMemorySessionStore::Count() const {
  std::shared_lock lock(mutex_);
  return static_cast<int64_t>(records_.size());
}

}  // namespace rbplan::server
