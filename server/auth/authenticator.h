#ifndef RBPLAN_SERVER_AUTH_AUTHENTICATOR_H_
#define RBPLAN_SERVER_AUTH_AUTHENTICATOR_H_

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "server/auth/principal.h"

namespace rbplan::server {

// How callers are authenticated (--auth-tokens, --auth-reload-interval;
// docs/SECURITY.md).
struct AuthOptions {
  // The token file (JSON, proto/rbplan/auth/v1/tokens.proto): SHA-256 of each
  // bearer token → principal and role. Empty: no tokens.
  std::string tokens_path;
  // How often the file is checked for changes; a token removed from it is
  // refused from then on, one added accepted. At least 100 ms.
  absl::Duration reload_interval = absl::Seconds(5);

  // INVALID_ARGUMENT naming the flag.
  absl::Status Validate() const;
};

// Decides who a call comes from.
//
// - With a token file, every call (but health checks, which gRPC answers
//   before rbplan sees them) must carry `authorization: Bearer <token>`
//   whose SHA-256 is in the file — compared in constant time against every
//   entry — and is that entry's principal. Missing or unknown:
//   UNAUTHENTICATED, saying which but never what was expected.
// - Without one, under mutual TLS the principal is the client certificate's
//   common name (TLS has already verified it).
// - Otherwise every call is the anonymous principal (the server as before).
//
// Thread-safe; the file is read again when it changes (an unreadable or
// invalid new version is ignored and the old tokens stay, reported by
// last_reload_error()).
class Authenticator {
 public:
  // Reads the token file. INVALID_ARGUMENT naming the file and the entry
  // when it is unreadable or an entry is malformed (a sha256 that is not 64
  // hex digits, an empty principal, a hash listed twice).
  static absl::StatusOr<std::unique_ptr<Authenticator>> Create(AuthOptions options);

  // `authorization`: the call's authorization metadata (nullopt: none);
  // `certificate_name`: the verified client certificate's common name
  // (empty: none).
  absl::StatusOr<Principal> Authenticate(std::optional<absl::string_view> authorization,
                                         absl::string_view certificate_name);

  bool uses_tokens() const { return !options_.tokens_path.empty(); }
  // Why the last reload of the token file was not taken; empty when it was.
  std::string last_reload_error() const;

 private:
  struct Entry {
    std::array<uint8_t, 32> sha256;
    Principal principal;
  };
  struct FileStamp {
    int64_t mtime_nanos = 0;
    int64_t size = -1;
    bool operator==(const FileStamp& other) const {
      return mtime_nanos == other.mtime_nanos && size == other.size;
    }
  };

  explicit Authenticator(AuthOptions options) : options_(std::move(options)) {}
  static absl::StatusOr<std::vector<Entry>> ReadTokenFile(const std::string& path);
  static FileStamp Stamp(const std::string& path);
  // Reloads the file when the interval has passed and it changed.
  void MaybeReload() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);

  const AuthOptions options_;
  mutable std::mutex mutex_;
  std::vector<Entry> entries_ ABSL_GUARDED_BY(mutex_);
  FileStamp stamp_ ABSL_GUARDED_BY(mutex_);
  absl::Time last_check_ ABSL_GUARDED_BY(mutex_) = absl::InfinitePast();
  std::string last_reload_error_ ABSL_GUARDED_BY(mutex_);
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_AUTH_AUTHENTICATOR_H_
