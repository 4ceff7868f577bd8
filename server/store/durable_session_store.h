#ifndef RBPLAN_SERVER_STORE_DURABLE_SESSION_STORE_H_
#define RBPLAN_SERVER_STORE_DURABLE_SESSION_STORE_H_

#include <cstdint>
#include <functional>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "absl/base/thread_annotations.h"
#include "server/store/session_store.h"
#include "server/store/session_backend.h"
#include "server/store/session_snapshot_codec.h"

namespace rbplan::server {

// What a durable store tells its owner (the metrics); each may be empty.
struct DurableStoreObserver {
  // A stored value was read and decoded.
  std::function<void()> on_load;
  // The decoded cache changed: the memory of the sessions it holds
  // (DurableSessionStore::cached_bytes).
  std::function<void(int64_t bytes)> on_cache_bytes;
  // A decoded session was dropped to keep the cache within its bound.
  std::function<void()> on_cache_eviction;
};

// A SessionStore whose sessions live in a durable engine (SQLite, Redis):
// every Create and Put is encoded and committed there before it returns, so
// an acknowledged step survives the process. Decoded records are kept in
// memory by version: a Get asks the engine for the current version only and
// decodes again only when another replica wrote since (or this process has
// not seen the session yet), so a session that stays on one replica costs a
// version read per use, not a decode.
//
// The decoded records are bounded: the memory they hold, as
// EstimateAgentMemory tells it (the particles and a fixed allowance per
// session, each map's cost-to-go field once however many cached sessions
// share it), is at most `max_cached_bytes`, the least recently used dropped
// first (the one just used always stays). A dropped session costs a decode
// at its next use, nothing else: the store, not the cache, holds the truth.
class DurableSessionStore final : public SessionStore {
 public:
  // 1 GiB: some 10,000 sessions of the default RBPF-100 by the estimate
  // (about 100 KiB each; 22 KiB measured, docs/PERFORMANCE.md).
  static constexpr int64_t kDefaultMaxCachedBytes = int64_t{1} << 30;

  // `max_cached_bytes` <= 0: no bound.
  DurableSessionStore(std::unique_ptr<SessionBackend> backend, SessionSnapshotCodec codec,
                      DurableStoreObserver observer = {},
                      int64_t max_cached_bytes = kDefaultMaxCachedBytes);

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
  absl::Status CheckReachable() const override { return backend_->CheckReachable(); }
  bool ExpiresIdleSessions() const override { return backend_->ExpiresIdleValues(); }

  // How many Gets decoded a stored value (for tests and metrics).
  int64_t decodes() const;
  // The decoded sessions held, and their memory (AgentMemoryLedger).
  int64_t cached_sessions() const;
  int64_t cached_bytes() const;

 private:
  struct Cached {
    VersionedRecord record;
    AgentMemoryEstimate memory;
    uint32_t checksum = 0;  // CRC32C of the stored bytes (ValueStamp::checksum)
    std::list<std::string>::iterator recency;  // in recency_
  };

  // Holds `record` (stored as `stored`) as the most recently used, unless a
  // newer version is held; then drops the least recently used over the
  // bound.
  void Remember(const std::string& name, VersionedRecord record, absl::string_view stored) const;
  void Forget(absl::string_view name) const;
  // The held record, marked as just used.
  // What a Get compares and returns of a held copy: not its memory
  // estimate, whose table key is a heap string not worth copying per call.
  struct Held {
    VersionedRecord record;
    uint32_t checksum = 0;
  };
  std::optional<Held> Lookup(absl::string_view name) const;
  void ForgetLocked(std::map<std::string, Cached, std::less<>>::iterator it) const
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);
  void ReportSize() const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);

  const std::unique_ptr<SessionBackend> backend_;
  const SessionSnapshotCodec codec_;
  const DurableStoreObserver observer_;
  const int64_t max_cached_bytes_;
  mutable std::mutex mutex_;
  // The last version of each session this process wrote or read.
  mutable std::map<std::string, Cached, std::less<>> decoded_ ABSL_GUARDED_BY(mutex_);
  // Names by use, most recent first.
  mutable std::list<std::string> recency_ ABSL_GUARDED_BY(mutex_);
  mutable AgentMemoryLedger cached_memory_ ABSL_GUARDED_BY(mutex_);
  mutable int64_t decodes_ ABSL_GUARDED_BY(mutex_) = 0;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_STORE_DURABLE_SESSION_STORE_H_
