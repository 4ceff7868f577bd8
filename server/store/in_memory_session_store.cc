#include "server/store/in_memory_session_store.h"

#include <utility>

namespace rbplan::server {

absl::Status InMemorySessionStore::CreateWithin(std::shared_ptr<const SessionRecord> record,
                                                int64_t max_sessions) {
  const std::string& name = record->resource.name();
  std::lock_guard lock(mutex_);
  if (records_.count(name) > 0) {
    return SessionAlreadyExists(name);
  }
  if (static_cast<int64_t>(records_.size()) >= max_sessions) {
    return SessionLimitReached(max_sessions);
  }
  records_.emplace(name, VersionedRecord{std::move(record), 1});
  return absl::OkStatus();
}

absl::StatusOr<VersionedRecord> InMemorySessionStore::Get(absl::string_view name) const {
  std::shared_lock lock(mutex_);
  auto it = records_.find(name);
  if (it == records_.end()) return SessionNotFound(name);
  return it->second;
}

absl::StatusOr<int64_t> InMemorySessionStore::Put(std::shared_ptr<const SessionRecord> record,
                                                  int64_t expected_version) {
  const std::string& name = record->resource.name();
  std::lock_guard lock(mutex_);
  auto it = records_.find(name);
  if (it == records_.end()) return SessionNotFound(name);
  if (it->second.version != expected_version) {
    return SessionModifiedConcurrently(name, it->second.version, expected_version);
  }
  it->second = VersionedRecord{std::move(record), expected_version + 1};
  return expected_version + 1;
}

absl::Status InMemorySessionStore::Delete(absl::string_view name) {
  std::lock_guard lock(mutex_);
  auto it = records_.find(name);
  if (it == records_.end()) return SessionNotFound(name);
  records_.erase(it);
  return absl::OkStatus();
}

absl::StatusOr<SessionPage> InMemorySessionStore::List(int page_size,
                                                       absl::string_view after_name) const {
  SessionPage page;
  std::shared_lock lock(mutex_);
  auto it = after_name.empty() ? records_.begin() : records_.upper_bound(after_name);
  for (; it != records_.end() && static_cast<int>(page.sessions.size()) < page_size; ++it) {
    const SessionRecord& record = *it->second.record;
    page.sessions.push_back(ListedSession{record.resource, record.settings, record.owner});
  }
  page.more = it != records_.end();
  return page;
}

absl::StatusOr<int64_t> InMemorySessionStore::Count() const {
  std::shared_lock lock(mutex_);
  return static_cast<int64_t>(records_.size());
}

}  // namespace rbplan::server
