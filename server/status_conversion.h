#ifndef RBPLAN_SERVER_STATUS_CONVERSION_H_
#define RBPLAN_SERVER_STATUS_CONVERSION_H_

#include <grpcpp/support/status.h>

#include <string>

#include "absl/status/status.h"

namespace rbplan::server {

// The server works in absl::Status; gRPC's status appears only at the edge.
// The canonical codes have the same numbers in both.
inline grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(status.code()), std::string(status.message()));
}

inline absl::Status FromGrpcStatus(const grpc::Status& status) {
  if (status.ok()) return absl::OkStatus();
  return absl::Status(static_cast<absl::StatusCode>(status.error_code()), status.error_message());
}

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_STATUS_CONVERSION_H_
