#ifndef RBPLAN_CLIENT_CONVERSIONS_H_
#define RBPLAN_CLIENT_CONVERSIONS_H_

// Small translations between the wire's types and the ones the client library
// speaks (absl::Status, absl::Duration), kept apart so that every call site
// converts the same way.

#include <google/protobuf/duration.pb.h>
#include <grpcpp/support/status.h>

#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"

namespace rbplan::client {

// The same canonical code and message. gRPC's and abseil's codes share their
// numbering, so nothing is lost; an out-of-range code becomes UNKNOWN.
absl::Status FromGrpcStatus(const grpc::Status& status);
grpc::Status ToGrpcStatus(const absl::Status& status);

// Exact for every duration google.protobuf.Duration can hold; an infinite
// absl::Duration saturates to the largest one the message allows.
google::protobuf::Duration ToProtoDuration(absl::Duration duration);
absl::Duration FromProtoDuration(const google::protobuf::Duration& duration);

// "sessions/{id}" from either an id or a name that already has the prefix, so
// that users may type either.
std::string SessionName(absl::string_view id_or_name);
// The id part of "sessions/{id}" (the input unchanged when it has no prefix).
std::string SessionId(absl::string_view id_or_name);

}  // namespace rbplan::client

#endif  // RBPLAN_CLIENT_CONVERSIONS_H_
