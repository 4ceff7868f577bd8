#include "server/store/redis_connection.h"

#include <fcntl.h>
#include <hiredis/hiredis.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <openssl/err.h>
#include <openssl/ssl.h>
#include <openssl/x509v3.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"

namespace rbplan::server {
namespace {

// The OpenSSL error queue as text (and emptied), for messages.
std::string OpenSslErrors() {
  std::string text;
  while (const unsigned long code = ERR_get_error()) {
    char buffer[256];
    ERR_error_string_n(code, buffer, sizeof(buffer));
    if (!text.empty()) text += "; ";
    text += buffer;
  }
  return text.empty() ? std::string("no detail from OpenSSL") : text;
}

std::string HostPort(const std::string& host, int port) {
  const bool ipv6 = host.find(':') != std::string::npos;
  return absl::StrCat(ipv6 ? "[" : "", host, ipv6 ? "]" : "", ":", port);
}

// poll(2)'s timeout until `deadline`, rounded up to a millisecond.
int MillisUntil(absl::Time deadline) {
  const absl::Duration left = deadline - absl::Now();
  if (left <= absl::ZeroDuration()) return 0;
  return static_cast<int>(
      std::min<int64_t>(absl::ToInt64Milliseconds(absl::Ceil(left, absl::Milliseconds(1))),
                        INT_MAX));
}

// poll(2) on one descriptor, restarted after a signal: > 0 ready, 0 timed
// out, < 0 an error (errno).
int PollUntil(int fd, short events, absl::Time deadline) {
  for (;;) {
    pollfd ready{fd, events, 0};
    const int n = poll(&ready, 1, MillisUntil(deadline));
    if (n >= 0 || errno != EINTR) return n;
  }
}

std::string NoAnswer(absl::Duration timeout) {
  return absl::StrCat("no answer within ", absl::FormatDuration(timeout));
}

// A non-blocking TCP socket connected to one of `host`'s addresses before
// `deadline`.
absl::StatusOr<int> ConnectSocket(const std::string& host, int port, absl::Time deadline,
                                  absl::Duration timeout) {
  const std::string address = HostPort(host, port);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  const std::string service = absl::StrCat(port);
  if (const int error = getaddrinfo(host.c_str(), service.c_str(), &hints, &found); error != 0) {
    return absl::UnavailableError(absl::StrCat(address, ": ", gai_strerror(error)));
  }
  std::string last_error = "no address";
  int connected = -1;
  for (const addrinfo* a = found; a != nullptr && connected < 0; a = a->ai_next) {
    const int fd = socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC,
                          a->ai_protocol);
    if (fd < 0) {
      last_error = std::strerror(errno);
      continue;
    }
    int error = 0;
    if (connect(fd, a->ai_addr, a->ai_addrlen) != 0) {
      if (errno != EINPROGRESS) {
        error = errno;
      } else {
        const int n = PollUntil(fd, POLLOUT, deadline);
        if (n == 0) {
          error = ETIMEDOUT;
        } else if (n < 0) {
          error = errno;
        } else {
          socklen_t length = sizeof(error);
          if (getsockopt(fd, SOL_SOCKET, SO_ERROR, &error, &length) != 0) error = errno;
        }
      }
    }
    if (error != 0) {
      last_error = error == ETIMEDOUT ? NoAnswer(timeout) : std::string(std::strerror(error));
      close(fd);
      continue;
    }
    connected = fd;
  }
  freeaddrinfo(found);
  if (connected < 0) {
    return absl::UnavailableError(absl::StrCat(address, ": ", last_error));
  }
  // Requests are small and answered one round trip at a time.
  const int one = 1;
  setsockopt(connected, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
  return connected;
}

}  // namespace

void RedisReplyDeleter::operator()(redisReply* reply) const { freeReplyObject(reply); }

absl::StatusOr<std::shared_ptr<const RedisTlsContext>> RedisTlsContext::Create(
    const RedisTlsOptions& options) {
  if (options.ca_file.empty()) {
    return absl::InvalidArgumentError(
        "--store-tls-ca: a TLS store needs the CA file that signs Redis' certificate");
  }
  if (options.cert_file.empty() != options.key_file.empty()) {
    return absl::InvalidArgumentError(
        "--store-tls-cert and --store-tls-key: give both (a client certificate and its key) or "
        "neither");
  }
  SSL_CTX* context = SSL_CTX_new(TLS_client_method());
  if (context == nullptr) {
    return absl::InternalError(absl::StrCat("TLS to Redis: ", OpenSslErrors()));
  }
  const auto fail = [context](absl::Status status) {
    SSL_CTX_free(context);
    return status;
  };
  SSL_CTX_set_min_proto_version(context, TLS1_2_VERSION);
  SSL_CTX_set_verify(context, SSL_VERIFY_PEER, nullptr);
  if (SSL_CTX_load_verify_locations(context, options.ca_file.c_str(), nullptr) != 1) {
    return fail(absl::InvalidArgumentError(absl::StrCat(
        "--store-tls-ca: cannot load CA certificates from ", options.ca_file, ": ",
        OpenSslErrors())));
  }
  if (!options.cert_file.empty()) {
    if (SSL_CTX_use_certificate_chain_file(context, options.cert_file.c_str()) != 1) {
      return fail(absl::InvalidArgumentError(absl::StrCat(
          "--store-tls-cert: cannot load a certificate from ", options.cert_file, ": ",
          OpenSslErrors())));
    }
    if (SSL_CTX_use_PrivateKey_file(context, options.key_file.c_str(), SSL_FILETYPE_PEM) != 1 ||
        SSL_CTX_check_private_key(context) != 1) {
      return fail(absl::InvalidArgumentError(absl::StrCat(
          "--store-tls-key: cannot load the key of ", options.cert_file, " from ",
          options.key_file, ": ", OpenSslErrors())));
    }
  }
  // Writes may return having written part of a buffer, and a retried write
  // may pass the rest from another address (Send's loop).
  SSL_CTX_set_mode(context, SSL_MODE_ENABLE_PARTIAL_WRITE | SSL_MODE_ACCEPT_MOVING_WRITE_BUFFER);
  return std::shared_ptr<const RedisTlsContext>(
      new RedisTlsContext(context, options.server_name));
}

RedisTlsContext::~RedisTlsContext() { SSL_CTX_free(context_); }

RedisConnection::RedisConnection(int fd, std::string address, absl::Duration timeout)
    : fd_(fd), address_(std::move(address)), timeout_(timeout), reader_(redisReaderCreate()) {}

RedisConnection::~RedisConnection() {
  if (ssl_ != nullptr) {
    // No close_notify: the peer may be gone, and nothing waits for it.
    SSL_free(ssl_);
  }
  if (reader_ != nullptr) redisReaderFree(reader_);
  close(fd_);
}

absl::StatusOr<std::unique_ptr<RedisConnection>> RedisConnection::Open(
    const std::string& host, int port, std::shared_ptr<const RedisTlsContext> tls,
    absl::Duration timeout) {
  const absl::Time deadline = absl::Now() + timeout;
  absl::StatusOr<int> fd = ConnectSocket(host, port, deadline, timeout);
  if (!fd.ok()) return fd.status();
  std::unique_ptr<RedisConnection> connection(
      new RedisConnection(*fd, HostPort(host, port), timeout));
  if (connection->reader_ == nullptr) {
    return absl::ResourceExhaustedError("Redis connection: out of memory for the reply reader");
  }
  if (tls != nullptr) {
    if (absl::Status status = connection->Handshake(*tls, host, deadline); !status.ok()) {
      return status;
    }
  }
  return connection;
}

absl::Status RedisConnection::Handshake(const RedisTlsContext& tls, const std::string& host,
                                        absl::Time deadline) {
  ssl_ = SSL_new(tls.context());
  if (ssl_ == nullptr || SSL_set_fd(ssl_, fd_) != 1) {
    return Break(absl::StrCat("TLS to ", address_, ": ", OpenSslErrors()));
  }
  const std::string& name = tls.server_name().empty() ? host : tls.server_name();
  // The certificate must name the server: its DNS name, or the IP address
  // connected to.
  X509_VERIFY_PARAM* verify = SSL_get0_param(ssl_);
  X509_VERIFY_PARAM_set_hostflags(verify, X509_CHECK_FLAG_NO_PARTIAL_WILDCARDS);
  const bool is_ip = X509_VERIFY_PARAM_set1_ip_asc(verify, name.c_str()) == 1;
  if (!is_ip) {
    if (X509_VERIFY_PARAM_set1_host(verify, name.c_str(), name.size()) != 1 ||
        SSL_set_tlsext_host_name(ssl_, name.c_str()) != 1) {
      return Break(absl::StrCat("TLS to ", address_, ": cannot verify the name ", name, ": ",
                                OpenSslErrors()));
    }
  }
  for (;;) {
    ERR_clear_error();
    const int done = SSL_connect(ssl_);
    if (done == 1) return absl::OkStatus();
    const int error = SSL_get_error(ssl_, done);
    if (WantsIo(error)) {
      if (absl::Status status = AwaitTls(error, deadline, "the TLS handshake"); !status.ok()) {
        return status;
      }
      continue;
    }
    const long verified = SSL_get_verify_result(ssl_);
    if (verified != X509_V_OK) {
      return Break(absl::StrCat("TLS to ", address_, ": the certificate of ", name,
                                " is not trusted: ", X509_verify_cert_error_string(verified)));
    }
    return Break(absl::StrCat("TLS to ", address_, ": the handshake failed: ",
                              error == SSL_ERROR_SYSCALL && errno != 0 ? std::strerror(errno)
                                                                        : OpenSslErrors()));
  }
}

absl::Status RedisConnection::Break(absl::string_view message) {
  broken_ = true;
  return absl::UnavailableError(message);
}

absl::Status RedisConnection::Await(short events, absl::Time deadline, absl::string_view what) {
  const int n = PollUntil(fd_, events, deadline);
  if (n > 0) return absl::OkStatus();  // an error or hang-up shows in the next read or write
  if (n == 0) return Break(absl::StrCat(address_, ": ", what, ": ", NoAnswer(timeout_)));
  return Break(absl::StrCat(address_, ": ", what, ": ", std::strerror(errno)));
}

bool RedisConnection::WantsIo(int ssl_error) {
  return ssl_error == SSL_ERROR_WANT_READ || ssl_error == SSL_ERROR_WANT_WRITE;
}

absl::Status RedisConnection::AwaitTls(int ssl_error, absl::Time deadline, absl::string_view what) {
  return Await(ssl_error == SSL_ERROR_WANT_READ ? POLLIN : POLLOUT, deadline, what);
}

absl::Status RedisConnection::Send(absl::string_view bytes, absl::Time deadline) {
  while (!bytes.empty()) {
    if (ssl_ == nullptr) {
      // MSG_NOSIGNAL: a peer that closed gives EPIPE, not SIGPIPE.
      const ssize_t sent = send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
      if (sent > 0) {
        bytes.remove_prefix(static_cast<size_t>(sent));
        continue;
      }
      if (sent < 0 && errno == EINTR) continue;
      if (sent < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        if (absl::Status status = Await(POLLOUT, deadline, "sending"); !status.ok()) return status;
        continue;
      }
      return Break(absl::StrCat(address_, ": sending: ", std::strerror(errno)));
    }
    ERR_clear_error();
    const int length = static_cast<int>(std::min<size_t>(bytes.size(), INT_MAX));
    const int sent = SSL_write(ssl_, bytes.data(), length);
    if (sent > 0) {
      bytes.remove_prefix(static_cast<size_t>(sent));
      continue;
    }
    const int error = SSL_get_error(ssl_, sent);
    if (WantsIo(error)) {
      if (absl::Status status = AwaitTls(error, deadline, "sending"); !status.ok()) {
        return status;
      }
      continue;
    }
    return Break(absl::StrCat(
        address_, ": sending over TLS: ",
        error == SSL_ERROR_SYSCALL && errno != 0 ? std::strerror(errno) : OpenSslErrors()));
  }
  return absl::OkStatus();
}

absl::StatusOr<RedisReply> RedisConnection::Receive(absl::Time deadline) {
  char buffer[16384];
  for (;;) {
    void* raw = nullptr;
    if (redisReaderGetReply(reader_, &raw) != REDIS_OK) {
      return Break(absl::StrCat(address_, ": not a Redis reply: ", reader_->errstr));
    }
    if (raw != nullptr) return RedisReply(static_cast<redisReply*>(raw));
    ssize_t got;
    if (ssl_ == nullptr) {
      got = recv(fd_, buffer, sizeof(buffer), 0);
      if (got < 0 && errno == EINTR) continue;
      if (got < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        if (absl::Status status = Await(POLLIN, deadline, "reading"); !status.ok()) return status;
        continue;
      }
      if (got < 0) return Break(absl::StrCat(address_, ": reading: ", std::strerror(errno)));
    } else {
      ERR_clear_error();
      const int count = SSL_read(ssl_, buffer, sizeof(buffer));
      got = count;
      if (count <= 0) {
        const int error = SSL_get_error(ssl_, count);
        if (WantsIo(error)) {
          if (absl::Status status = AwaitTls(error, deadline, "reading"); !status.ok()) {
            return status;
          }
          continue;
        }
        if (error != SSL_ERROR_ZERO_RETURN && !(error == SSL_ERROR_SYSCALL && errno == 0)) {
          return Break(
              absl::StrCat(address_, ": reading over TLS: ",
                           error == SSL_ERROR_SYSCALL ? std::strerror(errno) : OpenSslErrors()));
        }
        got = 0;
      }
    }
    if (got == 0) return Break(absl::StrCat(address_, ": the connection was closed by Redis"));
    if (redisReaderFeed(reader_, buffer, static_cast<size_t>(got)) != REDIS_OK) {
      return Break(absl::StrCat(address_, ": not a Redis reply: ", reader_->errstr));
    }
  }
}

absl::StatusOr<std::vector<RedisReply>> RedisConnection::Pipeline(
    absl::Span<const std::vector<absl::string_view>> commands) {
  if (broken_) return absl::UnavailableError(absl::StrCat(address_, ": connection broken"));
  const absl::Time deadline = absl::Now() + timeout_;
  std::string request;
  for (const std::vector<absl::string_view>& args : commands) {
    std::vector<const char*> argv;
    std::vector<size_t> lengths;
    for (const absl::string_view arg : args) {
      argv.push_back(arg.data());
      lengths.push_back(arg.size());
    }
    char* formatted = nullptr;
    const int length = redisFormatCommandArgv(&formatted, static_cast<int>(argv.size()),
                                              argv.data(), lengths.data());
    if (length < 0 || formatted == nullptr) {
      return absl::ResourceExhaustedError("Redis connection: out of memory formatting a command");
    }
    request.append(formatted, static_cast<size_t>(length));
    std::free(formatted);
  }
  if (absl::Status status = Send(request, deadline); !status.ok()) return status;
  std::vector<RedisReply> replies;
  replies.reserve(commands.size());
  for (size_t i = 0; i < commands.size(); ++i) {
    absl::StatusOr<RedisReply> reply = Receive(deadline);
    if (!reply.ok()) return reply.status();
    replies.push_back(*std::move(reply));
  }
  return replies;
}

absl::StatusOr<RedisReply> RedisConnection::Command(const std::vector<absl::string_view>& args) {
  absl::StatusOr<std::vector<RedisReply>> replies = Pipeline({&args, 1});
  if (!replies.ok()) return replies.status();
  return std::move(replies->front());
}

bool RedisConnection::ClosedByPeer() {
  if (broken_) return true;
  pollfd ready{fd_, POLLIN | POLLRDHUP, 0};
  if (poll(&ready, 1, 0) == 0) return false;
  if (ssl_ == nullptr) return true;  // EOF, or bytes no request asked for
  // Over TLS a readable socket may hold a record that is not data (TLS 1.3
  // sends session tickets after the handshake): look through it.
  ERR_clear_error();
  char byte;
  const int peeked = SSL_peek(ssl_, &byte, 1);
  if (peeked > 0) return true;  // data no request asked for
  const int error = SSL_get_error(ssl_, peeked);
  return !WantsIo(error);
}

}  // namespace rbplan::server
