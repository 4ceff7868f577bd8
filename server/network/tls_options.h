#ifndef RBPLAN_SERVER_NETWORK_TLS_OPTIONS_H_
#define RBPLAN_SERVER_NETWORK_TLS_OPTIONS_H_

#include <grpcpp/security/server_credentials.h>

#include <memory>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"

namespace rbplan::server {

// How the gRPC port is secured (--tls-cert, --tls-key, --tls-client-ca,
// --tls-reload-interval, --insecure; docs/SECURITY.md).
struct TlsOptions {
  // The server's certificate chain and private key, PEM files. Both or
  // neither; neither: plaintext.
  std::string cert_path;
  std::string key_path;
  // Mutual TLS: every client must present a certificate that this CA bundle
  // (PEM) signed, or the handshake fails. Needs cert_path and key_path.
  std::string client_ca_path;
  // How often the files are read again: a renewed certificate (or CA) is
  // served from then on without a restart; connections already open keep
  // the one they were made with. At least 1 s (gRPC's file watcher).
  absl::Duration reload_interval = absl::Seconds(10);
  // Allows plaintext on an address other than loopback (e.g. inside a
  // cluster network behind a TLS-terminating proxy). Without it the server
  // refuses to start so.
  bool insecure = false;

  bool enabled() const { return !cert_path.empty(); }
  bool mutual() const { return !client_ca_path.empty(); }

  // OK, or INVALID_ARGUMENT naming the flag: one of cert and key without
  // the other, a client CA without them, a file that cannot be read, a
  // reload interval under 1 s, or plaintext on `host` when it is not
  // loopback and `insecure` is not set.
  absl::Status Validate(absl::string_view host) const;

  // The credentials for the gRPC port: TLS (mutual when a client CA is set)
  // from files that are watched for changes, or plaintext.
  std::shared_ptr<grpc::ServerCredentials> ServerCredentials() const;
};

// True for 127.0.0.0/8, ::1 and "localhost": an address no other machine
// reaches.
bool IsLoopbackHost(absl::string_view host);

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_NETWORK_TLS_OPTIONS_H_
