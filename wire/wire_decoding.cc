#include "wire/wire_decoding.h"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/wire_format_lite.h>

#include <algorithm>
#include <climits>
#include <cstdint>
#include <map>
#include <vector>

#include "absl/strings/str_cat.h"
#include "wire/utf8_validation.h"

namespace rbplan::server {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;
using google::protobuf::internal::WireFormatLite;

// Walks one serialized message field by field, as protobuf's parser reads
// it, and stops at the first bad string or the first byte the parser would
// refuse. The stream's recursion budget is protobuf's default of 100 nested
// messages, the same as the parser's, so hostile nesting cannot exhaust the
// stack. The walk is never stricter than the parser (it refuses only what
// the parser refuses; tests/server/wire_decoding_test.cc compares the two on
// mutated requests), so a well-formed request always reaches the parser.
class Utf8Walker {
 public:
  enum class Result { kClean, kFound, kMalformed };

  explicit Utf8Walker(absl::string_view serialized)
      : serialized_(serialized),
        input_(reinterpret_cast<const uint8_t*>(serialized.data()),
               static_cast<int>(serialized.size())) {}

  // The fields of a message of `type`, up to the current limit (the end of
  // the message) or, inside a group, to the group's end tag.
  Result WalkFields(const Descriptor& type, int group_number) {
    // Elements seen so far of each repeated field, by field number: the next
    // element's index in the path.
    std::map<int, int> seen;
    while (true) {
      const uint32_t tag = input_.ReadTag();
      if (tag == 0) {
        // 0 is the end of the bytes or of the message's length, or a tag the
        // parser refuses (0, a broken varint).
        return input_.ConsumedEntireMessage() && group_number == 0 ? Result::kClean
                                                                   : Result::kMalformed;
      }
      const int number = WireFormatLite::GetTagFieldNumber(tag);
      const WireFormatLite::WireType wire_type = WireFormatLite::GetTagWireType(tag);
      if (number == 0) return Result::kMalformed;
      if (wire_type == WireFormatLite::WIRETYPE_END_GROUP) {
        return group_number != 0 && number == group_number ? Result::kClean : Result::kMalformed;
      }
      const FieldDescriptor* field = type.FindFieldByNumber(number);
      // A field sent with another wire type than its own is an unknown field
      // to the parser, which does not look inside.
      if (field != nullptr && wire_type == WireFormatLite::WIRETYPE_LENGTH_DELIMITED &&
          (field->type() == FieldDescriptor::TYPE_STRING ||
           field->type() == FieldDescriptor::TYPE_MESSAGE)) {
        Enter(*field, seen);
        const Result result =
            field->type() == FieldDescriptor::TYPE_STRING ? CheckString() : WalkMessage(*field);
        if (result != Result::kClean) return result;
        path_.pop_back();
      } else if (field != nullptr && wire_type == WireFormatLite::WIRETYPE_START_GROUP &&
                 field->type() == FieldDescriptor::TYPE_GROUP) {
        Enter(*field, seen);
        if (!input_.IncrementRecursionDepth()) return Result::kMalformed;
        const Result result = WalkFields(*field->message_type(), number);
        if (result != Result::kClean) return result;
        input_.DecrementRecursionDepth();
        path_.pop_back();
      } else if (!WireFormatLite::SkipField(&input_, tag)) {
        return Result::kMalformed;
      }
    }
  }

  // Meaningful after kFound.
  InvalidUtf8Field found() const {
    InvalidUtf8Field found{"", offset_, length_};
    for (const Step& step : path_) {
      if (!found.path.empty()) found.path += '.';
      found.path += step.field->name();
      if (step.index >= 0) absl::StrAppend(&found.path, "[", step.index, "]");
    }
    return found;
  }

 private:
  // One field on the way down to the one being read; the path is spelled
  // out only when a bad string is found.
  struct Step {
    const FieldDescriptor* field;
    int index;  // of the element in a repeated field; -1 for a singular one
  };

  void Enter(const FieldDescriptor& field, std::map<int, int>& seen) {
    path_.push_back({&field, field.is_repeated() ? seen[field.number()]++ : -1});
  }

  // Reads a length prefix that fits in what is left of the enclosing message.
  bool ReadLength(int* length) {
    uint32_t value = 0;
    if (!input_.ReadVarint32(&value)) return false;
    const int to_end = static_cast<int>(serialized_.size()) - input_.CurrentPosition();
    const int to_limit = input_.BytesUntilLimit();  // -1: no limit
    const int left = to_limit < 0 ? to_end : std::min(to_end, to_limit);
    if (value > static_cast<uint32_t>(left)) return false;
    *length = static_cast<int>(value);
    return true;
  }

  Result CheckString() {
    int length = 0;
    if (!ReadLength(&length)) return Result::kMalformed;
    const absl::string_view bytes =
        serialized_.substr(static_cast<size_t>(input_.CurrentPosition()), length);
    if (!input_.Skip(length)) return Result::kMalformed;
    const std::optional<size_t> bad = FindInvalidUtf8(bytes);
    if (!bad.has_value()) return Result::kClean;
    offset_ = *bad;
    length_ = bytes.size();
    return Result::kFound;
  }

  Result WalkMessage(const FieldDescriptor& field) {
    int length = 0;
    if (!ReadLength(&length)) return Result::kMalformed;
    const auto [limit, depth_left] = input_.IncrementRecursionDepthAndPushLimit(length);
    if (depth_left < 0) return Result::kMalformed;
    const Result result = WalkFields(*field.message_type(), 0);
    if (result == Result::kClean) input_.DecrementRecursionDepthAndPopLimit(limit);
    return result;
  }

  const absl::string_view serialized_;
  google::protobuf::io::CodedInputStream input_;
  std::vector<Step> path_;
  size_t offset_ = 0;
  size_t length_ = 0;
};

Utf8Walker::Result Walk(const Descriptor& type, absl::string_view serialized,
                        std::optional<InvalidUtf8Field>* found) {
  // The parser takes at most INT_MAX bytes; gRPC's message size limit keeps
  // requests far below that.
  if (serialized.size() > static_cast<size_t>(INT_MAX)) return Utf8Walker::Result::kMalformed;
  Utf8Walker walker(serialized);
  const Utf8Walker::Result result = walker.WalkFields(type, 0);
  if (result == Utf8Walker::Result::kFound) *found = walker.found();
  return result;
}

}  // namespace

std::optional<InvalidUtf8Field> FindInvalidUtf8Field(const Descriptor& type,
                                                     absl::string_view serialized) {
  std::optional<InvalidUtf8Field> found;
  Walk(type, serialized, &found);
  return found;
}

absl::Status ParseRequest(absl::string_view serialized, google::protobuf::Message* out,
                          absl::string_view field_prefix) {
  const Descriptor& type = *out->GetDescriptor();
  // The walk comes first so that the parser never meets a bad string: it
  // would log a line for each such request, and say only that parsing
  // failed. Nor does the parser see bytes the walk refuses: before it
  // notices that a sub-message or a string runs past its end, it reads (and
  // checks, and logs about) what lies there, out to the slop bytes past the
  // end of the input.
  std::optional<InvalidUtf8Field> bad;
  const Utf8Walker::Result walked = Walk(type, serialized, &bad);
  if (walked == Utf8Walker::Result::kFound) {
    return absl::InvalidArgumentError(
        absl::StrCat(field_prefix, bad->path, ": not valid UTF-8 (byte ", bad->offset + 1, " of ",
                     bad->length, "); string fields must be UTF-8"));
  }
  if (walked == Utf8Walker::Result::kMalformed ||
      !out->ParseFromArray(serialized.data(), static_cast<int>(serialized.size()))) {
    return absl::InvalidArgumentError(
        absl::StrCat("the request is not a well-formed ", type.full_name()));
  }
  return absl::OkStatus();
}

}  // namespace rbplan::server
