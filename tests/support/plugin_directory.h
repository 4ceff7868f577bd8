#ifndef RBPLAN_TESTS_SUPPORT_PLUGIN_DIRECTORY_H_
#define RBPLAN_TESTS_SUPPORT_PLUGIN_DIRECTORY_H_

#include <sys/stat.h>

#include <filesystem>
#include <string>

#include "tests/support/scoped_temp_directory.h"

namespace rbplan::testing {

// A fresh directory (mode 0755) holding copies of plug-ins with chosen
// modes: the loader's checks are about the files it is given, not about
// how the build tree happens to be made.
class PluginDirectory {
 public:
  PluginDirectory() { chmod(directory_.path().c_str(), 0755); }
  std::string Add(const std::string& built, const std::string& name, mode_t mode = 0755) {
    const std::filesystem::path target = directory_.path() / name;
    std::filesystem::copy_file(built, target,
                               std::filesystem::copy_options::overwrite_existing);
    chmod(target.c_str(), mode);
    return target.string();
  }
  std::string path() const { return directory_.path().string(); }

 private:
  ScopedTempDirectory directory_{"rbplan-plugins"};
};

}  // namespace rbplan::testing

#endif  // RBPLAN_TESTS_SUPPORT_PLUGIN_DIRECTORY_H_
