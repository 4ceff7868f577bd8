#include "server/auth/authenticator.h"

#include <google/protobuf/util/json_util.h>
#include <openssl/crypto.h>
#include <openssl/sha.h>
#include <sys/stat.h>

#include <fstream>
#include <set>
#include <sstream>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "rbplan/auth/v1/tokens.pb.h"

namespace rbplan::server {
namespace {

constexpr absl::string_view kBearer = "Bearer ";

std::array<uint8_t, 32> Sha256(absl::string_view text) {
  std::array<uint8_t, 32> digest{};
  SHA256(reinterpret_cast<const unsigned char*>(text.data()), text.size(), digest.data());
  return digest;
}

// 64 lowercase or uppercase hex digits → 32 bytes.
bool ParseHexDigest(absl::string_view hex, std::array<uint8_t, 32>* digest) {
  if (hex.size() != 64) return false;
  for (size_t i = 0; i < 32; ++i) {
    int byte = 0;
    for (int half = 0; half < 2; ++half) {
      const char c = absl::ascii_tolower(hex[2 * i + half]);
      int value;
      if (c >= '0' && c <= '9') {
        value = c - '0';
      } else if (c >= 'a' && c <= 'f') {
        value = c - 'a' + 10;
      } else {
        return false;
      }
      byte = byte * 16 + value;
    }
    (*digest)[i] = static_cast<uint8_t>(byte);
  }
  return true;
}

}  // namespace

absl::Status AuthOptions::Validate() const {
  if (reload_interval < absl::Milliseconds(100) || reload_interval == absl::InfiniteDuration()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--auth-reload-interval: must be finite and >= 100ms, got ",
                     absl::FormatDuration(reload_interval)));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<Authenticator>> Authenticator::Create(AuthOptions options) {
  if (absl::Status status = options.Validate(); !status.ok()) return status;
  std::unique_ptr<Authenticator> authenticator(new Authenticator(std::move(options)));
  if (authenticator->uses_tokens()) {
    const std::string& path = authenticator->options_.tokens_path;
    absl::StatusOr<std::vector<Entry>> entries = ReadTokenFile(path);
    if (!entries.ok()) return entries.status();
    std::lock_guard lock(authenticator->mutex_);
    authenticator->entries_ = *std::move(entries);
    authenticator->stamp_ = Stamp(path);
    authenticator->last_check_ = absl::Now();
  }
  return authenticator;
}

Authenticator::FileStamp Authenticator::Stamp(const std::string& path) {
  struct stat info {};
  if (stat(path.c_str(), &info) != 0) return FileStamp{};
  return FileStamp{int64_t{info.st_mtim.tv_sec} * 1000000000 + info.st_mtim.tv_nsec,
                   static_cast<int64_t>(info.st_size)};
}

absl::StatusOr<std::vector<Authenticator::Entry>> Authenticator::ReadTokenFile(
    const std::string& path) {
  std::ifstream file(path);
  if (!file.good()) {
    return absl::InvalidArgumentError(absl::StrCat("--auth-tokens: cannot read \"", path, "\""));
  }
  std::ostringstream text;
  text << file.rdbuf();
  rbplan::auth::v1::TokenFile parsed;
  google::protobuf::util::JsonParseOptions json;
  json.ignore_unknown_fields = false;
  if (const auto status = google::protobuf::util::JsonStringToMessage(text.str(), &parsed, json);
      !status.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("--auth-tokens: \"", path,
                                                   "\" is not a token file: ",
                                                   std::string(status.message())));
  }
  std::vector<Entry> entries;
  std::set<std::array<uint8_t, 32>> seen;
  for (int i = 0; i < parsed.tokens_size(); ++i) {
    const rbplan::auth::v1::Token& token = parsed.tokens(i);
    const std::string where = absl::StrCat("--auth-tokens: \"", path, "\" tokens[", i, "]");
    Entry entry;
    if (!ParseHexDigest(token.sha256(), &entry.sha256)) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ".sha256: must be 64 hex digits (the SHA-256 of the token)"));
    }
    if (token.principal().empty()) {
      return absl::InvalidArgumentError(absl::StrCat(where, ".principal: must not be empty"));
    }
    if (!seen.insert(entry.sha256).second) {
      return absl::InvalidArgumentError(absl::StrCat(where, ".sha256: listed twice"));
    }
    entry.principal.name = token.principal();
    entry.principal.admin = token.role() == rbplan::auth::v1::ROLE_ADMIN;
    entry.principal.metrics_only = token.role() == rbplan::auth::v1::ROLE_METRICS;
    entries.push_back(std::move(entry));
  }
  return entries;
}

void Authenticator::MaybeReload() {
  const absl::Time now = absl::Now();
  if (now - last_check_ < options_.reload_interval) return;
  last_check_ = now;
  const FileStamp stamp = Stamp(options_.tokens_path);
  if (stamp == stamp_) return;
  absl::StatusOr<std::vector<Entry>> entries = ReadTokenFile(options_.tokens_path);
  if (!entries.ok()) {
    // Keep serving the tokens that were valid; try the file again when it
    // changes.
    last_reload_error_ = std::string(entries.status().message());
    stamp_ = stamp;
    return;
  }
  entries_ = *std::move(entries);
  stamp_ = stamp;
  last_reload_error_.clear();
}

absl::StatusOr<Principal> Authenticator::Authenticate(
    std::optional<absl::string_view> authorization, absl::string_view certificate_name) {
  if (!uses_tokens()) {
    Principal principal;
    principal.name = std::string(certificate_name);
    return principal;
  }
  if (!authorization.has_value() || authorization->empty()) {
    return absl::UnauthenticatedError(
        "missing credentials: send the metadata \"authorization: Bearer <token>\"");
  }
  if (!absl::StartsWith(*authorization, kBearer)) {
    return absl::UnauthenticatedError(
        "the authorization metadata must be \"Bearer <token>\"");
  }
  const std::array<uint8_t, 32> presented = Sha256(authorization->substr(kBearer.size()));
  std::lock_guard lock(mutex_);
  MaybeReload();
  // Every entry is compared, in constant time, whatever matches: the time
  // taken tells nothing about which hash (or how much of one) matched.
  const Entry* found = nullptr;
  for (const Entry& entry : entries_) {
    if (CRYPTO_memcmp(entry.sha256.data(), presented.data(), presented.size()) == 0) {
      found = &entry;
    }
  }
  if (found == nullptr) return absl::UnauthenticatedError("the bearer token is not valid");
  return found->principal;
}

std::string Authenticator::last_reload_error() const {
  std::lock_guard lock(mutex_);
  return last_reload_error_;
}

}  // namespace rbplan::server
