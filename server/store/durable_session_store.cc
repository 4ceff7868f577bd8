#include "server/store/durable_session_store.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "server/store/crc32c.h"

namespace rbplan::server {
namespace {

// A decode's refusal, named, so that an operator knows which session to
// delete.
absl::Status Named(absl::string_view name, const absl::Status& status) {
  return absl::Status(status.code(), absl::StrCat("session \"", name, "\": ", status.message()));
}

// DATA_LOSS unless the value stored under `name` is that session's.
absl::Status CheckStoredUnder(absl::string_view name, absl::string_view decoded_name) {
  if (decoded_name == name) return absl::OkStatus();
  return absl::DataLossError(absl::StrCat("stored session is not usable: the value stored under \"",
                                          name, "\" is session \"", decoded_name, "\""));
}

}  // namespace

DurableSessionStore::DurableSessionStore(std::unique_ptr<SessionBackend> backend,
                                         SessionSnapshotCodec codec,
                                         DurableStoreObserver observer, int64_t max_cached_bytes)
    : backend_(std::move(backend)),
      codec_(std::move(codec)),
      observer_(std::move(observer)),
      max_cached_bytes_(max_cached_bytes) {}

absl::Status DurableSessionStore::CreateWithin(std::shared_ptr<const SessionRecord> record,
                                               int64_t max_sessions) {
  const std::string& name = record->resource.name();
  const std::string encoded = codec_.Encode(*record);
  if (absl::Status status = backend_->CreateWithin(name, encoded, max_sessions); !status.ok()) {
    return status;
  }
  Remember(name, VersionedRecord{std::move(record), 1}, encoded);
  return absl::OkStatus();
}

absl::StatusOr<VersionedRecord> DurableSessionStore::Get(absl::string_view name) const {
  absl::StatusOr<ValueStamp> stamp = backend_->Stamp(name);
  if (!stamp.ok()) {
    if (absl::IsNotFound(stamp.status())) Forget(name);
    return stamp.status();
  }
  // The held copy is the stored value only if the version is the same and,
  // where the engine keeps one, so is the checksum: after a Redis failover
  // lost a write, another replica's next write takes the lost one's version
  // with other bytes, and this copy is the lost one.
  if (std::optional<Held> held = Lookup(name);
      held.has_value() && held->record.version == stamp->version &&
      (!stamp->checksum.has_value() || *stamp->checksum == held->checksum)) {
    return std::move(held->record);
  }
  // Written by another replica (or by an earlier run of this one): the
  // value and its version together, then decoded outside the lock.
  absl::StatusOr<VersionedBytes> stored = backend_->Read(name);
  if (!stored.ok()) {
    if (absl::IsNotFound(stored.status())) Forget(name);
    return stored.status();
  }
  absl::StatusOr<std::shared_ptr<const SessionRecord>> record = codec_.Decode(stored->bytes);
  if (!record.ok()) return Named(name, record.status());
  if (absl::Status same = CheckStoredUnder(name, (*record)->resource.name()); !same.ok()) {
    return same;
  }
  VersionedRecord found{*std::move(record), stored->version};
  Remember(std::string(name), found, stored->bytes);
  {
    std::lock_guard lock(mutex_);
    ++decodes_;
  }
  if (observer_.on_load) observer_.on_load();
  return found;
}

absl::StatusOr<VersionedRecord> DurableSessionStore::Peek(absl::string_view name) const {
  if (std::optional<Held> held = Lookup(name); held.has_value()) {
    return std::move(held->record);
  }
  return Get(name);
}

absl::StatusOr<int64_t> DurableSessionStore::Put(std::shared_ptr<const SessionRecord> record,
                                                 int64_t expected_version) {
  const std::string& name = record->resource.name();
  const std::string encoded = codec_.Encode(*record);
  absl::StatusOr<int64_t> version = backend_->Write(name, encoded, expected_version);
  if (!version.ok()) {
    // Whatever this process held of it is not the stored session any more.
    Forget(name);
    return version.status();
  }
  Remember(name, VersionedRecord{std::move(record), *version}, encoded);
  return version;
}

absl::Status DurableSessionStore::Delete(absl::string_view name) {
  absl::Status status = backend_->Delete(name);
  if (status.ok() || absl::IsNotFound(status)) Forget(name);
  return status;
}

absl::StatusOr<SessionPage> DurableSessionStore::List(int page_size,
                                                      absl::string_view after_name) const {
  absl::StatusOr<NamePage> names = backend_->List(page_size, after_name);
  if (!names.ok()) return names.status();
  SessionPage page;
  page.more = names->more;
  for (const std::string& name : names->names) {
    // The stored value as it is now, decoded but for its belief: a listing
    // (ListSessions, a replica's start counting what the store holds)
    // neither rebuilds agents nor fills the decoded cache.
    absl::StatusOr<VersionedBytes> stored = backend_->Read(name);
    // Deleted (or expired) between the two reads: not listed.
    if (absl::IsNotFound(stored.status())) continue;
    if (!stored.ok()) return stored.status();
    absl::StatusOr<ListedSession> listed = codec_.DecodeListing(stored->bytes);
    if (!listed.ok()) return Named(name, listed.status());
    if (absl::Status same = CheckStoredUnder(name, listed->resource.name()); !same.ok()) {
      return same;
    }
    page.sessions.push_back(*std::move(listed));
  }
  return page;
}

absl::StatusOr<int64_t> DurableSessionStore::Count() const { return backend_->Count(); }

int64_t DurableSessionStore::decodes() const {
  std::lock_guard lock(mutex_);
  return decodes_;
}

int64_t DurableSessionStore::cached_sessions() const {
  std::lock_guard lock(mutex_);
  return static_cast<int64_t>(decoded_.size());
}

int64_t DurableSessionStore::cached_bytes() const {
  std::lock_guard lock(mutex_);
  return cached_memory_.bytes();
}

std::optional<DurableSessionStore::Held> DurableSessionStore::Lookup(
    absl::string_view name) const {
  std::lock_guard lock(mutex_);
  auto it = decoded_.find(name);
  if (it == decoded_.end()) return std::nullopt;
  recency_.splice(recency_.begin(), recency_, it->second.recency);
  return Held{it->second.record, it->second.checksum};
}

void DurableSessionStore::Remember(const std::string& name, VersionedRecord record,
                                   absl::string_view stored) const {
  const uint32_t checksum = Crc32c(stored);
  std::lock_guard lock(mutex_);
  auto it = decoded_.find(name);
  if (it == decoded_.end()) {
    AgentMemoryEstimate memory = EstimateAgentMemory(record.record->settings.agent);
    cached_memory_.Add(memory);
    recency_.push_front(name);
    it = decoded_
             .emplace(name, Cached{std::move(record), std::move(memory), checksum, recency_.begin()})
             .first;
  } else {
    recency_.splice(recency_.begin(), recency_, it->second.recency);
    // Two Gets of different versions may finish in either order: keep the
    // newer (or, at one version, the one read last: a version given out
    // twice is newer in the engine). A session's config, and so its
    // memory, never changes.
    if (record.version >= it->second.record.version) {
      it->second.record = std::move(record);
      it->second.checksum = checksum;
    }
  }
  while (max_cached_bytes_ > 0 && cached_memory_.bytes() > max_cached_bytes_ &&
         decoded_.size() > 1) {
    ForgetLocked(decoded_.find(recency_.back()));
    if (observer_.on_cache_eviction) observer_.on_cache_eviction();
  }
  ReportSize();
}

void DurableSessionStore::Forget(absl::string_view name) const {
  std::lock_guard lock(mutex_);
  auto it = decoded_.find(name);
  if (it == decoded_.end()) return;
  ForgetLocked(it);
  ReportSize();
}

void DurableSessionStore::ForgetLocked(
    std::map<std::string, Cached, std::less<>>::iterator it) const {
  cached_memory_.Remove(it->second.memory);
  recency_.erase(it->second.recency);
  decoded_.erase(it);
}

void DurableSessionStore::ReportSize() const {
  if (observer_.on_cache_bytes) observer_.on_cache_bytes(cached_memory_.bytes());
}

}  // namespace rbplan::server
