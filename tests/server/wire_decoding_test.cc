// Request decoding (wire_decoding.h): the path of the first string field
// that is not UTF-8, through nesting, repeated fields and maps; what is
// skipped as protobuf's parser skips it; malformed bytes; hostile nesting;
// and, above all, that protobuf's parser never gets to log about UTF-8.

#include "wire/wire_decoding.h"

#include <google/protobuf/descriptor.pb.h>
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/stubs/logging.h>
#include <google/protobuf/wire_format_lite.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "rbplan/v1/planning_service.pb.h"

namespace rbplan::server {
namespace {

using google::protobuf::internal::WireFormatLite;

// --- Hand-built wire format ------------------------------------------------

std::string Varint(uint64_t value) {
  std::string out;
  while (value >= 0x80) {
    out += static_cast<char>((value & 0x7F) | 0x80);
    value >>= 7;
  }
  out += static_cast<char>(value);
  return out;
}

std::string Tag(int field, WireFormatLite::WireType type) {
  return Varint(static_cast<uint64_t>(WireFormatLite::MakeTag(field, type)));
}

// A string, bytes or message field: tag, length, contents.
std::string Field(int field, const std::string& contents) {
  return Tag(field, WireFormatLite::WIRETYPE_LENGTH_DELIMITED) + Varint(contents.size()) + contents;
}

std::string VarintField(int field, uint64_t value) {
  return Tag(field, WireFormatLite::WIRETYPE_VARINT) + Varint(value);
}

const std::string kBadName = "sessions/\xff\xfe";  // bad at byte 10 of 11

// --- protobuf's log, captured ----------------------------------------------

// Every line protobuf logs while one of these lives (the handler is a plain
// function, hence the static list).
class ProtobufLog {
 public:
  ProtobufLog() {
    lines().clear();
    previous_ = google::protobuf::SetLogHandler(&Record);
  }
  ~ProtobufLog() { google::protobuf::SetLogHandler(previous_); }

  static std::vector<std::string>& lines() {
    static std::vector<std::string> lines;
    return lines;
  }

 private:
  static void Record(google::protobuf::LogLevel /*level*/, const char* /*file*/, int /*line*/,
                     const std::string& message) {
    lines().push_back(message);
  }

  google::protobuf::LogHandler* previous_;
};

std::optional<std::string> BadPath(const google::protobuf::Descriptor& type,
                                   const std::string& bytes) {
  const std::optional<InvalidUtf8Field> bad = FindInvalidUtf8Field(type, bytes);
  if (!bad.has_value()) return std::nullopt;
  return bad->path;
}

// --- Paths -------------------------------------------------------------------

TEST(FindInvalidUtf8FieldTest, NamesATopLevelStringWithTheBadByte) {
  const std::string bytes = Field(v1::GetSessionRequest::kNameFieldNumber, kBadName);
  const std::optional<InvalidUtf8Field> bad =
      FindInvalidUtf8Field(*v1::GetSessionRequest::descriptor(), bytes);
  ASSERT_TRUE(bad.has_value());
  EXPECT_EQ(bad->path, "name");
  EXPECT_EQ(bad->offset, 9u);
  EXPECT_EQ(bad->length, 11u);
}

TEST(FindInvalidUtf8FieldTest, NamesNestedFields) {
  const std::string planner = Field(v1::PlannerConfig::kPresetFieldNumber, "\xed\xa0\x80");
  const std::string config = Field(v1::SessionConfig::kPlannerFieldNumber, planner);
  const std::string create = Field(v1::CreateSessionRequest::kSessionConfigFieldNumber, config);
  EXPECT_EQ(BadPath(*v1::CreateSessionRequest::descriptor(), create),
            "session_config.planner.preset");

  const std::string with_id =
      Field(v1::CreateSessionRequest::kSessionIdFieldNumber, "robot-\xc0\xaf");
  const std::string start = Field(v1::RunStart::kCreateFieldNumber, with_id);
  EXPECT_EQ(BadPath(*v1::RunRequest::descriptor(), Field(v1::RunRequest::kStartFieldNumber, start)),
            "start.create.session_id");
  EXPECT_EQ(BadPath(*v1::RunRequest::descriptor(),
                    Field(v1::RunRequest::kStartFieldNumber,
                          Field(v1::RunStart::kNameFieldNumber, kBadName))),
            "start.name");
}

TEST(FindInvalidUtf8FieldTest, CountsTheElementsOfEachRepeatedField) {
  const auto action = [](const std::string& name) {
    return Field(v1::LocalizationScenario::kActionsFieldNumber,
                 Field(v1::LocalizationAction::kNameFieldNumber, name));
  };
  // Landmarks (another repeated field) between the actions do not count.
  const std::string landmark = Field(v1::LocalizationScenario::kLandmarksFieldNumber, "");
  const std::string scenario = action("forward") + landmark + action("\xc3\xa9") + landmark +
                               landmark + action("left\xe2\x82");
  const std::string config = Field(v1::SessionConfig::kLocalizationFieldNumber, scenario);
  EXPECT_EQ(BadPath(*v1::CreateSessionRequest::descriptor(),
                    Field(v1::CreateSessionRequest::kSessionConfigFieldNumber, config)),
            "session_config.localization.actions[2].name");

  // Two levels of repeated fields (a response type: any message will do).
  const auto session_with_bad_action = [](int bad_index) {
    std::string session = Field(v1::Session::kNameFieldNumber, "sessions/abcd");
    for (int i = 0; i < 4; ++i) {
      session += Field(v1::Session::kActionsFieldNumber,
                       Field(v1::Action::kNameFieldNumber, i == bad_index ? "\xff" : "ok"));
    }
    return Field(v1::ListSessionsResponse::kSessionsFieldNumber, session);
  };
  EXPECT_EQ(BadPath(*v1::ListSessionsResponse::descriptor(),
                    session_with_bad_action(-1) + session_with_bad_action(3)),
            "sessions[1].actions[3].name");
}

TEST(FindInvalidUtf8FieldTest, NamesMapEntriesByTheirIndex) {
  // google.protobuf.Struct: map<string, Value> fields, Value.string_value.
  const auto entry = [](const std::string& key, const std::string& value) {
    return Field(google::protobuf::Struct::kFieldsFieldNumber, Field(1, key) + Field(2, value));
  };
  const std::string good_value = Field(google::protobuf::Value::kStringValueFieldNumber, "fine");
  const std::string bad_value = Field(google::protobuf::Value::kStringValueFieldNumber, "\xf4\x90");
  const google::protobuf::Descriptor& type = *google::protobuf::Struct::descriptor();
  EXPECT_EQ(BadPath(type, entry("a", good_value) + entry("b\xff", good_value)), "fields[1].key");
  EXPECT_EQ(BadPath(type, entry("a", bad_value)), "fields[0].value.string_value");
}

TEST(FindInvalidUtf8FieldTest, WellFormedRequestsPassAndParse) {
  v1::CreateSessionRequest request;
  request.set_session_id("robot-1");
  request.mutable_session_config()->mutable_planner()->set_preset("paper");
  v1::LocalizationAction* action =
      request.mutable_session_config()->mutable_localization()->add_actions();
  action->set_name("vorwärts \xf0\x9f\x9a\x97");
  action->set_speed(1.0);
  const std::string bytes = request.SerializeAsString();
  EXPECT_EQ(BadPath(*v1::CreateSessionRequest::descriptor(), bytes), std::nullopt);

  v1::CreateSessionRequest parsed;
  parsed.set_session_id("left over from before");
  ASSERT_TRUE(ParseRequest(bytes, &parsed, "").ok());
  EXPECT_EQ(parsed.SerializeAsString(), bytes);
  EXPECT_TRUE(ParseRequest("", &parsed, "").ok());
  EXPECT_EQ(parsed.session_id(), "");
}

TEST(FindInvalidUtf8FieldTest, SkipsWhatTheParserDoesNotCheck) {
  const google::protobuf::Descriptor& get = *v1::GetSessionRequest::descriptor();
  v1::GetSessionRequest parsed;
  // An unknown field: kept by the parser as bytes.
  const std::string unknown = Field(99, "\xff") + Field(1, "sessions/abcd");
  EXPECT_EQ(BadPath(get, unknown), std::nullopt);
  EXPECT_TRUE(ParseRequest(unknown, &parsed, "").ok());
  EXPECT_EQ(parsed.name(), "sessions/abcd");
  // `name` sent as a varint: an unknown field to the parser too.
  EXPECT_EQ(BadPath(get, VarintField(1, 7)), std::nullopt);
  EXPECT_TRUE(ParseRequest(VarintField(1, 7), &parsed, "").ok());
  // A packed repeated double and a fixed64 are skipped whole, whatever their
  // bytes.
  const std::string update = Field(v1::UpdateBeliefRequest::kObservationFieldNumber,
                                   std::string("\xff\xff\xff\xff\xff\xff\xff\xff", 8)) +
                             Tag(50, WireFormatLite::WIRETYPE_FIXED64) + "\xff\xfe\xfd\xfc" +
                             "\xfb\xfa\xf9\xf8";
  EXPECT_EQ(BadPath(*v1::UpdateBeliefRequest::descriptor(), update), std::nullopt);
}

TEST(FindInvalidUtf8FieldTest, ChecksProto2StringsToo) {
  // The parser accepts a proto2 string that is not UTF-8, but logs about it
  // all the same: refused here, as every string field.
  const std::string proto2 = Field(google::protobuf::FileDescriptorProto::kNameFieldNumber, "\xff");
  EXPECT_EQ(BadPath(*google::protobuf::FileDescriptorProto::descriptor(), proto2), "name");
  ProtobufLog log;
  google::protobuf::FileDescriptorProto file;
  EXPECT_EQ(ParseRequest(proto2, &file, "").code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(ProtobufLog::lines().empty());
}

// --- ParseRequest's errors ---------------------------------------------------

TEST(ParseRequestTest, InvalidUtf8IsInvalidArgumentNamingTheField) {
  v1::GetSessionRequest request;
  const std::string bytes = Field(v1::GetSessionRequest::kNameFieldNumber, kBadName);
  absl::Status status = ParseRequest(bytes, &request, "");
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(status.message(), "name: not valid UTF-8 (byte 10 of 11); string fields must be UTF-8");
  status = ParseRequest(bytes, &request, "start.");
  EXPECT_TRUE(absl::StartsWith(status.message(), "start.name: not valid UTF-8")) << status;
}

TEST(ParseRequestTest, MalformedBytesAreInvalidArgument) {
  const std::string bad_string = Field(v1::GetSessionRequest::kNameFieldNumber, kBadName);
  const std::vector<std::pair<std::string, std::string>> malformed = {
      {"a string longer than the bytes",
       Tag(1, WireFormatLite::WIRETYPE_LENGTH_DELIMITED) + Varint(5) + "abc"},
      {"wire type 7", Varint((1 << 3) | 7)},
      {"wire type 6", Varint((2 << 3) | 6)},
      {"tag 0", std::string(1, '\0')},
      {"an end-group tag at the top", Tag(1, WireFormatLite::WIRETYPE_END_GROUP)},
      {"a group never closed", Tag(7, WireFormatLite::WIRETYPE_START_GROUP) + VarintField(1, 1)},
      {"a varint cut short", std::string("\x08\xff", 2)},
      {"a length cut short", std::string("\x0a\x80", 2)},
      {"a length over 2 GB",
       Tag(1, WireFormatLite::WIRETYPE_LENGTH_DELIMITED) + Varint(uint64_t{1} << 33) + "x"},
      {"bytes that are no message", "this is not a protocol buffer"},
      // The parser stops at the first error; so does the walk, and a bad
      // string after it is never reached.
      {"a bad string after the error", std::string(1, '\0') + bad_string},
  };
  for (const auto& [why, bytes] : malformed) {
    EXPECT_EQ(BadPath(*v1::GetSessionRequest::descriptor(), bytes), std::nullopt) << why;
    v1::GetSessionRequest request;
    const absl::Status status = ParseRequest(bytes, &request, "");
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << why;
    EXPECT_EQ(status.message(), "the request is not a well-formed rbplan.v1.GetSessionRequest")
        << why;
  }
  // A sub-message that claims more bytes than its parent holds.
  const std::string overlong =
      Field(v1::CreateSessionRequest::kSessionConfigFieldNumber,
            Tag(v1::SessionConfig::kPlannerFieldNumber, WireFormatLite::WIRETYPE_LENGTH_DELIMITED) +
                Varint(40) + Field(19, "\xff"));
  EXPECT_EQ(BadPath(*v1::CreateSessionRequest::descriptor(), overlong), std::nullopt);
  // A bad string before the error is the error reported.
  EXPECT_EQ(BadPath(*v1::GetSessionRequest::descriptor(), bad_string + std::string(1, '\0')),
            "name");
}

// --- Nesting -------------------------------------------------------------------

// A google.protobuf.Value (or, for odd depths, a ListValue) whose innermost
// Value, `depth` messages below the top, holds `text` as string_value.
std::string Nested(int depth, const std::string& text) {
  std::string value = Field(google::protobuf::Value::kStringValueFieldNumber, text);
  for (int level = depth; level >= 2; level -= 2) {
    value = Field(google::protobuf::Value::kListValueFieldNumber,
                  Field(google::protobuf::ListValue::kValuesFieldNumber, value));
  }
  if (depth % 2 == 1) value = Field(google::protobuf::ListValue::kValuesFieldNumber, value);
  return value;
}

const google::protobuf::Descriptor& NestedType(int depth) {
  return depth % 2 == 1 ? *google::protobuf::ListValue::descriptor()
                        : *google::protobuf::Value::descriptor();
}

// The walk goes exactly as deep as the parser: every string the parser
// would read is checked, and what lies deeper is refused by both.
TEST(FindInvalidUtf8FieldTest, GoesAsDeepAsTheParserAndNoDeeper) {
  for (int depth = 90; depth <= 110; ++depth) {
    SCOPED_TRACE(absl::StrCat("depth ", depth));
    const bool found = BadPath(NestedType(depth), Nested(depth, "\xff")).has_value();
    google::protobuf::Value value;
    google::protobuf::ListValue list;
    google::protobuf::Message& message =
        depth % 2 == 1 ? static_cast<google::protobuf::Message&>(list) : value;
    const bool parser_reads_it = message.ParseFromString(Nested(depth, "fine"));
    EXPECT_EQ(found, parser_reads_it);
    EXPECT_EQ(found, depth <= 100);  // protobuf's default recursion limit

    ProtobufLog log;
    const absl::Status status = ParseRequest(Nested(depth, "\xff"), &message, "");
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_EQ(absl::StrContains(status.message(), "not valid UTF-8"), depth <= 100) << status;
    EXPECT_TRUE(ProtobufLog::lines().empty()) << ProtobufLog::lines().front();
  }
}

TEST(FindInvalidUtf8FieldTest, HostileNestingIsRefusedWithoutRecursingDeep) {
  // 20,000 levels: far past the limit; would the walk follow them, its stack
  // would grow with them.
  std::string value = Field(google::protobuf::Value::kStringValueFieldNumber, "\xff");
  for (int level = 0; level < 10000; ++level) {
    value = Field(google::protobuf::Value::kListValueFieldNumber,
                  Field(google::protobuf::ListValue::kValuesFieldNumber, value));
  }
  EXPECT_EQ(BadPath(*google::protobuf::Value::descriptor(), value), std::nullopt);
  google::protobuf::Value parsed;
  EXPECT_EQ(ParseRequest(value, &parsed, "").message(),
            "the request is not a well-formed google.protobuf.Value");
}

// --- protobuf never logs -------------------------------------------------------

TEST(ParseRequestTest, TheLogCaptureSeesProtobufsLine) {
  // Else the tests below, which expect no line, could not fail.
  ProtobufLog log;
  v1::GetSessionRequest request;
  EXPECT_FALSE(request.ParseFromString(Field(v1::GetSessionRequest::kNameFieldNumber, kBadName)));
  ASSERT_EQ(ProtobufLog::lines().size(), 1u);
  EXPECT_TRUE(absl::StrContains(ProtobufLog::lines().front(), "invalid UTF-8"));
}

// Mutates the `seeds` at random (bytes changed, inserted, removed, cut off)
// and checks every result: protobuf logs nothing while ParseRequest runs,
// and ParseRequest accepts exactly what protobuf's parser accepts. Each
// outcome (parsed, not UTF-8, malformed) must occur, so that the mutations
// did reach every path.
template <typename Request>
void MutateAndCompareWithTheParser(const std::vector<std::string>& seeds, uint32_t random_seed) {
  std::mt19937 random(random_seed);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> kind(0, 3);
  int parsed = 0;
  int utf8_errors = 0;
  int malformed = 0;
  for (int i = 0; i < 20000; ++i) {
    std::string bytes = seeds[i % seeds.size()];
    const int edits = i % 4;
    for (int e = 0; e < edits && !bytes.empty(); ++e) {
      std::uniform_int_distribution<size_t> at(0, bytes.size() - 1);
      switch (kind(random)) {
        case 0:
          bytes[at(random)] = static_cast<char>(byte(random));
          break;
        case 1:
          bytes.insert(at(random), 1, static_cast<char>(byte(random)));
          break;
        case 2:
          bytes.erase(at(random), 1);
          break;
        default:
          bytes.resize(at(random));
          break;
      }
    }
    Request request;
    absl::Status status;
    {
      ProtobufLog log;
      status = ParseRequest(bytes, &request, "");
      ASSERT_TRUE(ProtobufLog::lines().empty()) << ProtobufLog::lines().front() << "\n"
                                                << status << "\n"
                                                << absl::CHexEscape(bytes);
    }
    bool parser_accepts;
    {
      ProtobufLog log;  // the parser's own lines are not ours
      Request reference;
      parser_accepts = reference.ParseFromString(bytes);
    }
    ASSERT_EQ(status.ok(), parser_accepts) << status << "\n" << absl::CHexEscape(bytes);
    if (status.ok()) {
      ++parsed;
    } else if (absl::StrContains(status.message(), "not valid UTF-8")) {
      ++utf8_errors;
    } else {
      ++malformed;
    }
  }
  EXPECT_GT(parsed, 0);
  EXPECT_GT(utf8_errors, 0);
  EXPECT_GT(malformed, 0);
}

TEST(ParseRequestTest, MutatedRunRequestsNeverMakeProtobufLog) {
  const auto action = [](const std::string& name) {
    return Field(
        v1::LocalizationScenario::kActionsFieldNumber,
        Field(v1::LocalizationAction::kNameFieldNumber, name) +
            Tag(v1::LocalizationAction::kSpeedFieldNumber, WireFormatLite::WIRETYPE_FIXED64) +
            std::string(8, '\x01'));
  };
  const auto run = [&action](const std::string& last_action) {
    const std::string config = Field(v1::SessionConfig::kLocalizationFieldNumber,
                                     action("forward") + action("zurück") + action(last_action)) +
                               Field(v1::SessionConfig::kPlannerFieldNumber,
                                     Field(v1::PlannerConfig::kPresetFieldNumber, "paper")) +
                               VarintField(v1::SessionConfig::kSeedFieldNumber, 7);
    const std::string create = Field(v1::CreateSessionRequest::kSessionConfigFieldNumber, config) +
                               Field(v1::CreateSessionRequest::kSessionIdFieldNumber, "robot-1");
    return Field(v1::RunRequest::kStartFieldNumber,
                 Field(v1::RunStart::kCreateFieldNumber, create) +
                     VarintField(v1::RunStart::kDeleteOnCloseFieldNumber, 1));
  };
  // A sub-message whose length is made to overrun its parent's is read on
  // by the parser, strings and all, before it fails.
  MutateAndCompareWithTheParser<v1::RunRequest>({run("left"), run("left\xe2\x82")}, 11);
}

TEST(ParseRequestTest, MutatedShortRequestsNeverMakeProtobufLog) {
  // Inputs of at most 16 bytes: the parser copies them into a buffer with
  // slop bytes after them, and reads a string cut short by the end of the
  // input out into those bytes (checking it) before it fails.
  MutateAndCompareWithTheParser<v1::GetSessionRequest>(
      {Field(v1::GetSessionRequest::kNameFieldNumber, "sessions/ab\xc3\xa9"),
       Field(v1::GetSessionRequest::kNameFieldNumber, "s\xff")},
      12);
}

}  // namespace
}  // namespace rbplan::server
