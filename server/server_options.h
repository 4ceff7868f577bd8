#ifndef RBPLAN_SERVER_SERVER_OPTIONS_H_
#define RBPLAN_SERVER_SERVER_OPTIONS_H_

#include <string>

#include "absl/status/status.h"
#include "absl/time/time.h"
#include "server/session_limits.h"

namespace rbplan::server {

// Everything rbplan-server is started with (one field per flag; see
// docs/OPERATIONS.md). main() fills it from the flags; tests fill it directly.
struct ServerOptions {
  std::string host = "127.0.0.1";
  // 0: the system picks a free port (printed on the first line of stdout).
  int port = 50051;
  // Prometheus /metrics; 0: pick a free port; -1: off.
  int metrics_port = 9464;
  // Largest request or response, in bytes (a GetBelief of many particles is
  // the largest answer).
  int max_message_size = 16 * 1024 * 1024;
  // On SIGTERM: time spent answering health checks with NOT_SERVING while
  // still serving, so that load balancers move away before the port closes.
  absl::Duration drain_delay = absl::ZeroDuration();
  // Then: time in-flight calls get to finish before they are cancelled.
  absl::Duration shutdown_grace = absl::Seconds(30);
  SessionLimits limits;

  // OK, or INVALID_ARGUMENT naming the flag.
  absl::Status Validate() const;
};

// "host:port", with IPv6 literals in brackets.
std::string JoinHostPort(const std::string& host, int port);

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_SERVER_OPTIONS_H_
