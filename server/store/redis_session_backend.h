#ifndef RBPLAN_SERVER_STORE_REDIS_SESSION_BACKEND_H_
#define RBPLAN_SERVER_STORE_REDIS_SESSION_BACKEND_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "server/store/redis_connection.h"
#include "server/store/session_backend.h"

namespace rbplan::server {

struct RedisEndpoint {
  std::string host;
  int port = 6379;
};

struct RedisOptions {
  // The Redis server, when there are no Sentinels.
  std::string host = "127.0.0.1";
  int port = 6379;
  // Redis Sentinel (--store=redis-sentinel://H1:P1,H2:P2/MASTER[/DB]): the
  // Sentinels that name the master of `master_name`, asked in turn whenever
  // a connection is made (host and port are not used then). Every new
  // connection asks again and checks the server's ROLE, so that after a
  // failover the store follows the new master.
  std::vector<RedisEndpoint> sentinels;
  std::string master_name;
  // AUTH after connecting: the ACL user (empty: the password alone, Redis'
  // `default` user) and its password (empty: no AUTH). The password comes
  // from --store-password-file or $RBPLAN_STORE_PASSWORD, never from a
  // flag's value, which `ps` would show. Sentinels are asked without AUTH.
  std::string username;
  std::string password;
  // TLS to Redis (and to the Sentinels) when set (--store=rediss://...).
  std::optional<RedisTlsOptions> tls;
  // A write (Create, Write, Delete) is acknowledged only once this many
  // replicas have it (Redis' WAIT, sent in the same round trip), else it is
  // UNAVAILABLE: written on the master, possibly lost at a failover. 0: once
  // the master has it (what an asynchronous replica can lose is then the
  // writes of the last moments before a failover; docs/SCALING.md).
  int wait_replicas = 0;
  // How long WAIT waits for them (< timeout).
  absl::Duration wait_timeout = absl::Seconds(1);
  // SELECT'ed after connecting.
  int database = 0;
  // Every key this store uses starts with it, so that one Redis can hold
  // several deployments (and other data) side by side.
  std::string key_prefix = "rbplan:";
  // A session unused (no read, no write) for this long is deleted by Redis
  // itself (key expiry); every use sets the expiry again. 0: never.
  absl::Duration idle_ttl = absl::ZeroDuration();
  // Connecting and each command; a Redis that does not answer within it is
  // UNAVAILABLE (and the connection is made again on the next call).
  absl::Duration timeout = absl::Seconds(2);
  // Connections kept open; a call takes a free one (or waits for one).
  int connections = 4;

  // OK, or INVALID_ARGUMENT naming the flag and the reason.
  absl::Status Validate() const;
};

// Sessions in Redis (--store=redis://HOST:PORT[/DB], rediss:// for TLS,
// redis-sentinel:// behind Sentinels), shared by every replica: one hash per
// session (version, value, and checksum: the value's CRC-32C, see
// ValueStamp) under key_prefix + "session:" + name, and a sorted set of the names (key_prefix + "names")
// for listing and counting. Writes are compare-and-set on the version in a
// Lua script, so Redis applies each atomically: of two replicas writing the
// same version, exactly one succeeds and the other gets ABORTED. A Redis that
// is down or restarting gives UNAVAILABLE; connections are made again on the
// next call.
class RedisSessionBackend final : public SessionBackend {
 public:
  // Connects once to check that Redis answers; UNAVAILABLE (naming the
  // address) when it does not. Later calls reconnect by themselves.
  static absl::StatusOr<std::unique_ptr<RedisSessionBackend>> Connect(RedisOptions options);
  ~RedisSessionBackend() override;

  absl::Status CreateWithin(absl::string_view name, absl::string_view bytes,
                            int64_t max_sessions) override;
  absl::StatusOr<int64_t> Version(absl::string_view name) override;
  // With the CRC32C of the value each write stored beside it.
  absl::StatusOr<ValueStamp> Stamp(absl::string_view name) override;
  absl::StatusOr<VersionedBytes> Read(absl::string_view name) override;
  absl::StatusOr<int64_t> Write(absl::string_view name, absl::string_view bytes,
                                int64_t expected_version) override;
  absl::Status Delete(absl::string_view name) override;
  absl::StatusOr<NamePage> List(int page_size, absl::string_view after_name) override;
  absl::StatusOr<int64_t> Count() override;
  bool ExpiresIdleValues() const override;
  std::string Describe() const override;

 private:
  class Impl;
  explicit RedisSessionBackend(std::unique_ptr<Impl> impl);
  const std::unique_ptr<Impl> impl_;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_STORE_REDIS_SESSION_BACKEND_H_
