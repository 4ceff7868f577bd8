#include "client/tls_flags.h"

#include <cstdlib>
#include <string>

#include "absl/flags/flag.h"
#include "client/tls_credentials.h"

ABSL_FLAG(bool, tls, false,
          "Connect with TLS, checking the server's certificate against the system's roots (or "
          "--tls-ca). Implied by --tls-ca and --tls-cert.");
ABSL_FLAG(std::string, tls_ca, "",
          "TLS: the CA bundle (PEM) the server's certificate must chain to.");
ABSL_FLAG(std::string, tls_cert, "",
          "Mutual TLS: this client's certificate chain (PEM), with --tls-key.");
ABSL_FLAG(std::string, tls_key, "", "Mutual TLS: the private key (PEM) of --tls-cert.");
ABSL_FLAG(std::string, token, "",
          "Bearer token sent with every call (servers with --auth-tokens; docs/SECURITY.md). "
          "Empty: $RBPLAN_TOKEN, which other users cannot read off the process list as they "
          "can a flag.");

namespace rbplan::client {

absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> ChannelCredentialsFromFlags() {
  TlsFiles files;
  files.ca_path = absl::GetFlag(FLAGS_tls_ca);
  files.cert_path = absl::GetFlag(FLAGS_tls_cert);
  files.key_path = absl::GetFlag(FLAGS_tls_key);
  const bool tls = absl::GetFlag(FLAGS_tls) || !files.ca_path.empty() ||
                   !files.cert_path.empty() || !files.key_path.empty();
  if (!tls) return std::shared_ptr<grpc::ChannelCredentials>();
  return TlsChannelCredentials(files);
}

std::string BearerTokenFromFlags() {
  std::string token = absl::GetFlag(FLAGS_token);
  if (token.empty()) {
    // getenv: read once per program, from main, before any thread runs.
    if (const char* from_environment = std::getenv("RBPLAN_TOKEN"); from_environment != nullptr) {
      token = from_environment;
    }
  }
  return token;
}

}  // namespace rbplan::client
