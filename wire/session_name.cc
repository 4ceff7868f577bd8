#include "wire/session_name.h"

#include <cstdint>
#include <random>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "wire/status_conversion.h"

namespace rbplan::server {
namespace {

constexpr size_t kMinIdLength = 4;
constexpr size_t kMaxIdLength = 63;

bool IsIdCharacter(char c) { return absl::ascii_islower(c) || absl::ascii_isdigit(c) || c == '-'; }

// Checks the characters and length of an id, without the leading-letter rule
// that only applies to ids a caller chooses.
bool IsWellFormedId(absl::string_view id) {
  if (id.size() < kMinIdLength || id.size() > kMaxIdLength) return false;
  for (const char c : id) {
    if (!IsIdCharacter(c)) return false;
  }
  return true;
}

// std::random_device reads the kernel's CSPRNG (getrandom / /dev/urandom) on
// Linux with libstdc++; one is made per call, so that no generator state is
// shared between threads.
uint32_t RandomWord(std::random_device& device) { return static_cast<uint32_t>(device()); }

}  // namespace

std::string NewSessionId() {
  std::random_device device;
  std::string id;
  for (int i = 0; i < 4; ++i) absl::StrAppendFormat(&id, "%08x", RandomWord(device));
  return id;
}

uint64_t NewRandomSeed() {
  std::random_device device;
  return (static_cast<uint64_t>(RandomWord(device)) << 32) | RandomWord(device);
}

std::string QuotedInput(absl::string_view value) {
  constexpr size_t kShown = 64;
  if (value.size() <= kShown) return absl::StrCat("\"", value, "\"");
  return absl::StrCat("\"", Utf8Prefix(value, kShown), "…\" (", value.size(), " characters)");
}

absl::Status ValidateSessionId(absl::string_view id, absl::string_view field) {
  if (!IsWellFormedId(id) || !absl::ascii_islower(id.front())) {
    return absl::InvalidArgumentError(absl::StrCat(
        field, ": ", QuotedInput(id),
        " is not a valid id: 4 to 63 characters of [a-z0-9-], starting with a letter"));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> ParseSessionName(absl::string_view name, absl::string_view field) {
  if (name.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": required, e.g. \"sessions/{id}\""));
  }
  if (!absl::StartsWith(name, kSessionCollection) ||
      !IsWellFormedId(name.substr(kSessionCollection.size()))) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": ", QuotedInput(name), " is not a session name \"sessions/{id}\""));
  }
  return std::string(name);
}

absl::StatusOr<std::string> ParseBeliefName(absl::string_view name, absl::string_view field) {
  if (absl::EndsWith(name, kBeliefSuffix)) name.remove_suffix(kBeliefSuffix.size());
  return ParseSessionName(name, field);
}

}  // namespace rbplan::server
