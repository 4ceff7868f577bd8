#ifndef RBPLAN_SERVER_NETWORK_OPEN_FILES_LIMIT_H_
#define RBPLAN_SERVER_NETWORK_OPEN_FILES_LIMIT_H_

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"

namespace rbplan::server {

// RLIMIT_NOFILE before and after RaiseOpenFilesLimit.
struct OpenFilesLimit {
  uint64_t before = 0;
  uint64_t now = 0;
  uint64_t hard = 0;

  // One line for the log: "open files limit 1048576 (raised from 1024 to
  // the hard limit)".
  std::string Describe() const;
};

// Raises this process's soft open-files limit to its hard limit. Every
// connection holds a descriptor, and the usual soft limit of 1024 is reached
// by about a thousand idle clients; the hard limit (often 524288 or more, set
// by the container runtime or systemd) is what the operator granted.
absl::StatusOr<OpenFilesLimit> RaiseOpenFilesLimit();

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_NETWORK_OPEN_FILES_LIMIT_H_
