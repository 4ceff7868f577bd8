#include "core/util/command_line.h"

#include <algorithm>
#include <cstddef>

namespace rbplan {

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
