#include "server/network/open_files_limit.h"

#include <sys/resource.h>

#include <cerrno>
#include <cstring>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace rbplan::server {
namespace {

std::string LimitText(uint64_t value) {
  return value == static_cast<uint64_t>(RLIM_INFINITY) ? "unlimited" : absl::StrCat(value);
}

}  // namespace

std::string OpenFilesLimit::Describe() const {
  if (now == before) {
    return absl::StrCat("open files limit ", LimitText(now),
                        now == hard ? " (the hard limit)"
                                    : absl::StrCat(" (hard limit ", LimitText(hard), ")"));
  }
  return absl::StrCat("open files limit ", LimitText(now), " (raised from ", LimitText(before),
                      now == hard ? " to the hard limit)" : ")");
}

absl::StatusOr<OpenFilesLimit> RaiseOpenFilesLimit() {
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) != 0) {
    return absl::InternalError(absl::StrCat("getrlimit(RLIMIT_NOFILE): ", std::strerror(errno)));
  }
  OpenFilesLimit result{limit.rlim_cur, limit.rlim_cur, limit.rlim_max};
  if (limit.rlim_cur == limit.rlim_max) return result;
  rlimit raised = limit;
  raised.rlim_cur = limit.rlim_max;
  if (setrlimit(RLIMIT_NOFILE, &raised) != 0) {
    // Linux refuses more than fs.nr_open even when the hard limit says
    // unlimited.
    return absl::InternalError(absl::StrCat("setrlimit(RLIMIT_NOFILE) to ",
                                            LimitText(limit.rlim_max), ": ", std::strerror(errno),
                                            "; keeping ", LimitText(limit.rlim_cur)));
  }
  result.now = raised.rlim_cur;
  return result;
}

}  // namespace rbplan::server
