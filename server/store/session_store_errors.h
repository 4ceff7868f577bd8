#ifndef RBPLAN_SERVER_STORE_SESSION_STORE_ERRORS_H_
#define RBPLAN_SERVER_STORE_SESSION_STORE_ERRORS_H_

#include <cstdint>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

namespace rbplan::server {

// The errors every store gives, worded alike.
inline absl::Status SessionNotFound(absl::string_view name) {
  return absl::NotFoundError(absl::StrCat("name: session \"", name, "\" not found"));
}
inline absl::Status SessionAlreadyExists(absl::string_view name) {
  return absl::AlreadyExistsError(absl::StrCat("session \"", name, "\" already exists"));
}
// `current_version` < 0: not known (the store's compare-and-set only says
// that it did not match).
// The store already holds `max_sessions` sessions: what every replica on
// one store refuses the next create with (--max-sessions counts the store's
// sessions, not a process's).
inline absl::Status SessionLimitReached(int64_t max_sessions) {
  return absl::ResourceExhaustedError(
      absl::StrCat("the server holds its maximum of ", max_sessions,
                   " sessions (--max-sessions); delete sessions or wait for idle ones to "
                   "expire (--session-idle-ttl)"));
}
inline absl::Status SessionModifiedConcurrently(absl::string_view name, int64_t current_version,
                                               int64_t expected_version) {
  return absl::AbortedError(absl::StrCat(
      "session \"", name, "\" was modified concurrently (",
      current_version >= 0 ? absl::StrCat("at version ", current_version, ", ") : "", "expected ",
      expected_version, "); re-read and retry"));
}

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_STORE_SESSION_STORE_ERRORS_H_
