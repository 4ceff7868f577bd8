#ifndef RBPLAN_CLIENT_LOAD_PROC_STATUS_H_
#define RBPLAN_CLIENT_LOAD_PROC_STATUS_H_

// The resident memory of a process on this machine, for reporting what a
// loopback server costs per session (docs/ARCHITECTURE.md, Performance targets:
// 10,000 RBPF-100 sessions in at most 1 GB).

#include <cstdint>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace rbplan::load {

// VmRSS of `pid` in KiB, from /proc/PID/status.
absl::StatusOr<int64_t> ReadVmRssKib(int pid);

// The "VmRSS:" figure (KiB) of a /proc/PID/status text.
absl::StatusOr<int64_t> ParseVmRssKib(absl::string_view status_text);

}  // namespace rbplan::load

#endif  // RBPLAN_CLIENT_LOAD_PROC_STATUS_H_
