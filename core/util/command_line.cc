#include "core/util/command_line.h"

#include <errno.h>  // program_invocation_short_name (glibc)

#include <algorithm>
#include <cstddef>
#include <string>

#include "absl/flags/usage_config.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "core/version/version.h"

namespace rbplan {

void ListOwnFlagsInHelp() {
  absl::FlagsUsageConfig config;
  const auto own = [](absl::string_view filename) { return !absl::StrContains(filename, "absl/"); };
  config.contains_helpshort_flags = own;
  config.contains_help_flags = own;
  // "Flags from server/main.cc", not the build machine's absolute path; absl's
  // own files keep their "absl/" (the filters see the normalized name).
  config.normalize_filename = [](absl::string_view filename) {
    if (const size_t absl_dir = filename.find("absl/"); absl_dir != absl::string_view::npos) {
      return std::string(filename.substr(absl_dir));
    }
    const size_t last = filename.rfind('/');
    const size_t before = last == absl::string_view::npos || last == 0
                              ? absl::string_view::npos
                              : filename.rfind('/', last - 1);
    return std::string(before == absl::string_view::npos ? filename
                                                         : filename.substr(before + 1));
  };
  // --version: "rbplan-server 0.1.0", the project version every program and
  // package shares (absl's default prints the program name alone). Set here
  // because every program calls this function before parsing its flags.
  config.version_string = [] {
    return absl::StrCat(program_invocation_short_name, " ", kVersion, "\n");
  };
  absl::SetFlagsUsageConfig(config);
}

std::vector<std::string> WithUnderscoreFlagNames(int argc, const char* const* argv) {
  std::vector<std::string> args(argv, argv + argc);
  for (size_t i = 1; i < args.size(); ++i) {
    std::string& arg = args[i];
    // absl stops parsing flags at a bare "--": what follows is positional.
    if (arg == "--") break;
    if (arg.size() < 3 || arg.compare(0, 2, "--") != 0) continue;
    const size_t name_end = std::min(arg.find('='), arg.size());
    for (size_t j = 2; j < name_end; ++j) {
      if (arg[j] == '-') arg[j] = '_';
    }
  }
  return args;
}

UnderscoreFlagArgv::UnderscoreFlagArgv(int argc, const char* const* argv)
    : args_(WithUnderscoreFlagNames(argc, argv)) {
  pointers_.reserve(args_.size() + 1);
  for (std::string& arg : args_) pointers_.push_back(arg.data());
  pointers_.push_back(nullptr);
}

}  // namespace rbplan
