#ifndef RBPLAN_WIRE_PROTO_TIME_H_
#define RBPLAN_WIRE_PROTO_TIME_H_

#include <google/protobuf/duration.pb.h>
#include <google/protobuf/timestamp.pb.h>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"

namespace rbplan::server {

// A google.protobuf.Duration as absl::Duration; INVALID_ARGUMENT naming
// `field` when the message is malformed (out of range, or seconds and nanos of
// different signs).
absl::StatusOr<absl::Duration> DurationFromProto(const google::protobuf::Duration& proto,
                                                 absl::string_view field);

// Same, and the duration must be > 0 (a budget).
absl::StatusOr<absl::Duration> PositiveDurationFromProto(const google::protobuf::Duration& proto,
                                                         absl::string_view field);

void DurationToProto(absl::Duration duration, google::protobuf::Duration* proto);
void TimeToProto(absl::Time time, google::protobuf::Timestamp* proto);

}  // namespace rbplan::server

#endif  // RBPLAN_WIRE_PROTO_TIME_H_
