#ifndef RBPLAN_WIRE_UTF8_VALIDATION_H_
#define RBPLAN_WIRE_UTF8_VALIDATION_H_

#include <cstddef>
#include <optional>

#include "absl/strings/string_view.h"

namespace rbplan::server {

// The offset of the first byte of the first ill-formed sequence in `text`
// (equivalently, the length of its longest well-formed prefix), or nullopt
// when all of `text` is well-formed UTF-8. Strict, as the Unicode standard
// (Table 3-7) and protobuf's parser are: overlong forms, UTF-16 surrogates
// (U+D800..U+DFFF), code points above U+10FFFF, stray continuation bytes and
// truncated sequences are all ill-formed. NUL is a character like any other.
std::optional<size_t> FindInvalidUtf8(absl::string_view text);

}  // namespace rbplan::server

#endif  // RBPLAN_WIRE_UTF8_VALIDATION_H_
