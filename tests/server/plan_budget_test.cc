#include "server/scheduling/plan_budget.h"

#include <gtest/gtest.h>

#include "absl/strings/str_cat.h"
#include "wire/proto_time.h"
#include "wire/request_validation.h"
#include "wire/session_name.h"
#include "wire/status_conversion.h"

namespace rbplan::server {
namespace {

const absl::Time kNow = absl::FromUnixSeconds(5000);

BudgetInputs Inputs() {
  BudgetInputs inputs;
  inputs.session_default = absl::Milliseconds(200);
  inputs.server_max = absl::Seconds(1);
  inputs.margin = absl::Milliseconds(5);
  return inputs;
}

TEST(PlanBudgetTest, UnsetRequestTakesTheSessionDefault) {
  EXPECT_EQ(*EffectiveBudget(Inputs(), kNow), absl::Milliseconds(200));
}

TEST(PlanBudgetTest, RequestIsCappedByTheServerMaximum) {
  BudgetInputs inputs = Inputs();
  inputs.requested = absl::Seconds(30);
  EXPECT_EQ(*EffectiveBudget(inputs, kNow), absl::Seconds(1));
  inputs.requested = absl::Milliseconds(20);
  EXPECT_EQ(*EffectiveBudget(inputs, kNow), absl::Milliseconds(20));
}

TEST(PlanBudgetTest, DeadlineMinusMarginCapsTheBudget) {
  BudgetInputs inputs = Inputs();
  inputs.requested = absl::Milliseconds(500);
  inputs.deadline = kNow + absl::Milliseconds(105);
  EXPECT_EQ(*EffectiveBudget(inputs, kNow), absl::Milliseconds(100));
  // Started later (after queueing): less is left.
  EXPECT_EQ(*EffectiveBudget(inputs, kNow + absl::Milliseconds(60)), absl::Milliseconds(40));
}

TEST(PlanBudgetTest, NothingLeftIsDeadlineExceeded) {
  BudgetInputs inputs = Inputs();
  inputs.deadline = kNow + absl::Milliseconds(3);
  absl::StatusOr<absl::Duration> budget = EffectiveBudget(inputs, kNow);
  EXPECT_EQ(budget.status().code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_EQ(BudgetIfStartedAt(inputs, kNow), absl::ZeroDuration());
}

TEST(ProtoTimeTest, DurationsRoundTripAndMalformedOnesAreRefused) {
  google::protobuf::Duration proto;
  DurationToProto(absl::Milliseconds(1500), &proto);
  EXPECT_EQ(proto.seconds(), 1);
  EXPECT_EQ(proto.nanos(), 500000000);
  EXPECT_EQ(*DurationFromProto(proto, "budget"), absl::Milliseconds(1500));
  proto.set_nanos(-1);
  EXPECT_EQ(DurationFromProto(proto, "budget").status().code(), absl::StatusCode::kInvalidArgument);
  google::protobuf::Duration zero;
  EXPECT_EQ(PositiveDurationFromProto(zero, "budget").status().message(),
            "budget: must be > 0, got 0");
}

TEST(SessionNameTest, IdsAre128RandomBitsInHex) {
  const std::string a = NewSessionId();
  const std::string b = NewSessionId();
  EXPECT_EQ(a.size(), 32u);
  EXPECT_NE(a, b);
  for (const char c : a) EXPECT_TRUE(std::isxdigit(static_cast<unsigned char>(c))) << a;
  EXPECT_TRUE(ParseSessionName(SessionName(a), "name").ok());
}

TEST(SessionNameTest, NamesAreChecked) {
  EXPECT_TRUE(ParseSessionName("sessions/robot-7", "name").ok());
  EXPECT_EQ(ParseSessionName("", "name").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseSessionName("session/robot-7", "name").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseSessionName("sessions/Robot", "name").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseSessionName("sessions/a/b", "name").status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(*ParseBeliefName("sessions/robot-7/belief", "name"), "sessions/robot-7");
  EXPECT_EQ(*ParseBeliefName("sessions/robot-7", "name"), "sessions/robot-7");
}

TEST(SessionNameTest, AHugeNameIsQuotedByItsStartAndLength) {
  const std::string huge = "sessions/" + std::string(1 << 20, 'x');
  const absl::Status status = ParseSessionName(huge, "name").status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(status.message().rfind("name: \"sessions/xxx", 0), 0u) << status.message();
  EXPECT_NE(status.message().find(absl::StrCat("(", huge.size(), " characters)")),
            std::string::npos)
      << status.message();
  EXPECT_LT(status.message().size(), 200u);
  // A short bad name is quoted whole, as before.
  EXPECT_EQ(ParseSessionName("session/oops", "name").status().message(),
            "name: \"session/oops\" is not a session name \"sessions/{id}\"");
  // Multi-byte characters are never split: 70 two-byte characters are cut to
  // whole ones (64 bytes = 32 characters).
  std::string accents;
  for (int i = 0; i < 70; ++i) accents += "\xc3\xa9";  // é
  const std::string quoted = QuotedInput(accents);
  EXPECT_EQ(quoted.rfind("\"" + accents.substr(0, 64) + "…\" (140 characters)", 0), 0u)
      << quoted;
}

TEST(StatusMessageTest, MessagesAreBoundedAndKeepTheirFieldPath) {
  const std::string short_message = "observation[3]: must be finite, got nan";
  EXPECT_EQ(BoundedStatusMessage(short_message), short_message);
  const std::string exact(kMaxStatusMessageLength, 'a');
  EXPECT_EQ(BoundedStatusMessage(exact), exact);
  const std::string long_message = "session_config.planner.preset: unknown preset \"" +
                                   std::string(100000, 'p') + "\"";
  const std::string bounded = BoundedStatusMessage(long_message);
  EXPECT_LE(bounded.size(), kMaxStatusMessageLength);
  EXPECT_EQ(bounded.rfind("session_config.planner.preset: unknown preset \"ppp", 0), 0u);
  EXPECT_NE(bounded.find(absl::StrCat(long_message.size(), " characters in all")),
            std::string::npos)
      << bounded;
  // Through the edge conversion, with the code unchanged.
  const grpc::Status status = ToGrpcStatus(absl::InvalidArgumentError(long_message));
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(), bounded);
  // A cut never splits a UTF-8 character (the byte at the cut is not a
  // continuation byte, and the kept part is whole characters).
  std::string wide;
  while (wide.size() < 2000) wide += "\xe2\x80\x94";  // — (3 bytes)
  const std::string cut = BoundedStatusMessage(wide);
  const size_t kept = cut.find("… [message cut");
  ASSERT_NE(kept, std::string::npos);
  EXPECT_EQ(kept % 3, 0u);
}

TEST(PlanInputTest, AnyNegativeTreeDepthMeansNoTrees) {
  // The proto: "Unset or negative: no trees" — so -5 is no trees, not an error.
  for (const int depth : {-1, -2, -1000}) {
    const absl::StatusOr<PlanInput> input = ReadPlanInput(nullptr, std::nullopt, depth, "");
    ASSERT_TRUE(input.ok()) << depth << ": " << input.status();
    EXPECT_EQ(input->tree_depth, -1);
  }
  EXPECT_EQ(ReadPlanInput(nullptr, std::nullopt, 3, "")->tree_depth, 3);
  EXPECT_EQ(ReadPlanInput(nullptr, std::nullopt, std::nullopt, "")->tree_depth, -1);
  EXPECT_EQ(ReadPlanInput(nullptr, std::nullopt, 100000, "step.").status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(SessionNameTest, ChosenIdsStartWithALetter) {
  EXPECT_TRUE(ValidateSessionId("robot-7", "session_id").ok());
  EXPECT_FALSE(ValidateSessionId("7robot", "session_id").ok());
  EXPECT_FALSE(ValidateSessionId("abc", "session_id").ok());
  EXPECT_FALSE(ValidateSessionId(std::string(64, 'a'), "session_id").ok());
  EXPECT_FALSE(ValidateSessionId("a_b_c", "session_id").ok());
}

}  // namespace
}  // namespace rbplan::server
