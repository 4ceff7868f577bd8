#ifndef RBPLAN_WIRE_STATUS_CONVERSION_H_
#define RBPLAN_WIRE_STATUS_CONVERSION_H_

#include <grpcpp/support/status.h>

#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

namespace rbplan::server {

// Every status message the service sends is at most this long. A message
// that echoes a huge input would otherwise reach the client whole (a 1 MB
// session name gave a 1 MB message), and above about 8 KB a client with
// default settings cannot read it at all and sees RESOURCE_EXHAUSTED.
inline constexpr size_t kMaxStatusMessageLength = 512;

// The longest prefix of `text` of at most `max_bytes` bytes that does not end
// inside a UTF-8 character.
inline absl::string_view Utf8Prefix(absl::string_view text, size_t max_bytes) {
  if (text.size() <= max_bytes) return text;
  size_t cut = max_bytes;
  // Back up over UTF-8 continuation bytes (10xxxxxx) to a character start.
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
  return text.substr(0, cut);
}

// `message` if it fits kMaxStatusMessageLength, else its start (which holds
// the field path, as every message of the service begins with it), cut on a
// UTF-8 character boundary, and the length it had.
inline std::string BoundedStatusMessage(absl::string_view message) {
  if (message.size() <= kMaxStatusMessageLength) return std::string(message);
  constexpr size_t kKept = 400;
  return absl::StrCat(Utf8Prefix(message, kKept), "… [message cut: ", message.size(),
                      " characters in all]");
}

// The server works in absl::Status; gRPC's status appears only at the edge.
// The canonical codes have the same numbers in both.
inline grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  return grpc::Status(static_cast<grpc::StatusCode>(status.code()),
                      BoundedStatusMessage(status.message()));
}

inline absl::Status FromGrpcStatus(const grpc::Status& status) {
  if (status.ok()) return absl::OkStatus();
  return absl::Status(static_cast<absl::StatusCode>(status.error_code()), status.error_message());
}

}  // namespace rbplan::server

#endif  // RBPLAN_WIRE_STATUS_CONVERSION_H_
