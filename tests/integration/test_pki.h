#ifndef RBPLAN_TESTS_INTEGRATION_TEST_PKI_H_
#define RBPLAN_TESTS_INTEGRATION_TEST_PKI_H_

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "absl/strings/str_cat.h"
#include "tests/support/scoped_temp_directory.h"

namespace rbplan::testing {

// A folder of PEM files made by openssl: CAs, and certificates each CA signs.
class Pki {
 public:
  std::string Path(const std::string& name) const { return dir_.File(name); }

  // ca.pem and ca.key.
  void MakeCa(const std::string& ca) {
    Run(absl::StrCat("openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes",
                     " -keyout ", Path(ca + ".key"), " -out ", Path(ca + ".pem"),
                     " -days 2 -subj /CN=", ca));
  }
  // name.pem and name.key signed by `ca`, for 127.0.0.1 and localhost, with
  // common name `name` (a principal under mutual TLS);
  // days 0: expired a second after it is made.
  void MakeCert(const std::string& name, const std::string& ca, int days = 2) {
    const std::string extensions = Path(name + ".ext");
    std::ofstream(extensions) << "subjectAltName=IP:127.0.0.1,DNS:localhost\n";
    Run(absl::StrCat("openssl req -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes",
                     " -keyout ", Path(name + ".key"), " -out ", Path(name + ".csr"),
                     " -subj /CN=", name));
    Run(absl::StrCat("openssl x509 -req -in ", Path(name + ".csr"), " -CA ", Path(ca + ".pem"),
                     " -CAkey ", Path(ca + ".key"), " -CAcreateserial -out ", Path(name + ".pem"),
                     " -days ", days, " -extfile ", extensions));
  }

 private:
  static void Run(const std::string& command) {
    const int code = std::system((command + " >/dev/null 2>&1").c_str());
    ASSERT_EQ(code, 0) << command;
  }
  ScopedTempDirectory dir_{"rbplan-tls"};
};

}  // namespace rbplan::testing

#endif  // RBPLAN_TESTS_INTEGRATION_TEST_PKI_H_
