#include "client/load/proc_status.h"

#include <fstream>
#include <sstream>
#include <string>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace rbplan::load {

absl::StatusOr<int64_t> ParseVmRssKib(absl::string_view status_text) {
  for (absl::string_view line : absl::StrSplit(status_text, '\n')) {
    if (!absl::ConsumePrefix(&line, "VmRSS:")) continue;
    line = absl::StripAsciiWhitespace(line);
    // "12345 kB": the kernel always reports this field in kB (KiB).
    if (!absl::ConsumeSuffix(&line, "kB")) break;
    int64_t kib = 0;
    if (absl::SimpleAtoi(absl::StripAsciiWhitespace(line), &kib)) return kib;
    break;
  }
  return absl::NotFoundError("no \"VmRSS: N kB\" line");
}

absl::StatusOr<int64_t> ReadVmRssKib(int pid) {
  const std::string path = absl::StrCat("/proc/", pid, "/status");
  std::ifstream file(path);
  if (!file) return absl::NotFoundError(absl::StrCat("cannot read ", path));
  std::stringstream text;
  text << file.rdbuf();
  absl::StatusOr<int64_t> kib = ParseVmRssKib(text.str());
  if (!kib.ok()) return absl::NotFoundError(absl::StrCat(path, ": ", kib.status().message()));
  return kib;
}

}  // namespace rbplan::load
