#ifndef RBPLAN_CLIENT_TLS_CREDENTIALS_H_
#define RBPLAN_CLIENT_TLS_CREDENTIALS_H_

#include <grpcpp/security/credentials.h>

#include <memory>
#include <string>

#include "absl/status/statusor.h"

namespace rbplan::client {

// PEM files for a TLS channel (docs/SECURITY.md).
struct TlsFiles {
  // The CA bundle the server's certificate must chain to. Empty: the
  // system's roots.
  std::string ca_path;
  // Mutual TLS: this client's certificate chain and its private key, both
  // or neither.
  std::string cert_path;
  std::string key_path;
};

// TLS channel credentials from `files`, read now. INVALID_ARGUMENT naming the
// file when one cannot be read or is not PEM, or when only one of cert and
// key is given.
absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> TlsChannelCredentials(
    const TlsFiles& files);

}  // namespace rbplan::client

#endif  // RBPLAN_CLIENT_TLS_CREDENTIALS_H_
