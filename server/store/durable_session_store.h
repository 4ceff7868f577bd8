#ifndef RBPLAN_SERVER_STORE_DURABLE_SESSION_STORE_H_
#define RBPLAN_SERVER_STORE_DURABLE_SESSION_STORE_H_

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "absl/base/thread_annotations.h"
#include "server/store/session_store.h"
#include "server/store/session_backend.h"
#include "server/store/session_snapshot_codec.h"

namespace rbplan::server {

// A SessionStore whose sessions live in a durable engine (SQLite, Redis):
// every Create and Put is encoded and committed there before it returns, so
// an acknowledged step survives the process. Decoded records are kept in
// memory by version: a Get asks the engine for the current version only and
// decodes again only when another replica wrote since (or this process has
// not seen the session yet), so a session that stays on one replica costs a
// version read per use, not a decode.
class DurableSessionStore final : public SessionStore {
 public:
  // `on_load` (may be empty) is called after each decode of a stored value.
  DurableSessionStore(std::unique_ptr<SessionBackend> backend, SessionSnapshotCodec codec,
                      std::function<void()> on_load = nullptr);

  absl::Status CreateWithin(std::shared_ptr<const SessionRecord> record,
                            int64_t max_sessions) override;
  absl::StatusOr<VersionedRecord> Get(absl::string_view name) const override;
  // The decoded record held, without asking the engine.
  absl::StatusOr<VersionedRecord> Peek(absl::string_view name) const override;
  absl::StatusOr<int64_t> Put(std::shared_ptr<const SessionRecord> record,
                              int64_t expected_version) override;
  absl::Status Delete(absl::string_view name) override;
  absl::StatusOr<SessionPage> List(int page_size, absl::string_view after_name) const override;
  absl::StatusOr<int64_t> Count() const override;
  bool ExpiresIdleSessions() const override { return backend_->ExpiresIdleValues(); }

  // How many Gets decoded a stored value (for tests and metrics).
  int64_t decodes() const;

 private:
  void Remember(const std::string& name, VersionedRecord record) const;
  void Forget(absl::string_view name) const;

  const std::unique_ptr<SessionBackend> backend_;
  const SessionSnapshotCodec codec_;
  const std::function<void()> on_load_;
  mutable std::mutex mutex_;
  // The last version of each session this process wrote or read.
  mutable std::map<std::string, VersionedRecord, std::less<>> decoded_ ABSL_GUARDED_BY(mutex_);
  mutable int64_t decodes_ ABSL_GUARDED_BY(mutex_) = 0;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_STORE_DURABLE_SESSION_STORE_H_
