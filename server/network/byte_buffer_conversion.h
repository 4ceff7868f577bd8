#ifndef RBPLAN_SERVER_NETWORK_BYTE_BUFFER_CONVERSION_H_
#define RBPLAN_SERVER_NETWORK_BYTE_BUFFER_CONVERSION_H_

#include <google/protobuf/message.h>
#include <grpcpp/support/byte_buffer.h>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace rbplan::server {

// The service's methods are raw (planning_service.h): requests arrive and
// answers leave as grpc::ByteBuffer, and these convert at that edge.

// Parses a request with ParseRequest (wire_decoding.h): INVALID_ARGUMENT
// naming a string field that is not UTF-8, or saying the bytes are not a
// message of `request`'s type.
absl::Status ParseByteBuffer(const grpc::ByteBuffer& raw, google::protobuf::Message* request,
                             absl::string_view field_prefix);

// Serializes an answer into `raw`, replacing what it held.
absl::Status ToByteBuffer(const google::protobuf::Message& response, grpc::ByteBuffer* raw);

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_NETWORK_BYTE_BUFFER_CONVERSION_H_
