#ifndef RBPLAN_WIRE_SESSION_NAME_H_
#define RBPLAN_WIRE_SESSION_NAME_H_

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace rbplan::server {

// Resource names of the API (AIP-122): "sessions/{id}" and the singleton
// "sessions/{id}/belief".
inline constexpr absl::string_view kSessionCollection = "sessions/";
inline constexpr absl::string_view kBeliefSuffix = "/belief";

// A caller's string as an error message quotes it: in quotes, and if longer
// than 64 characters, its start and its length (error messages stay small
// whatever the input; status_conversion.h bounds them again at the edge).
std::string QuotedInput(absl::string_view value);

// 128 bits from the operating system's random source, as 32 lowercase hex
// digits: unguessable, so that knowing one session's name tells nothing of
// another's.
std::string NewSessionId();

// A caller-chosen id (CreateSessionRequest.session_id): 4 to 63 characters
// of [a-z0-9-], starting with a letter (AIP-122). INVALID_ARGUMENT naming
// `field` otherwise.
absl::Status ValidateSessionId(absl::string_view id, absl::string_view field);

// "sessions/{id}" → the name itself, checked; INVALID_ARGUMENT naming `field`
// for anything else. Server-drawn ids (hex, may start with a digit) and
// caller-chosen ones both pass.
absl::StatusOr<std::string> ParseSessionName(absl::string_view name, absl::string_view field);

// "sessions/{id}/belief" or "sessions/{id}" → "sessions/{id}".
absl::StatusOr<std::string> ParseBeliefName(absl::string_view name, absl::string_view field);

inline std::string SessionName(absl::string_view id) {
  return std::string(kSessionCollection) + std::string(id);
}
inline std::string BeliefName(absl::string_view session_name) {
  return std::string(session_name) + std::string(kBeliefSuffix);
}

// 64 random bits for a session that sets no seed.
uint64_t NewRandomSeed();

}  // namespace rbplan::server

#endif  // RBPLAN_WIRE_SESSION_NAME_H_
