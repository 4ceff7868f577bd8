#ifndef RBPLAN_TESTS_INTEGRATION_TEST_TOKENS_H_
#define RBPLAN_TESTS_INTEGRATION_TEST_TOKENS_H_

// Token files for the server's --auth-tokens, written the way an operator
// would: the SHA-256 of each token (OpenSSL's, not the server's code).

#include <openssl/sha.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace rbplan::testing {

inline std::string Sha256Hex(const std::string& token) {
  unsigned char digest[SHA256_DIGEST_LENGTH];
  SHA256(reinterpret_cast<const unsigned char*>(token.data()), token.size(), digest);
  std::string hex;
  for (unsigned char byte : digest) absl::StrAppendFormat(&hex, "%02x", byte);
  return hex;
}

struct TokenEntry {
  std::string token;
  std::string principal;
  // "ROLE_ADMIN", "ROLE_METRICS"; empty: an ordinary caller.
  std::string role;
};

inline void WriteTokenFile(const std::string& path, const std::vector<TokenEntry>& entries) {
  std::string json = "{\"tokens\": [";
  for (size_t i = 0; i < entries.size(); ++i) {
    absl::StrAppend(&json, i > 0 ? ", " : "", "{\"sha256\": \"", Sha256Hex(entries[i].token),
                    "\", \"principal\": \"", entries[i].principal, "\"",
                    entries[i].role.empty() ? "" : ", \"role\": \"" + entries[i].role + "\"",
                    "}");
  }
  json += "]}\n";
  // Written whole and renamed into place, as an operator's tooling would.
  const std::string temporary = path + ".new";
  std::ofstream(temporary) << json;
  std::filesystem::rename(temporary, path);
}

}  // namespace rbplan::testing

#endif  // RBPLAN_TESTS_INTEGRATION_TEST_TOKENS_H_
