#ifndef RBPLAN_TESTS_SUPPORT_SCOPED_TEMP_DIRECTORY_H_
#define RBPLAN_TESTS_SUPPORT_SCOPED_TEMP_DIRECTORY_H_

#include <stdlib.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace rbplan::testing {

// A fresh directory of a test's own under the system's temporary one
// (mkdtemp: mode 0700, a name no other test has), removed with everything in
// it when this goes. A directory that cannot be made ends the test program:
// no test can run without it.
class ScopedTempDirectory {
 public:
  // `prefix` "rbplan-store" gives /tmp/rbplan-store-XXXXXX.
  explicit ScopedTempDirectory(const std::string& prefix) {
    std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "-XXXXXX")).string();
    if (mkdtemp(pattern.data()) == nullptr) {
      std::perror(("mkdtemp " + pattern).c_str());
      std::abort();
    }
    path_ = pattern;
  }
  ~ScopedTempDirectory() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScopedTempDirectory(const ScopedTempDirectory&) = delete;
  ScopedTempDirectory& operator=(const ScopedTempDirectory&) = delete;

  const std::filesystem::path& path() const { return path_; }
  // The path of `name` inside it.
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace rbplan::testing

#endif  // RBPLAN_TESTS_SUPPORT_SCOPED_TEMP_DIRECTORY_H_
