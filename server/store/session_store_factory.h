#ifndef RBPLAN_SERVER_STORE_SESSION_STORE_FACTORY_H_
#define RBPLAN_SERVER_STORE_SESSION_STORE_FACTORY_H_

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <variant>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "server/store/durable_session_store.h"
#include "server/store/session_store.h"
#include "server/store/redis_session_backend.h"
#include "server/store/session_snapshot_codec.h"
#include "server/store/sqlite_session_backend.h"

namespace rbplan::server {

// Where the server keeps its sessions (--store and the flags beside it).
struct StoreOptions {
  // "memory" (the default: nothing to set up, nothing survives a restart),
  // "sqlite:PATH" (one node, durable) or Redis (shared by replicas, durable
  // as Redis is configured to be): "redis://[USER@]HOST[:PORT][/DB]",
  // "rediss://..." over TLS, "redis-sentinel://[USER@]H1[:P1],H2[:P2]/MASTER[/DB]"
  // behind Sentinels ("rediss-sentinel://..." over TLS).
  std::string store = "memory";
  // Redis only: the AUTH password is the first line of this file
  // (--store-password-file), which must not be readable by group or others;
  // else `password_from_environment` ($RBPLAN_STORE_PASSWORD) when set.
  std::string redis_password_file;
  std::optional<std::string> password_from_environment;
  // Redis over TLS only (--store-tls-ca, --store-tls-cert, --store-tls-key,
  // --store-tls-server-name).
  RedisTlsOptions redis_tls;
  // Redis only: replicas a write must reach before it is acknowledged, and
  // how long to wait for them (--store-wait-replicas, --store-wait-timeout).
  int redis_wait_replicas = 0;
  absl::Duration redis_wait_timeout = absl::Seconds(1);
  // Redis only: every key starts with it (--store-key-prefix).
  std::string redis_key_prefix = "rbplan:";
  // Redis only: connecting and each command (--store-timeout).
  absl::Duration redis_timeout = absl::Seconds(2);
  // SQLite only: fsync every commit (--store-sync; see SqliteOptions).
  bool sqlite_sync_every_commit = true;
  // SQLite and Redis: the decoded sessions a replica keeps, in stored bytes
  // (--store-cache-mib; DurableSessionStore). <= 0: no bound.
  int64_t decoded_cache_bytes = DurableSessionStore::kDefaultMaxCachedBytes;
  // How often the server asks the store whether it answers
  // (--store-health-interval; StoreReachabilityProbe): health is NOT_SERVING
  // while it does not. Zero: never asked.
  absl::Duration health_check_interval = absl::Seconds(1);

  // OK, or INVALID_ARGUMENT naming the flag and the reason.
  absl::Status Validate() const;
};

struct MemoryStoreSpec {};
// --store parsed.
using StoreSpec = std::variant<MemoryStoreSpec, SqliteOptions, RedisOptions>;

// "memory", "sqlite:PATH" or a Redis form (StoreOptions::store; the port
// defaults to 6379, a Sentinel's to 26379, the database to 0; a host may be
// an IPv6 literal in brackets), with the options' other fields filled in
// (the password read from its file or the environment); INVALID_ARGUMENT
// naming the flag and the form expected otherwise.
absl::StatusOr<StoreSpec> ParseStoreSpec(const StoreOptions& options,
                                         absl::Duration session_idle_ttl);

// The store `options` name, opened: a durable store is connected (its file
// opened, its Redis answering) before the server starts, so that a wrong
// path or address is an error at start, not at the first session.
// `restorer` rebuilds the agents of stored sessions; `limits` are what a
// stored session's config must fit; `session_idle_ttl` is --session-idle-ttl
// (a Redis store expires idle sessions itself); `observer` hears of the
// sessions a durable store reads whole and of its decoded cache
// (DurableSessionStore).
absl::StatusOr<std::shared_ptr<SessionStore>> OpenSessionStore(
    const StoreOptions& options, const ConfigLimits& limits, absl::Duration session_idle_ttl,
    AgentRestorer restorer,
    DurableStoreObserver observer = {});

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_STORE_SESSION_STORE_FACTORY_H_
