#ifndef RBPLAN_SERVER_STORE_SESSION_STORE_FACTORY_H_
#define RBPLAN_SERVER_STORE_SESSION_STORE_FACTORY_H_

#include <functional>
#include <memory>
#include <string>
#include <variant>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "server/store/session_store.h"
#include "server/store/redis_session_backend.h"
#include "server/store/session_snapshot_codec.h"
#include "server/store/sqlite_session_backend.h"

namespace rbplan::server {

// Where the server keeps its sessions (--store and the flags beside it).
struct StoreOptions {
  // "memory" (the default: nothing to set up, nothing survives a restart),
  // "sqlite:PATH" (one node, durable) or "redis://HOST:PORT[/DB]" (shared by
  // replicas, durable as Redis is configured to be).
  std::string store = "memory";
  // Redis only: every key starts with it (--store-key-prefix).
  std::string redis_key_prefix = "rbplan:";
  // Redis only: connecting and each command (--store-timeout).
  absl::Duration redis_timeout = absl::Seconds(2);
  // SQLite only: fsync every commit (--store-sync; see SqliteOptions).
  bool sqlite_sync_every_commit = true;

  // OK, or INVALID_ARGUMENT naming the flag and the reason.
  absl::Status Validate() const;
};

struct MemoryStoreSpec {};
// --store parsed.
using StoreSpec = std::variant<MemoryStoreSpec, SqliteOptions, RedisOptions>;

// "memory", "sqlite:PATH" or "redis://HOST:PORT[/DB]" (the port defaults to
// 6379, the database to 0; HOST may be an IPv6 literal in brackets), with
// the options' other fields filled in; INVALID_ARGUMENT naming --store and
// the form expected otherwise.
absl::StatusOr<StoreSpec> ParseStoreSpec(const StoreOptions& options,
                                         absl::Duration session_idle_ttl);

// The store `options` name, opened: a durable store is connected (its file
// opened, its Redis answering) before the server starts, so that a wrong
// path or address is an error at start, not at the first session.
// `restorer` rebuilds the agents of stored sessions; `limits` are what a
// stored session's config must fit; `session_idle_ttl` is --session-idle-ttl
// (a Redis store expires idle sessions itself); `on_load` (may be empty) is called for
// each session a durable store reads whole (DurableSessionStore).
absl::StatusOr<std::shared_ptr<SessionStore>> OpenSessionStore(
    const StoreOptions& options, const ConfigLimits& limits, absl::Duration session_idle_ttl,
    AgentRestorer restorer,
    std::function<void()> on_load = nullptr);

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_STORE_SESSION_STORE_FACTORY_H_
