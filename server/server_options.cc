#include "server/server_options.h"

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace rbplan::server {

absl::Status ServerOptions::Validate() const {
  if (host.empty()) return absl::InvalidArgumentError("--host: must not be empty");
  if (port < 0 || port > 65535) {
    return absl::InvalidArgumentError(absl::StrCat("--port: must be in [0, 65535], got ", port));
  }
  if (metrics_port < -1 || metrics_port > 65535) {
    return absl::InvalidArgumentError(
        absl::StrCat("--metrics-port: must be in [0, 65535] or -1 (off), got ", metrics_port));
  }
  // Below a few kilobytes not even a default SessionConfig fits.
  if (max_message_size < 64 * 1024) {
    return absl::InvalidArgumentError(
        absl::StrCat("--max-message-size: must be >= 65536 bytes, got ", max_message_size));
  }
  if (drain_delay < absl::ZeroDuration() || drain_delay == absl::InfiniteDuration()) {
    return absl::InvalidArgumentError("--drain-delay: must be finite and >= 0");
  }
  if (shutdown_grace < absl::ZeroDuration() || shutdown_grace == absl::InfiniteDuration()) {
    return absl::InvalidArgumentError("--shutdown-grace: must be finite and >= 0");
  }
  return limits.Validate();
}

std::string JoinHostPort(const std::string& host, int port) {
  if (absl::StrContains(host, ':') && !absl::StartsWith(host, "[")) {
    return absl::StrCat("[", host, "]:", port);
  }
  return absl::StrCat(host, ":", port);
}

}  // namespace rbplan::server
