#include "server/store/session_store_factory.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <utility>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "server/store/in_memory_session_store.h"
#include "server/store/durable_session_store.h"

namespace rbplan::server {
namespace {

constexpr char kForms[] =
    "memory, sqlite:PATH, redis[s]://[USER@]HOST[:PORT][/DB] or "
    "redis[s]-sentinel://[USER@]HOST[:PORT],.../MASTER[/DB]";

absl::Status BadStore(absl::string_view store, absl::string_view why) {
  return absl::InvalidArgumentError(
      absl::StrCat("--store: ", why, " in \"", store, "\" (use ", kForms, ")"));
}

// HOST[:PORT] (HOST may be an IPv6 literal in brackets).
absl::StatusOr<RedisEndpoint> ParseEndpoint(absl::string_view store, absl::string_view address,
                                            int default_port) {
  RedisEndpoint endpoint;
  endpoint.port = default_port;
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
  if (host.empty()) return BadStore(store, "a Redis host is missing");
  endpoint.host = std::string(host);
  if (!port.empty() && (!absl::SimpleAtoi(port, &endpoint.port) || endpoint.port < 1 ||
                        endpoint.port > 65535)) {
    return BadStore(store, "the port must be a number in [1, 65535]");
  }
  return endpoint;
}

absl::Status ParseDatabase(absl::string_view store, absl::string_view database,
                           RedisOptions* redis) {
  if (!absl::SimpleAtoi(database, &redis->database) || redis->database < 0) {
    return BadStore(store, "the database must be a number >= 0");
  }
  return absl::OkStatus();
}

// After the scheme: [USER@]HOST[:PORT][/DB], or with `sentinel`
// [USER@]HOST[:PORT],.../MASTER[/DB].
absl::StatusOr<RedisOptions> ParseRedisAddress(absl::string_view store, absl::string_view rest,
                                               bool sentinel) {
  RedisOptions redis;
  if (const size_t at = rest.find('@'); at != absl::string_view::npos) {
    redis.username = std::string(rest.substr(0, at));
    if (redis.username.empty()) return BadStore(store, "the user before '@' is empty");
    rest = rest.substr(at + 1);
  }
  absl::string_view address = rest;
  absl::string_view path;
  if (const size_t slash = rest.find('/'); slash != absl::string_view::npos) {
    address = rest.substr(0, slash);
    path = rest.substr(slash + 1);
  }
  if (!sentinel) {
    if (!path.empty() || absl::EndsWith(rest, "/")) {
      if (absl::Status status = ParseDatabase(store, path, &redis); !status.ok()) return status;
    }
    absl::StatusOr<RedisEndpoint> endpoint = ParseEndpoint(store, address, 6379);
    if (!endpoint.ok()) return endpoint.status();
    redis.host = endpoint->host;
    redis.port = endpoint->port;
    return redis;
  }
  for (const absl::string_view one : absl::StrSplit(address, ',')) {
    absl::StatusOr<RedisEndpoint> endpoint = ParseEndpoint(store, one, 26379);
    if (!endpoint.ok()) return endpoint.status();
    redis.sentinels.push_back(*std::move(endpoint));
  }
  const std::vector<absl::string_view> parts = absl::StrSplit(path, '/');
  if (parts.empty() || parts[0].empty()) {
    return BadStore(store, "the master's name (/MASTER after the Sentinels) is missing");
  }
  redis.master_name = std::string(parts[0]);
  if (parts.size() > 2) return BadStore(store, "only /MASTER[/DB] may follow the Sentinels");
  if (parts.size() == 2) {
    if (absl::Status status = ParseDatabase(store, parts[1], &redis); !status.ok()) return status;
  }
  return redis;
}

bool TlsFlagsSet(const StoreOptions& options) {
  const RedisTlsOptions& tls = options.redis_tls;
  return !tls.ca_file.empty() || !tls.cert_file.empty() || !tls.key_file.empty() ||
         !tls.server_name.empty();
}

absl::Status TlsWithoutTls(absl::string_view store) {
  return absl::InvalidArgumentError(absl::StrCat(
      "--store-tls-*: set, but --store \"", store,
      "\" is not a TLS store (use rediss:// or rediss-sentinel://)"));
}

// The first line of the password file, which only its owner may read.
absl::StatusOr<std::string> ReadPasswordFile(const std::string& path) {
  struct stat info;
  if (stat(path.c_str(), &info) != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("--store-password-file: ", path, ": ", std::strerror(errno)));
  }
  if ((info.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--store-password-file: ", path, " is open to its group or others (mode ",
        absl::StrFormat("%03o", info.st_mode & 0777), "); chmod 600 it"));
  }
  std::ifstream in(path);
  std::string password;
  if (!in || !std::getline(in, password)) {
    return absl::InvalidArgumentError(
        absl::StrCat("--store-password-file: cannot read a line from ", path));
  }
  if (!password.empty() && password.back() == '\r') password.pop_back();
  if (password.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--store-password-file: the first line of ", path, " is empty"));
  }
  return password;
}

}  // namespace

absl::Status StoreOptions::Validate() const {
  if (absl::StatusOr<StoreSpec> spec = ParseStoreSpec(*this, absl::ZeroDuration()); !spec.ok()) {
    return spec.status();
  }
  if (redis_timeout <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("--store-timeout: must be > 0");
  }
  if (health_check_interval < absl::ZeroDuration()) {
    return absl::InvalidArgumentError("--store-health-interval: must be >= 0 (0: never checked)");
  }
  if (decoded_cache_bytes < 0) {
    return absl::InvalidArgumentError("--store-cache-mib: must be >= 0 (0: no bound)");
  }
  return absl::OkStatus();
}

absl::StatusOr<StoreSpec> ParseStoreSpec(const StoreOptions& options,
                                         absl::Duration session_idle_ttl) {
  const absl::string_view store = options.store;
  if ((store == "memory" || absl::StartsWith(store, "sqlite:")) && TlsFlagsSet(options)) {
    return TlsWithoutTls(store);
  }
  if (store == "memory") return MemoryStoreSpec{};
  if (absl::StartsWith(store, "sqlite:")) {
    SqliteOptions sqlite;
    sqlite.path = std::string(store.substr(7));
    if (sqlite.path.empty()) return BadStore(store, "the database file's path is missing");
    sqlite.sync_every_commit = options.sqlite_sync_every_commit;
    return sqlite;
  }
  struct Scheme {
    absl::string_view prefix;
    bool tls;
    bool sentinel;
  };
  for (const Scheme scheme : {Scheme{"redis://", false, false}, Scheme{"rediss://", true, false},
                              Scheme{"redis-sentinel://", false, true},
                              Scheme{"rediss-sentinel://", true, true}}) {
    if (!absl::StartsWith(store, scheme.prefix)) continue;
    if (!scheme.tls && TlsFlagsSet(options)) return TlsWithoutTls(store);
    if (scheme.tls && options.redis_tls.ca_file.empty()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "--store-tls-ca: \"", store, "\" is a TLS store: give the CA file that signs Redis' "
          "certificate"));
    }
    absl::StatusOr<RedisOptions> redis =
        ParseRedisAddress(store, store.substr(scheme.prefix.size()), scheme.sentinel);
    if (!redis.ok()) return redis.status();
    if (scheme.tls) redis->tls = options.redis_tls;
    if (!options.redis_password_file.empty()) {
      absl::StatusOr<std::string> password = ReadPasswordFile(options.redis_password_file);
      if (!password.ok()) return password.status();
      redis->password = *std::move(password);
    } else if (options.password_from_environment.has_value()) {
      redis->password = *options.password_from_environment;
    }
    redis->wait_replicas = options.redis_wait_replicas;
    redis->wait_timeout = options.redis_wait_timeout;
    if (options.redis_key_prefix.empty()) {
      return absl::InvalidArgumentError(
          "--store-key-prefix: must not be empty (it keeps rbplan's keys apart from others)");
    }
    redis->key_prefix = options.redis_key_prefix;
    redis->timeout = options.redis_timeout;
    redis->idle_ttl = session_idle_ttl;
    if (absl::Status valid = redis->Validate(); !valid.ok()) return valid;
    return *std::move(redis);
  }

  return BadStore(store, "unknown store");
}

absl::StatusOr<std::shared_ptr<SessionStore>> OpenSessionStore(
    const StoreOptions& options, const ConfigLimits& limits, absl::Duration session_idle_ttl,
    AgentRestorer restorer,
    DurableStoreObserver observer) {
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
      std::move(backend), SessionSnapshotCodec(limits, std::move(restorer)), std::move(observer),
      options.decoded_cache_bytes);
}

}  // namespace rbplan::server
