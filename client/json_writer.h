#ifndef RBPLAN_CLIENT_JSON_WRITER_H_
#define RBPLAN_CLIENT_JSON_WRITER_H_

// A minimal streaming JSON writer: objects, arrays, strings, numbers,
// booleans, null. Commas and escaping are its business, so that the code
// using it cannot emit invalid JSON. Non-finite numbers (which JSON cannot
// hold) are written as null.
//
// The documents the client programs write are small and fixed in shape, so a
// JSON library would be more than it saves. Its users want different JSON,
// though: the load report (client/load/json_writer.h) is a file people read,
// the viewer's document (client/viewer/viewer_document.cc) sits inside an
// HTML page; JsonStyle says which, so that each keeps its output.

#include <cstdint>
#include <string>
#include <vector>

#include "absl/strings/string_view.h"

namespace rbplan::client {

enum class JsonLayout {
  // Every element on its own line, indented two spaces per level, ": " after
  // a key, and a final newline once the outermost value is closed: a file to
  // read or print.
  kIndented,
  // No whitespace at all: the smallest text, for a machine.
  kCompact,
};

enum class JsonNumberFormat {
  // "%.6f" with trailing zeros and a dangling point dropped, and -0 as 0:
  // exact for ms with ns resolution and easier to read than %.17g (which
  // gives 0.30000000000000004 for 0.3). Large values keep all their digits.
  kFixed6,
  // "%.9g": 9 significant digits, exponent notation when it is shorter.
  kSignificant9,
};

struct JsonStyle {
  JsonLayout layout = JsonLayout::kIndented;
  JsonNumberFormat numbers = JsonNumberFormat::kFixed6;
  // Also write '<', '>' and '&' in strings as \u escapes, so that the JSON
  // can sit inside an HTML <script> element whatever a string holds
  // ("</script>" cannot end it).
  bool escape_html = false;
};

class JsonWriter {
 public:
  explicit JsonWriter(JsonStyle style) : style_(style) {}

  JsonWriter& BeginObject();
  JsonWriter& EndObject();
  JsonWriter& BeginArray();
  JsonWriter& EndArray();
  // Inside an object: the next value's key.
  JsonWriter& Key(absl::string_view key);
  JsonWriter& String(absl::string_view value);
  JsonWriter& Number(double value);
  JsonWriter& Int(int64_t value);
  JsonWriter& Uint(uint64_t value);
  JsonWriter& Bool(bool value);
  JsonWriter& Null();

  // The document so far (kIndented: with the final newline once the
  // outermost value is closed).
  std::string Finish() const;

 private:
  // Before any value: the comma and indentation it needs.
  void BeforeValue();
  void Open(char bracket);
  void Close(char bracket);
  // kIndented: a line break and the current level's indentation.
  void Indent();
  void AppendQuoted(absl::string_view text);

  JsonStyle style_;
  std::string out_;
  // Per open container: whether it already holds an element.
  std::vector<bool> has_element_;
  bool after_key_ = false;
};

}  // namespace rbplan::client

#endif  // RBPLAN_CLIENT_JSON_WRITER_H_
