#ifndef RBPLAN_SERVER_STORE_REDIS_CONNECTION_H_
#define RBPLAN_SERVER_STORE_REDIS_CONNECTION_H_

// One connection to a Redis server (or a Sentinel), speaking RESP over TCP or
// TLS. Debian bookworm's hiredis (0.14) has no TLS, so the transport is ours:
// hiredis formats the commands (redisFormatCommandArgv) and parses the
// replies (redisReader), and the bytes go through a non-blocking socket or
// an OpenSSL session on it, every exchange bounded by the connection's
// timeout.

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "absl/types/span.h"

struct redisReader;
struct redisReply;
struct ssl_ctx_st;
struct ssl_st;

namespace rbplan::server {

// TLS to Redis (--store=rediss://...).
struct RedisTlsOptions {
  // PEM file of the CA certificates that sign Redis' certificate (required).
  std::string ca_file;
  // PEM files of a client certificate and its private key, for a Redis that
  // asks for one (tls-auth-clients yes): both or neither.
  std::string cert_file;
  std::string key_file;
  // The name Redis' certificate must carry, also sent as SNI; empty: the
  // host connected to.
  std::string server_name;
};

// The TLS client side, loaded once (the CA, the client certificate) and
// shared by every connection. Peers are verified: a certificate that no CA
// of ca_file signs, or that does not name the server, fails the handshake.
class RedisTlsContext {
 public:
  // INVALID_ARGUMENT naming the flag (--store-tls-ca, --store-tls-cert,
  // --store-tls-key) when a file cannot be loaded.
  static absl::StatusOr<std::shared_ptr<const RedisTlsContext>> Create(
      const RedisTlsOptions& options);
  ~RedisTlsContext();
  RedisTlsContext(const RedisTlsContext&) = delete;
  RedisTlsContext& operator=(const RedisTlsContext&) = delete;

  ssl_ctx_st* context() const { return context_; }
  const std::string& server_name() const { return server_name_; }

 private:
  RedisTlsContext(ssl_ctx_st* context, std::string server_name)
      : context_(context), server_name_(std::move(server_name)) {}
  ssl_ctx_st* const context_;
  const std::string server_name_;
};

struct RedisReplyDeleter {
  void operator()(redisReply* reply) const;
};
using RedisReply = std::unique_ptr<redisReply, RedisReplyDeleter>;

// Not thread-safe: one user at a time (the backend's pool lends it out).
class RedisConnection {
 public:
  // Connects to host:port (a name, or an IPv4 or IPv6 address) within
  // `timeout`, and completes the TLS handshake when `tls` is given.
  // UNAVAILABLE naming host:port and the reason otherwise.
  static absl::StatusOr<std::unique_ptr<RedisConnection>> Open(
      const std::string& host, int port, std::shared_ptr<const RedisTlsContext> tls,
      absl::Duration timeout);
  ~RedisConnection();
  RedisConnection(const RedisConnection&) = delete;
  RedisConnection& operator=(const RedisConnection&) = delete;

  // Sends every command (arguments binary-safe), then reads one reply per
  // command: one round trip. UNAVAILABLE on an I/O error, a protocol error
  // or no answer within the timeout; the connection is then broken(). Error
  // replies are replies (REDIS_REPLY_ERROR), not errors.
  absl::StatusOr<std::vector<RedisReply>> Pipeline(
      absl::Span<const std::vector<absl::string_view>> commands);
  absl::StatusOr<RedisReply> Command(const std::vector<absl::string_view>& args);

  // True after a failed exchange: the connection is out of step with Redis
  // (a reply may still arrive) and must be dropped.
  bool broken() const { return broken_; }
  // Whether Redis has closed this idle connection (a restart, its `timeout`
  // setting), or sent something no request asked for: checked before each
  // use, so that a call after a restart goes out on a new connection.
  bool ClosedByPeer();

 private:
  RedisConnection(int fd, std::string address, absl::Duration timeout);
  absl::Status Handshake(const RedisTlsContext& tls, const std::string& host, absl::Time deadline);
  absl::Status Send(absl::string_view bytes, absl::Time deadline);
  absl::StatusOr<RedisReply> Receive(absl::Time deadline);
  // Waits for `events` (POLLIN, POLLOUT) on the socket until `deadline`.
  absl::Status Await(short events, absl::Time deadline, absl::string_view what);
  // OpenSSL's SSL_ERROR_WANT_READ or _WRITE: the call is to be made again
  // once the socket is ready for what it wants (AwaitTls waits for that).
  static bool WantsIo(int ssl_error);
  absl::Status AwaitTls(int ssl_error, absl::Time deadline, absl::string_view what);
  // Marks the connection broken and returns UNAVAILABLE with `message`.
  absl::Status Break(absl::string_view message);

  const int fd_;
  const std::string address_;  // host:port, for messages
  const absl::Duration timeout_;
  ssl_st* ssl_ = nullptr;
  redisReader* reader_ = nullptr;
  bool broken_ = false;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_STORE_REDIS_CONNECTION_H_
