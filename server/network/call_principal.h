#ifndef RBPLAN_SERVER_NETWORK_CALL_PRINCIPAL_H_
#define RBPLAN_SERVER_NETWORK_CALL_PRINCIPAL_H_

#include <grpcpp/grpcpp.h>

#include "absl/status/statusor.h"
#include "server/auth/authenticator.h"
#include "server/auth/principal.h"

namespace rbplan::server {

// Who a gRPC call comes from: its `authorization` metadata and, under mutual
// TLS, the verified client certificate's common name, as `authenticator`
// decides (the anonymous principal when it is null). UNAUTHENTICATED for
// missing or bad credentials; PERMISSION_DENIED for a metrics-only token
// (ROLE_METRICS may scrape /metrics and nothing else).
absl::StatusOr<Principal> CallPrincipal(Authenticator* authenticator,
                                        const grpc::CallbackServerContext& context);

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_NETWORK_CALL_PRINCIPAL_H_
