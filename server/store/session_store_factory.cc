#include "server/store/session_store_factory.h"

#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "server/store/in_memory_session_store.h"
#include "server/store/durable_session_store.h"

namespace rbplan::server {
namespace {

constexpr char kForms[] = "memory, sqlite:PATH or redis://HOST:PORT[/DB]";

absl::Status BadStore(absl::string_view store, absl::string_view why) {
  return absl::InvalidArgumentError(
      absl::StrCat("--store: ", why, " in \"", store, "\" (use ", kForms, ")"));
}

absl::StatusOr<RedisOptions> ParseRedisAddress(absl::string_view store, absl::string_view rest) {
  RedisOptions redis;
  // HOST[:PORT][/DB]
  absl::string_view address = rest;
  if (const size_t slash = rest.find('/'); slash != absl::string_view::npos) {
    address = rest.substr(0, slash);
    const absl::string_view database = rest.substr(slash + 1);
    if (!absl::SimpleAtoi(database, &redis.database) || redis.database < 0) {
      return BadStore(store, "the database must be a number >= 0");
    }
  }
  absl::string_view host = address;
  absl::string_view port;
  if (absl::StartsWith(address, "[")) {
    const size_t close = address.find(']');
    if (close == absl::string_view::npos) return BadStore(store, "an IPv6 host needs its ']'");
    host = address.substr(1, close - 1);
    const absl::string_view after = address.substr(close + 1);
    if (!after.empty()) {
      if (!absl::StartsWith(after, ":")) return BadStore(store, "']' must be followed by ':PORT'");
      port = after.substr(1);
    }
  } else if (const size_t colon = address.rfind(':'); colon != absl::string_view::npos) {
    host = address.substr(0, colon);
    port = address.substr(colon + 1);
  }
  if (host.empty()) return BadStore(store, "the Redis host is missing");
  redis.host = std::string(host);
  if (!port.empty() && (!absl::SimpleAtoi(port, &redis.port) || redis.port < 1 ||
                        redis.port > 65535)) {
    return BadStore(store, "the port must be a number in [1, 65535]");
  }
  return redis;
}

}  // namespace

absl::Status StoreOptions::Validate() const {
  if (absl::StatusOr<StoreSpec> spec = ParseStoreSpec(*this, absl::ZeroDuration()); !spec.ok()) {
    return spec.status();
  }
  if (redis_timeout <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("--store-timeout: must be > 0");
  }
  return absl::OkStatus();
}

absl::StatusOr<StoreSpec> ParseStoreSpec(const StoreOptions& options,
                                         absl::Duration session_idle_ttl) {
  const absl::string_view store = options.store;
  if (store == "memory") return MemoryStoreSpec{};
  if (absl::StartsWith(store, "sqlite:")) {
    SqliteOptions sqlite;
    sqlite.path = std::string(store.substr(7));
    if (sqlite.path.empty()) return BadStore(store, "the database file's path is missing");
    sqlite.sync_every_commit = options.sqlite_sync_every_commit;
    return sqlite;
  }
  if (absl::StartsWith(store, "redis://")) {
    absl::StatusOr<RedisOptions> redis = ParseRedisAddress(store, store.substr(8));
    if (!redis.ok()) return redis.status();
    if (options.redis_key_prefix.empty()) {
      return absl::InvalidArgumentError(
          "--store-key-prefix: must not be empty (it keeps rbplan's keys apart from others)");
    }
    redis->key_prefix = options.redis_key_prefix;
    redis->timeout = options.redis_timeout;
    redis->idle_ttl = session_idle_ttl;
    return *std::move(redis);
  }
  return BadStore(store, "unknown store");
}

absl::StatusOr<std::shared_ptr<SessionStore>> OpenSessionStore(
    const StoreOptions& options, const ConfigLimits& limits, absl::Duration session_idle_ttl,
    AgentRestorer restorer,
    std::function<void()> on_load) {
  absl::StatusOr<StoreSpec> spec = ParseStoreSpec(options, session_idle_ttl);
  if (!spec.ok()) return spec.status();
  std::unique_ptr<SessionBackend> backend;
  if (std::holds_alternative<MemoryStoreSpec>(*spec)) {
    return std::make_shared<InMemorySessionStore>();
  } else if (const auto* sqlite = std::get_if<SqliteOptions>(&*spec)) {
    absl::StatusOr<std::unique_ptr<SqliteSessionBackend>> opened =
        SqliteSessionBackend::Open(*sqlite);
    if (!opened.ok()) return opened.status();
    backend = *std::move(opened);
  } else {
    absl::StatusOr<std::unique_ptr<RedisSessionBackend>> connected =
        RedisSessionBackend::Connect(std::get<RedisOptions>(*spec));
    if (!connected.ok()) return connected.status();
    backend = *std::move(connected);
  }
  return std::make_shared<DurableSessionStore>(
      std::move(backend), SessionSnapshotCodec(limits, std::move(restorer)), std::move(on_load));
}

}  // namespace rbplan::server
