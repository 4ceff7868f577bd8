#include "client/json_writer.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace rbplan::client {

void JsonWriter::AppendQuoted(absl::string_view text) {
  out_ += '"';
  for (const char c : text) {
    const unsigned char byte = static_cast<unsigned char>(c);
    switch (c) {
      case '"':
        out_ += "\\\"";
        break;
      case '\\':
        out_ += "\\\\";
        break;
      case '\n':
        out_ += "\\n";
        break;
      case '\r':
        out_ += "\\r";
        break;
      case '\t':
        out_ += "\\t";
        break;
      case '<':
      case '>':
      case '&':
        if (style_.escape_html) {
          absl::StrAppendFormat(&out_, "\\u%04x", byte);
        } else {
          out_ += c;
        }
        break;
      default:
        if (byte < 0x20) {
          absl::StrAppendFormat(&out_, "\\u%04x", byte);
        } else {
          out_ += c;  // UTF-8 passes through unchanged
        }
    }
  }
  out_ += '"';
}

void JsonWriter::Indent() {
  if (style_.layout != JsonLayout::kIndented) return;
  out_ += '\n';
  out_.append(2 * has_element_.size(), ' ');
}

void JsonWriter::BeforeValue() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (has_element_.empty()) return;  // the top-level value
  if (has_element_.back()) out_ += ',';
  has_element_.back() = true;
  Indent();
}

void JsonWriter::Open(char bracket) {
  BeforeValue();
  out_ += bracket;
  has_element_.push_back(false);
}

void JsonWriter::Close(char bracket) {
  const bool had_elements = !has_element_.empty() && has_element_.back();
  if (!has_element_.empty()) has_element_.pop_back();
  if (had_elements) Indent();
  out_ += bracket;
}

JsonWriter& JsonWriter::BeginObject() {
  Open('{');
  return *this;
}
JsonWriter& JsonWriter::EndObject() {
  Close('}');
  return *this;
}
JsonWriter& JsonWriter::BeginArray() {
  Open('[');
  return *this;
}
JsonWriter& JsonWriter::EndArray() {
  Close(']');
  return *this;
}

JsonWriter& JsonWriter::Key(absl::string_view key) {
  BeforeValue();
  AppendQuoted(key);
  out_ += style_.layout == JsonLayout::kIndented ? ": " : ":";
  after_key_ = true;
  return *this;
}

JsonWriter& JsonWriter::String(absl::string_view value) {
  BeforeValue();
  AppendQuoted(value);
  return *this;
}

JsonWriter& JsonWriter::Number(double value) {
  if (!std::isfinite(value)) return Null();
  BeforeValue();
  switch (style_.numbers) {
    case JsonNumberFormat::kFixed6: {
      std::string text = absl::StrFormat("%.6f", value);
      // Trim trailing zeros (and a dangling point), keeping at least "0".
      while (!text.empty() && text.back() == '0') text.pop_back();
      if (!text.empty() && text.back() == '.') text.pop_back();
      if (text.empty() || text == "-") text = "0";
      if (text == "-0") text = "0";
      out_ += text;
      break;
    }
    case JsonNumberFormat::kSignificant9:
      absl::StrAppendFormat(&out_, "%.9g", value);
      break;
  }
  return *this;
}

JsonWriter& JsonWriter::Int(int64_t value) {
  BeforeValue();
  absl::StrAppend(&out_, value);
  return *this;
}

JsonWriter& JsonWriter::Uint(uint64_t value) {
  BeforeValue();
  absl::StrAppend(&out_, value);
  return *this;
}

JsonWriter& JsonWriter::Bool(bool value) {
  BeforeValue();
  out_ += value ? "true" : "false";
  return *this;
}

JsonWriter& JsonWriter::Null() {
  BeforeValue();
  out_ += "null";
  return *this;
}

std::string JsonWriter::Finish() const {
  if (style_.layout == JsonLayout::kIndented && has_element_.empty() && !out_.empty()) {
    return out_ + "\n";
  }
  return out_;
}

}  // namespace rbplan::client
