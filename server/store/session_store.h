#ifndef RBPLAN_SERVER_STORE_SESSION_STORE_H_
#define RBPLAN_SERVER_STORE_SESSION_STORE_H_

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "server/store/session_record.h"
#include "server/store/session_store_errors.h"

namespace rbplan::server {

// A stored record and the version it was read at.
struct VersionedRecord {
  std::shared_ptr<const SessionRecord> record;
  int64_t version = 0;
};

// What a listing gives of one session: all of its record but the belief,
// so that a durable store lists without rebuilding agents (a decode of the
// belief builds the model, a localization map's cost-to-go field among it).
struct ListedSession {
  v1::Session resource;
  SessionSettings settings;
  std::string owner;
};

struct SessionPage {
  std::vector<ListedSession> sessions;
  // True when sessions follow the last one returned.
  bool more = false;
};

// Where sessions live. Writes are versioned (optimistic concurrency): Put
// succeeds only against the version the writer read, so that a store shared
// by several replicas never loses or repeats a step. The in-memory store is
// the default; the durable ones (server/store: SQLite, Redis) implement the
// same interface, and a call returns only once its write is in the store.
// Any call of a durable store may fail with UNAVAILABLE when its engine
// cannot be reached (the message names the store); it then changed nothing
// that a later call could see half done. Implementations are thread-safe.
class SessionStore {
 public:
  virtual ~SessionStore() = default;

  // No limit on the number of sessions (CreateWithin).
  static constexpr int64_t kUnlimited = std::numeric_limits<int64_t>::max();

  // Stores a new session at version 1. ALREADY_EXISTS if the name is taken;
  // RESOURCE_EXHAUSTED (SessionLimitReached) if the store already holds
  // `max_sessions` sessions. The count and the write are one atomic step of
  // the engine, so that every process sharing the store sees one count:
  // replicas on one Redis refuse the (max_sessions + 1)-th session together.
  virtual absl::Status CreateWithin(std::shared_ptr<const SessionRecord> record,
                                    int64_t max_sessions) = 0;
  absl::Status Create(std::shared_ptr<const SessionRecord> record) {
    return CreateWithin(std::move(record), kUnlimited);
  }

  // NOT_FOUND if there is no such session.
  virtual absl::StatusOr<VersionedRecord> Get(absl::string_view name) const = 0;

  // A version of the session this process holds, perhaps not the newest
  // (another replica may have written since): enough for what never changes
  // in a session — its config, actions, observation size — which the server
  // checks before queueing a call. Get when it holds none. The default is
  // Get.
  virtual absl::StatusOr<VersionedRecord> Peek(absl::string_view name) const { return Get(name); }

  // Replaces the session if it is still at `expected_version`, and returns
  // the new version. ABORTED on a version mismatch (someone else wrote since
  // the read: re-read and retry), NOT_FOUND if it was deleted.
  virtual absl::StatusOr<int64_t> Put(std::shared_ptr<const SessionRecord> record,
                                      int64_t expected_version) = 0;

  // NOT_FOUND if there is no such session.
  virtual absl::Status Delete(absl::string_view name) = 0;

  // Up to `page_size` sessions whose names sort after `after_name` (empty:
  // from the start), in name order.
  virtual absl::StatusOr<SessionPage> List(int page_size, absl::string_view after_name) const = 0;

  virtual absl::StatusOr<int64_t> Count() const = 0;

  // OK when the store's engine answers now, else why not (UNAVAILABLE
  // naming the store). A store in this process's memory always answers.
  virtual absl::Status CheckReachable() const { return absl::OkStatus(); }

  // True when the store itself deletes sessions unused for the idle TTL
  // (Redis key expiry), so that no replica evicts a session another one is
  // using; the server's own evictor then stays off.
  virtual bool ExpiresIdleSessions() const { return false; }
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_STORE_SESSION_STORE_H_
