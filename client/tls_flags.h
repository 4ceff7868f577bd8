#ifndef RBPLAN_CLIENT_TLS_FLAGS_H_
#define RBPLAN_CLIENT_TLS_FLAGS_H_

#include <grpcpp/security/credentials.h>

#include <memory>
#include <string>

#include "absl/status/statusor.h"

namespace rbplan::client {

// The TLS flags every client program takes (rbplan, rbplan-sim, rbplan-load,
// rbplan-plan-overhead): --tls (TLS with the system's roots), --tls-ca,
// --tls-cert, --tls-key. Null credentials (plaintext) when none is given;
// INVALID_ARGUMENT naming the flag when a file is unusable.
absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> ChannelCredentialsFromFlags();

// --token, else $RBPLAN_TOKEN: the bearer token sent with every call
// (servers with --auth-tokens); empty when neither is given.
std::string BearerTokenFromFlags();

}  // namespace rbplan::client

#endif  // RBPLAN_CLIENT_TLS_FLAGS_H_
