#include "server/store/durable_session_store.h"

#include <utility>

#include "absl/strings/str_cat.h"

namespace rbplan::server {

DurableSessionStore::DurableSessionStore(std::unique_ptr<SessionBackend> backend,
                                         SessionSnapshotCodec codec, std::function<void()> on_load)
    : backend_(std::move(backend)), codec_(std::move(codec)), on_load_(std::move(on_load)) {}

absl::Status DurableSessionStore::CreateWithin(std::shared_ptr<const SessionRecord> record,
                                               int64_t max_sessions) {
  const std::string& name = record->resource.name();
  if (absl::Status status = backend_->CreateWithin(name, codec_.Encode(*record), max_sessions);
      !status.ok()) {
    return status;
  }
  Remember(name, VersionedRecord{std::move(record), 1});
  return absl::OkStatus();
}

absl::StatusOr<VersionedRecord> DurableSessionStore::Get(absl::string_view name) const {
  absl::StatusOr<int64_t> version = backend_->Version(name);
  if (!version.ok()) {
    if (absl::IsNotFound(version.status())) Forget(name);
    return version.status();
  }
  {
    std::lock_guard lock(mutex_);
    auto it = decoded_.find(name);
    if (it != decoded_.end() && it->second.version == *version) return it->second;
  }
  // Written by another replica (or by an earlier run of this one): the
  // value and its version together, then decoded outside the lock.
  absl::StatusOr<VersionedBytes> stored = backend_->Read(name);
  if (!stored.ok()) {
    if (absl::IsNotFound(stored.status())) Forget(name);
    return stored.status();
  }
  absl::StatusOr<std::shared_ptr<const SessionRecord>> record = codec_.Decode(stored->bytes);
  if (!record.ok()) {
    // Named, so that an operator knows which session to delete.
    return absl::Status(record.status().code(),
                        absl::StrCat("session \"", name, "\": ", record.status().message()));
  }
  if ((*record)->resource.name() != name) {
    return absl::DataLossError(
        absl::StrCat("stored session is not usable: the value stored under \"", name,
                     "\" is session \"", (*record)->resource.name(), "\""));
  }
  VersionedRecord found{*std::move(record), stored->version};
  Remember(std::string(name), found);
  {
    std::lock_guard lock(mutex_);
    ++decodes_;
  }
  if (on_load_) on_load_();
  return found;
}

absl::StatusOr<VersionedRecord> DurableSessionStore::Peek(absl::string_view name) const {
  {
    std::lock_guard lock(mutex_);
    auto it = decoded_.find(name);
    if (it != decoded_.end()) return it->second;
  }
  return Get(name);
}

absl::StatusOr<int64_t> DurableSessionStore::Put(std::shared_ptr<const SessionRecord> record,
                                                 int64_t expected_version) {
  const std::string& name = record->resource.name();
  absl::StatusOr<int64_t> version = backend_->Write(name, codec_.Encode(*record), expected_version);
  if (!version.ok()) {
    // Whatever this process held of it is not the stored session any more.
    Forget(name);
    return version.status();
  }
  Remember(name, VersionedRecord{std::move(record), *version});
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
    absl::StatusOr<VersionedRecord> found = Get(name);
    // Deleted (or expired) between the two reads: not listed.
    if (absl::IsNotFound(found.status())) continue;
    if (!found.ok()) return found.status();
    page.records.push_back(std::move(found->record));
  }
  return page;
}

absl::StatusOr<int64_t> DurableSessionStore::Count() const { return backend_->Count(); }

int64_t DurableSessionStore::decodes() const {
  std::lock_guard lock(mutex_);
  return decodes_;
}

void DurableSessionStore::Remember(const std::string& name, VersionedRecord record) const {
  std::lock_guard lock(mutex_);
  VersionedRecord& slot = decoded_[name];
  // Two Gets of different versions may finish in either order: keep the
  // newer.
  if (record.version >= slot.version) slot = std::move(record);
}

void DurableSessionStore::Forget(absl::string_view name) const {
  std::lock_guard lock(mutex_);
  auto it = decoded_.find(name);
  if (it != decoded_.end()) decoded_.erase(it);
}

}  // namespace rbplan::server
