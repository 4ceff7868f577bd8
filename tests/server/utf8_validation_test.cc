// The strict UTF-8 check the request decoder runs before protobuf's parser:
// hand-built sequences at every boundary of Unicode's Table 3-7, and the
// same answer as protobuf's own check (the one its parser applies) over
// every short byte string and many random ones.

#include "wire/utf8_validation.h"

#include <google/protobuf/stubs/common.h>
#include <gtest/gtest.h>

#include <optional>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/escaping.h"

namespace rbplan::server {
namespace {

// protobuf's answer, as an offset: the length of the valid prefix.
std::optional<size_t> ProtobufAnswer(const std::string& text) {
  const int valid = google::protobuf::internal::UTF8SpnStructurallyValid(text);
  if (static_cast<size_t>(valid) == text.size()) return std::nullopt;
  return static_cast<size_t>(valid);
}

TEST(FindInvalidUtf8Test, AcceptsWellFormedText) {
  const std::vector<std::string> valid = {
      "",
      "sessions/robot-1",
      std::string("a\0b", 3),  // NUL is a character
      "\x7f",
      "\xc2\x80",               // U+0080, the first 2-byte character
      "\xc3\xa9",               // é
      "\xdf\xbf",               // U+07FF
      "\xe0\xa0\x80",           // U+0800, the first 3-byte character
      "\xe2\x82\xac",           // €
      "\xed\x9f\xbf",           // U+D7FF, just below the surrogates
      "\xee\x80\x80",           // U+E000, just above them
      "\xef\xbf\xbf",           // U+FFFF (a noncharacter, but well-formed)
      "\xf0\x90\x80\x80",       // U+10000, the first 4-byte character
      "\xf0\x9f\x98\x80",       // 😀
      "\xf4\x8f\xbf\xbf",       // U+10FFFF, the last code point
      "\xce\xb8 = \xcf\x80/4",  // θ = π/4
  };
  for (const std::string& text : valid) {
    EXPECT_EQ(FindInvalidUtf8(text), std::nullopt) << absl::CHexEscape(text);
  }
}

TEST(FindInvalidUtf8Test, FindsTheFirstBadByte) {
  struct Case {
    std::string text;
    size_t offset;
    const char* why;
  };
  const std::vector<Case> cases = {
      {"sessions/\xff\xfe", 9, "never in UTF-8"},
      {"\x80", 0, "a continuation byte first"},
      {"ab\xbf", 2, "a stray continuation byte"},
      {"\xc0\x80", 0, "overlong NUL"},
      {"\xc0\xaf", 0, "overlong '/'"},
      {"\xc1\xbf", 0, "overlong U+007F"},
      {"\xe0\x80\x80", 0, "overlong 3-byte NUL"},
      {"\xe0\x9f\xbf", 0, "overlong U+07FF"},
      {"\xf0\x80\x80\x80", 0, "overlong 4-byte NUL"},
      {"\xf0\x8f\xbf\xbf", 0, "overlong U+FFFF"},
      {"\xed\xa0\x80", 0, "U+D800, a high surrogate"},
      {"x\xed\xbf\xbf", 1, "U+DFFF, a low surrogate"},
      {"\xed\xa0\xbd\xed\xb8\x80", 0, "a CESU-8 surrogate pair"},
      {"\xf4\x90\x80\x80", 0, "U+110000, past the last code point"},
      {"\xf5\x80\x80\x80", 0, "lead byte F5"},
      {"\xf8\x88\x80\x80\x80", 0, "a 5-byte form"},
      {"\xfe", 0, "FE"},
      {"ok\xe2\x82", 2, "a 3-byte sequence cut short"},
      {"\xf0\x9f\x98", 0, "a 4-byte sequence cut short"},
      {"\xc3", 0, "a lead byte at the end"},
      {"\xc3"
       "a",
       0, "a lead byte before ASCII"},
      {"\xe2\x82\x41", 0, "a bad third byte"},
      {"\xf0\x9f\x98\x41", 0, "a bad fourth byte"},
      {"\xc3\xa9\xc3\xa9\xff", 4, "after two good characters"},
  };
  for (const Case& c : cases) {
    EXPECT_EQ(FindInvalidUtf8(c.text), c.offset) << c.why << ": " << absl::CHexEscape(c.text);
  }
}

// The decoder must refuse exactly what protobuf's parser refuses: stricter
// would turn away requests protobuf accepts, looser would let protobuf log.
TEST(FindInvalidUtf8Test, AgreesWithProtobufOnEveryTwoAndThreeByteString) {
  std::string text(2, '\0');
  for (int a = 0; a < 256; ++a) {
    for (int b = 0; b < 256; ++b) {
      text[0] = static_cast<char>(a);
      text[1] = static_cast<char>(b);
      ASSERT_EQ(FindInvalidUtf8(text), ProtobufAnswer(text)) << absl::CHexEscape(text);
    }
  }
  text.assign(3, '\0');
  // Every 3-byte string whose first byte leads a 2-, 3- or 4-byte sequence.
  for (int a = 0xC0; a < 256; ++a) {
    for (int b = 0; b < 256; ++b) {
      for (int c = 0; c < 256; ++c) {
        text[0] = static_cast<char>(a);
        text[1] = static_cast<char>(b);
        text[2] = static_cast<char>(c);
        ASSERT_EQ(FindInvalidUtf8(text), ProtobufAnswer(text)) << absl::CHexEscape(text);
      }
    }
  }
}

TEST(FindInvalidUtf8Test, AgreesWithProtobufOnFourByteForms) {
  // Every lead and second byte, the third and fourth at the edges of the
  // continuation range.
  const std::vector<int> edges = {0x00, 0x7F, 0x80, 0x8F, 0x90, 0x9F, 0xA0, 0xBF, 0xC0, 0xFF};
  std::string text(4, '\0');
  for (int a = 0xE0; a < 256; ++a) {
    for (int b = 0; b < 256; ++b) {
      for (const int c : edges) {
        for (const int d : edges) {
          text = {static_cast<char>(a), static_cast<char>(b), static_cast<char>(c),
                  static_cast<char>(d)};
          ASSERT_EQ(FindInvalidUtf8(text), ProtobufAnswer(text)) << absl::CHexEscape(text);
        }
      }
    }
  }
}

TEST(FindInvalidUtf8Test, AgreesWithProtobufOnRandomStrings) {
  // Bytes drawn mostly from the interesting ranges, so that long valid runs
  // and every kind of error occur; longer than 8 bytes so that protobuf's
  // ASCII fast path is exercised too.
  const std::vector<unsigned char> alphabet = {'a',  'z',  0x00, 0x7F, 0x80, 0x8F, 0x90, 0x9F,
                                               0xA0, 0xBF, 0xC0, 0xC2, 0xDF, 0xE0, 0xE1, 0xED,
                                               0xEF, 0xF0, 0xF1, 0xF4, 0xF5, 0xFF};
  std::mt19937 random(20261216);
  std::uniform_int_distribution<size_t> pick(0, alphabet.size() - 1);
  std::uniform_int_distribution<int> length(0, 24);
  for (int i = 0; i < 200000; ++i) {
    std::string text(static_cast<size_t>(length(random)), '\0');
    for (char& c : text) c = static_cast<char>(alphabet[pick(random)]);
    ASSERT_EQ(FindInvalidUtf8(text), ProtobufAnswer(text)) << absl::CHexEscape(text);
  }
}

}  // namespace
}  // namespace rbplan::server
