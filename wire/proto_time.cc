#include "wire/proto_time.h"

#include <cstdint>

#include "absl/strings/str_cat.h"

namespace rbplan::server {
namespace {

// The range google/protobuf/duration.proto allows: about ±10,000 years.
constexpr int64_t kMaxDurationSeconds = 315576000000;
constexpr int32_t kNanosPerSecond = 1000000000;

}  // namespace

absl::StatusOr<absl::Duration> DurationFromProto(const google::protobuf::Duration& proto,
                                                 absl::string_view field) {
  const int64_t seconds = proto.seconds();
  const int32_t nanos = proto.nanos();
  if (seconds < -kMaxDurationSeconds || seconds > kMaxDurationSeconds ||
      nanos <= -kNanosPerSecond || nanos >= kNanosPerSecond || (seconds > 0 && nanos < 0) ||
      (seconds < 0 && nanos > 0)) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": not a valid Duration (seconds ", seconds, ", nanos ", nanos, ")"));
  }
  return absl::Seconds(seconds) + absl::Nanoseconds(nanos);
}

absl::StatusOr<absl::Duration> PositiveDurationFromProto(const google::protobuf::Duration& proto,
                                                         absl::string_view field) {
  absl::StatusOr<absl::Duration> duration = DurationFromProto(proto, field);
  if (!duration.ok()) return duration.status();
  if (*duration <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": must be > 0, got ", absl::FormatDuration(*duration)));
  }
  return duration;
}

void DurationToProto(absl::Duration duration, google::protobuf::Duration* proto) {
  const int64_t seconds = absl::IDivDuration(duration, absl::Seconds(1), &duration);
  proto->set_seconds(seconds);
  proto->set_nanos(static_cast<int32_t>(absl::ToInt64Nanoseconds(duration)));
}

void TimeToProto(absl::Time time, google::protobuf::Timestamp* proto) {
  const int64_t seconds = absl::ToUnixSeconds(time);
  proto->set_seconds(seconds);
  proto->set_nanos(
      static_cast<int32_t>(absl::ToInt64Nanoseconds(time - absl::FromUnixSeconds(seconds))));
}

}  // namespace rbplan::server
