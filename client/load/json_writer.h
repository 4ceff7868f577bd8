#ifndef RBPLAN_CLIENT_LOAD_JSON_WRITER_H_
#define RBPLAN_CLIENT_LOAD_JSON_WRITER_H_

// A minimal streaming JSON writer for the load report: objects, arrays,
// strings, numbers, booleans, null, indented two spaces. Commas and escaping
// are its business, so that the report code cannot emit invalid JSON. Non-
// finite numbers (which JSON cannot hold) are written as null.

#include <cstdint>
#include <string>
#include <vector>

#include "absl/strings/string_view.h"

namespace rbplan::load {

class JsonWriter {
 public:
  JsonWriter& BeginObject();
  JsonWriter& EndObject();
  JsonWriter& BeginArray();
  JsonWriter& EndArray();
  // Inside an object: the next value's key.
  JsonWriter& Key(absl::string_view key);
  JsonWriter& String(absl::string_view value);
  JsonWriter& Number(double value);
  JsonWriter& Int(int64_t value);
  JsonWriter& Bool(bool value);
  JsonWriter& Null();

  // The document so far, with a final newline once the outermost value is
  // closed.
  std::string Finish() const;

  static std::string Quote(absl::string_view text);

 private:
  // Before any value: the comma and indentation it needs.
  void BeforeValue();
  void Open(char bracket);
  void Close(char bracket);
  void Indent();

  std::string out_;
  // Per open container: whether it already holds an element.
  std::vector<bool> has_element_;
  bool after_key_ = false;
};

}  // namespace rbplan::load

#endif  // RBPLAN_CLIENT_LOAD_JSON_WRITER_H_
