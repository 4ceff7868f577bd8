#ifndef RBPLAN_SERVER_SERVER_OPTIONS_H_
#define RBPLAN_SERVER_SERVER_OPTIONS_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "server/admission/session_limits.h"
#include "server/auth/authenticator.h"
#include "server/store/session_store_factory.h"
#include "server/network/reflection_access.h"
#include "server/network/tls_options.h"

namespace rbplan::server {

// Who may scrape /metrics (--metrics-auth).
enum class MetricsAccess {
  // Whoever reaches the port: bind it where only the scraper does
  // (--metrics-host).
  kOpen,
  // HTTP Basic credentials whose password is a bearer token of --auth-tokens
  // with ROLE_METRICS or ROLE_ADMIN (the user name is not checked).
  kToken,
};
// "open" or "token"; INVALID_ARGUMENT naming the flag.
absl::StatusOr<MetricsAccess> ParseMetricsAccess(absl::string_view text);

// Everything rbplan-server is started with (one field per flag; see
// docs/OPERATIONS.md). main() fills it from the flags; tests fill it directly.
struct ServerOptions {
  std::string host = "127.0.0.1";
  // 0: the system picks a free port (printed on the first line of stdout).
  int port = 50051;
  // Prometheus /metrics; 0: pick a free port; -1: off.
  int metrics_port = 9464;
  // Address /metrics listens on; empty: `host`. E.g. 127.0.0.1 for a
  // scraper beside the server while gRPC listens on 0.0.0.0.
  std::string metrics_host;
  MetricsAccess metrics_access = MetricsAccess::kOpen;
  ReflectionAccess reflection = ReflectionAccess::kAuthenticated;
  // Largest request or response, in bytes (a GetBelief of many particles is
  // the largest answer).
  int max_message_size = 16 * 1024 * 1024;

  // Connections (gRPC channel arguments; docs/OPERATIONS.md, "Connections").
  // The defaults suit clients that ping every 20 s or more while calls are
  // in flight (rbplan's own), and load balancers that drop connections idle
  // for 350 s (AWS NLB) or more.
  //
  // A connection silent for keepalive_time gets an HTTP/2 ping; one that
  // does not answer within keepalive_timeout is closed (a vanished client
  // holding a Run stream or a half-open connection). Infinite: no pings.
  absl::Duration keepalive_time = absl::Minutes(1);
  absl::Duration keepalive_timeout = absl::Seconds(20);
  // Client pings closer together than this are strikes; after two the
  // connection is closed with GOAWAY ENHANCE_YOUR_CALM "too_many_pings"
  // (gRPC's rule; data sent by the server clears the strikes). Pings are
  // allowed with or without calls in flight. 0: any rate.
  absl::Duration keepalive_min_ping_interval = absl::Seconds(10);
  // A connection without calls for this long is closed (GOAWAY: its client
  // reconnects when it next calls). 0 or infinite: never.
  absl::Duration max_connection_idle = absl::Minutes(5);
  // A connection older than this (gRPC adds up to ±10 % jitter) gets GOAWAY,
  // so that clients spread over replicas added since; its calls in flight
  // get max_connection_age_grace to end before it is closed (a Run stream
  // still open then ends UNAVAILABLE and can attach again). 0 or infinite:
  // never.
  absl::Duration max_connection_age = absl::Minutes(30);
  absl::Duration max_connection_age_grace = absl::Minutes(5);
  // Calls one connection may have open at once (HTTP/2
  // SETTINGS_MAX_CONCURRENT_STREAMS). A gRPC client queues calls beyond it
  // rather than opening a second connection, so it must exceed what one
  // client channel runs at once.
  int max_concurrent_streams = 1000;
  // A connection must finish its handshake (TLS, then the client's HTTP/2
  // preface and SETTINGS) within this, or it is closed: a client that
  // connects and says nothing holds a descriptor only this long (gRPC's own
  // bound is 120 s).
  absl::Duration handshake_timeout = absl::Seconds(10);

  // Shutdown (SIGTERM; docs/OPERATIONS.md, "Shutdown"). First drain_delay
  // answering health checks with NOT_SERVING while still serving, so that
  // load balancers move away before the port closes (idle Run streams close
  // at once); then shutdown_grace for the calls in flight, after which the
  // rest is cancelled from the inside (running plans answer with what they
  // found, queued work with CANCELLED) and gets kShutdownAnswerTime to
  // answer. With the defaults the whole drain fits in a container runtime's
  // usual 10 s stop timeout.
  absl::Duration drain_delay = absl::Seconds(3);
  absl::Duration shutdown_grace = absl::Seconds(5);
  static constexpr absl::Duration kShutdownAnswerTime = absl::Seconds(1);
  SessionLimits limits;
  // --model-plugin-dir: the directory whose model plug-ins (*.so) are loaded
  // at start, beside the built-in models (docs/MODELS.md). Empty: none.
  // limits.models, when set, is the base they are added to (tests serve
  // extra compiled-in models that way); unset, the built-in ones.
  std::string model_plugin_dir;
  // Where sessions live (--store).
  StoreOptions store;
  // TLS on the gRPC port (--tls-*, --insecure).
  TlsOptions tls;
  // Bearer tokens (--auth-tokens, --auth-reload-interval).
  AuthOptions auth;

  // OK, or INVALID_ARGUMENT naming the flag and the reason.
  absl::Status Validate() const;
  // The longest a shutdown takes, from SIGTERM to the last call's end:
  // drain_delay + shutdown_grace + kShutdownAnswerTime.
  absl::Duration LongestShutdown() const;
};

// "host:port", with IPv6 literals in brackets.
std::string JoinHostPort(const std::string& host, int port);

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_SERVER_OPTIONS_H_
