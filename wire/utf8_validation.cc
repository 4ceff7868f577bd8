#include "wire/utf8_validation.h"

#include <cstdint>

namespace rbplan::server {
namespace {

bool InRange(uint8_t byte, uint8_t low, uint8_t high) { return byte >= low && byte <= high; }

// The length of the well-formed sequence at the start of `text`, or 0 when
// there is none. The allowed range of the second byte depends on the first
// (Unicode Table 3-7): that is what rules out overlongs (E0 80..9F, F0
// 80..8F), surrogates (ED A0..BF) and code points past U+10FFFF (F4 90..).
size_t SequenceLength(absl::string_view text) {
  const auto byte = [&text](size_t i) { return static_cast<uint8_t>(text[i]); };
  const uint8_t lead = byte(0);
  if (lead <= 0x7F) return 1;
  size_t length;
  uint8_t second_low = 0x80;
  uint8_t second_high = 0xBF;
  if (InRange(lead, 0xC2, 0xDF)) {
    length = 2;
  } else if (InRange(lead, 0xE0, 0xEF)) {
    length = 3;
    if (lead == 0xE0) second_low = 0xA0;
    if (lead == 0xED) second_high = 0x9F;
  } else if (InRange(lead, 0xF0, 0xF4)) {
    length = 4;
    if (lead == 0xF0) second_low = 0x90;
    if (lead == 0xF4) second_high = 0x8F;
  } else {
    // 80..BF (a continuation byte), C0, C1 (overlong 2-byte forms), F5..FF.
    return 0;
  }
  if (text.size() < length || !InRange(byte(1), second_low, second_high)) return 0;
  for (size_t i = 2; i < length; ++i) {
    if (!InRange(byte(i), 0x80, 0xBF)) return 0;
  }
  return length;
}

}  // namespace

std::optional<size_t> FindInvalidUtf8(absl::string_view text) {
  size_t offset = 0;
  while (offset < text.size()) {
    // ASCII, the common case, one byte at a time without the table.
    if (static_cast<uint8_t>(text[offset]) <= 0x7F) {
      ++offset;
      continue;
    }
    const size_t length = SequenceLength(text.substr(offset));
    if (length == 0) return offset;
    offset += length;
  }
  return std::nullopt;
}

}  // namespace rbplan::server
