#include "client/conversions.h"

#include <cstdint>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"

namespace rbplan::client {
namespace {

constexpr absl::string_view kSessionPrefix = "sessions/";
// google.protobuf.Duration's documented range: ±315,576,000,000 s (10,000 years).
constexpr int64_t kMaxProtoDurationSeconds = 315'576'000'000;

}  // namespace

absl::Status FromGrpcStatus(const grpc::Status& status) {
  if (status.ok()) return absl::OkStatus();
  const int code = static_cast<int>(status.error_code());
  // absl reserves no codes beyond UNAUTHENTICATED (16), as gRPC.
  const absl::StatusCode absl_code =
      (code > 0 && code <= 16) ? static_cast<absl::StatusCode>(code) : absl::StatusCode::kUnknown;
  return absl::Status(absl_code, status.error_message());
}

grpc::Status ToGrpcStatus(const absl::Status& status) {
  if (status.ok()) return grpc::Status::OK;
  const int code = static_cast<int>(status.code());
  const grpc::StatusCode grpc_code =
      (code > 0 && code <= 16) ? static_cast<grpc::StatusCode>(code) : grpc::StatusCode::UNKNOWN;
  return grpc::Status(grpc_code, std::string(status.message()));
}

google::protobuf::Duration ToProtoDuration(absl::Duration duration) {
  google::protobuf::Duration proto;
  if (duration >= absl::Seconds(kMaxProtoDurationSeconds)) {
    proto.set_seconds(kMaxProtoDurationSeconds);
    return proto;
  }
  if (duration <= absl::Seconds(-kMaxProtoDurationSeconds)) {
    proto.set_seconds(-kMaxProtoDurationSeconds);
    return proto;
  }
  // Truncation towards zero keeps seconds and nanos of the same sign, as the
  // message requires.
  const int64_t seconds = absl::IDivDuration(duration, absl::Seconds(1), &duration);
  proto.set_seconds(seconds);
  proto.set_nanos(static_cast<int32_t>(absl::ToInt64Nanoseconds(duration)));
  return proto;
}

absl::Duration FromProtoDuration(const google::protobuf::Duration& duration) {
  return absl::Seconds(duration.seconds()) + absl::Nanoseconds(duration.nanos());
}

std::string SessionName(absl::string_view id_or_name) {
  if (absl::StartsWith(id_or_name, kSessionPrefix)) return std::string(id_or_name);
  return absl::StrCat(kSessionPrefix, id_or_name);
}

std::string SessionId(absl::string_view id_or_name) {
  absl::ConsumePrefix(&id_or_name, kSessionPrefix);
  return std::string(id_or_name);
}

}  // namespace rbplan::client
