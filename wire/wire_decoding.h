#ifndef RBPLAN_WIRE_WIRE_DECODING_H_
#define RBPLAN_WIRE_WIRE_DECODING_H_

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>

#include <cstddef>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"

namespace rbplan::server {

// Requests arrive as bytes and are parsed here rather than by gRPC: given a
// message it cannot parse, gRPC's callback API answers UNIMPLEMENTED with no
// message, and protobuf logs a line per request for each string field that
// is not UTF-8. Here the caller gets INVALID_ARGUMENT naming the field, and
// nothing is logged.

// A string field whose bytes are not UTF-8.
struct InvalidUtf8Field {
  // As the service's errors name fields: "name",
  // "session_config.planner.preset", "start.create.session_id"; an element of
  // a repeated field (a map entry too) by its index, "x[2].y".
  std::string path;
  // The first bad byte, counted from 0, and the string's length in bytes.
  size_t offset = 0;
  size_t length = 0;
};

// The first string field in `serialized` (a message of type `type`, in the
// protobuf wire format) whose bytes are not UTF-8, in the message or any
// message nested in it (map entries and groups too). Unknown fields, and
// known ones sent with another wire type, are skipped, as the parser keeps
// them as unknown fields without looking inside. nullopt when there is none,
// or when the bytes are not a well-formed message up to the first bad string
// (cut short, a bad tag, nesting deeper than protobuf's limit of 100).
std::optional<InvalidUtf8Field> FindInvalidUtf8Field(const google::protobuf::Descriptor& type,
                                                     absl::string_view serialized);

// Parses `serialized` into `out` (replacing what it held when it succeeds).
// INVALID_ARGUMENT for a string field that is not UTF-8,
// "<field_prefix><path>: not valid UTF-8 (byte N of M); …", N counted from 1;
// and for bytes that are no message of `out`'s type, "the request is not a
// well-formed rbplan.v1.PlanRequest". For a proto3 type (no required fields
// to log about) protobuf logs nothing either way.
absl::Status ParseRequest(absl::string_view serialized, google::protobuf::Message* out,
                          absl::string_view field_prefix);

}  // namespace rbplan::server

#endif  // RBPLAN_WIRE_WIRE_DECODING_H_
