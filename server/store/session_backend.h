#ifndef RBPLAN_SERVER_STORE_SESSION_BACKEND_H_
#define RBPLAN_SERVER_STORE_SESSION_BACKEND_H_

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace rbplan::server {

// A stored value and its version.
struct VersionedBytes {
  std::string bytes;
  int64_t version = 0;
};

// What tells one stored value from another under the same name.
struct ValueStamp {
  int64_t version = 0;
  // CRC32C of the value's bytes, from an engine that can give one version
  // out twice: a Redis master that fails over before its replica has a
  // write loses it, and the next write takes the lost one's version
  // (docs/SCALING.md, What a Redis failover loses). Absent where the version
  // alone names the value (SQLite never reuses one; a Redis value written
  // before the checksum was kept).
  std::optional<uint32_t> checksum;
};

struct NamePage {
  std::vector<std::string> names;
  // True when names follow the last one returned.
  bool more = false;
};

// A durable engine's side of a session store: named values with a version,
// written by compare-and-set. It knows nothing of sessions; the
// DurableSessionStore encodes them (SessionSnapshotCodec) and keeps the
// decoded ones. Every call returns once the engine has done it (a write is
// committed before Create or Put returns) or fails: UNAVAILABLE when the
// engine cannot be reached, naming the store and the engine's error; the
// errors of session_store.h otherwise. Implementations are thread-safe and
// reconnect by themselves.
class SessionBackend {
 public:
  virtual ~SessionBackend() = default;

  // Stores `bytes` under `name` at version 1; ALREADY_EXISTS if taken;
  // RESOURCE_EXHAUSTED (SessionLimitReached) when the engine already holds
  // `max_sessions` values, counted and written in one atomic step of the
  // engine (SessionStore::CreateWithin).
  virtual absl::Status CreateWithin(absl::string_view name, absl::string_view bytes,
                                    int64_t max_sessions) = 0;
  absl::Status Create(absl::string_view name, absl::string_view bytes) {
    return CreateWithin(name, bytes, std::numeric_limits<int64_t>::max());
  }
  // The current version; NOT_FOUND when there is none. Cheap: called before
  // every use, so that a replica sees another one's writes.
  virtual absl::StatusOr<int64_t> Version(absl::string_view name) = 0;
  // The version and, where the engine keeps one, the value's checksum:
  // what a holder of a decoded copy compares before trusting it. As cheap
  // as Version; by default, Version alone.
  virtual absl::StatusOr<ValueStamp> Stamp(absl::string_view name) {
    absl::StatusOr<int64_t> version = Version(name);
    if (!version.ok()) return version.status();
    return ValueStamp{*version, std::nullopt};
  }
  // The value and its version, read together.
  virtual absl::StatusOr<VersionedBytes> Read(absl::string_view name) = 0;
  // Replaces the value if it is still at `expected_version`, atomically on
  // the engine's side, and returns the new version (expected + 1). ABORTED
  // when it is not, NOT_FOUND when it is gone; nothing is written then.
  virtual absl::StatusOr<int64_t> Write(absl::string_view name, absl::string_view bytes,
                                        int64_t expected_version) = 0;
  virtual absl::Status Delete(absl::string_view name) = 0;
  // Up to `page_size` names after `after_name` (empty: from the start), in
  // byte order.
  virtual absl::StatusOr<NamePage> List(int page_size, absl::string_view after_name) = 0;
  virtual absl::StatusOr<int64_t> Count() = 0;
  // OK when the engine answers a read now, else why not (UNAVAILABLE
  // naming the store): the question of the server's reachability probe
  // (store_reachability_probe.h). A read of a name no session can have,
  // through the same connections, log-in and scripts as every call.
  absl::Status CheckReachable() {
    const absl::StatusOr<int64_t> version = Version(kReachabilityProbeName);
    if (version.ok() || absl::IsNotFound(version.status())) return absl::OkStatus();
    return version.status();
  }
  // Session names are "sessions/{id}" (wire/session_name.h); this is none.
  static constexpr absl::string_view kReachabilityProbeName = "\x01reachable?";

  // True when the engine deletes a value unused for the idle TTL itself.
  virtual bool ExpiresIdleValues() const { return false; }
  // "sqlite:/var/lib/rbplan/sessions.db", for messages and logs.
  virtual std::string Describe() const = 0;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_STORE_SESSION_BACKEND_H_
