#include "server/plan_budget.h"

#include <gtest/gtest.h>

#include "server/proto_time.h"
#include "server/session_name.h"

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

TEST(SessionNameTest, ChosenIdsStartWithALetter) {
  EXPECT_TRUE(ValidateSessionId("robot-7", "session_id").ok());
  EXPECT_FALSE(ValidateSessionId("7robot", "session_id").ok());
  EXPECT_FALSE(ValidateSessionId("abc", "session_id").ok());
  EXPECT_FALSE(ValidateSessionId(std::string(64, 'a'), "session_id").ok());
  EXPECT_FALSE(ValidateSessionId("a_b_c", "session_id").ok());
}

}  // namespace
}  // namespace rbplan::server
