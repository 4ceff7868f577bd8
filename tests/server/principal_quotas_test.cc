// Quotas per principal (issue 14, item 4): token buckets that allow exactly
// rate × burst at once and then the rate; session and stream counts refused
// exactly at their maximum and given back; the anonymous principal (no
// authentication) unlimited; every refusal names the principal, the limit
// and its flag.

#include "server/admission/principal_quotas.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace rbplan::server {
namespace {

using ::testing::HasSubstr;

const absl::Time kStart = absl::FromUnixSeconds(1000);

TEST(TokenBucketTest, AllowsTheBurstThenTheRate) {
  TokenBucket bucket(/*rate=*/10.0, /*capacity=*/5.0, kStart);
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(bucket.TryTake(kStart)) << i;
  EXPECT_FALSE(bucket.TryTake(kStart));
  // 10 a second: one more after 100 ms, not before.
  EXPECT_FALSE(bucket.TryTake(kStart + absl::Milliseconds(99)));
  EXPECT_TRUE(bucket.TryTake(kStart + absl::Milliseconds(100)));
  EXPECT_FALSE(bucket.TryTake(kStart + absl::Milliseconds(100)));
  // A long pause fills it to its capacity, no more.
  const absl::Time later = kStart + absl::Seconds(60);
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(bucket.TryTake(later)) << i;
  EXPECT_FALSE(bucket.TryTake(later));
}

TEST(PrincipalQuotasTest, PlansAreLimitedPerPrincipalAtTheirRate) {
  QuotaLimits limits;
  limits.plans_per_second = 4.0;
  limits.burst = absl::Seconds(1);
  PrincipalQuotas quotas(limits);
  Principal alpha{"alpha", false};
  Principal beta{"beta", false};
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(quotas.TakePlan(alpha, kStart).ok()) << i;
  const absl::Status refused = quotas.TakePlan(alpha, kStart);
  EXPECT_EQ(refused.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(std::string(refused.message()), HasSubstr("\"alpha\""));
  EXPECT_THAT(std::string(refused.message()), HasSubstr("--principal-plans-per-second"));
  // Another principal has its own bucket; updates are not limited here.
  EXPECT_TRUE(quotas.TakePlan(beta, kStart).ok());
  EXPECT_TRUE(quotas.TakeUpdate(alpha, kStart).ok());
  // A quarter of a second later alpha may plan once more.
  EXPECT_TRUE(quotas.TakePlan(alpha, kStart + absl::Milliseconds(250)).ok());
  EXPECT_FALSE(quotas.TakePlan(alpha, kStart + absl::Milliseconds(250)).ok());
}

TEST(PrincipalQuotasTest, ARateBelowOnePerBurstStillLetsOneCallThrough) {
  QuotaLimits limits;
  limits.updates_per_second = 0.5;
  limits.burst = absl::Seconds(1);
  PrincipalQuotas quotas(limits);
  const Principal alpha{"alpha", false};
  EXPECT_TRUE(quotas.TakeUpdate(alpha, kStart).ok());
  EXPECT_FALSE(quotas.TakeUpdate(alpha, kStart + absl::Seconds(1)).ok());
  EXPECT_TRUE(quotas.TakeUpdate(alpha, kStart + absl::Seconds(2)).ok());
}

TEST(PrincipalQuotasTest, SessionsAndStreamsAreRefusedExactlyAtTheirMaximum) {
  QuotaLimits limits;
  limits.max_sessions = 3;
  limits.max_streams = 1;
  PrincipalQuotas quotas(limits);
  using Limit = PrincipalQuotas::Limit;
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(quotas.Reserve(Limit::kSessions, "alpha").ok()) << i;
  const absl::Status full = quotas.Reserve(Limit::kSessions, "alpha");
  EXPECT_EQ(full.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(std::string(full.message()), HasSubstr("maximum of 3 sessions"));
  EXPECT_THAT(std::string(full.message()), HasSubstr("--principal-max-sessions"));
  EXPECT_EQ(quotas.count(Limit::kSessions, "alpha"), 3);
  quotas.Release(Limit::kSessions, "alpha");
  EXPECT_TRUE(quotas.Reserve(Limit::kSessions, "alpha").ok());
  // Not enforced: counted all the same (sessions found in a store).
  EXPECT_TRUE(quotas.Reserve(Limit::kSessions, "alpha", /*enforce=*/false).ok());
  EXPECT_EQ(quotas.count(Limit::kSessions, "alpha"), 4);

  EXPECT_TRUE(quotas.Reserve(Limit::kStreams, "alpha").ok());
  EXPECT_THAT(std::string(quotas.Reserve(Limit::kStreams, "alpha").message()),
              HasSubstr("--principal-max-streams"));
  EXPECT_TRUE(quotas.Reserve(Limit::kStreams, "beta").ok());
}

TEST(PrincipalQuotasTest, TheAnonymousPrincipalIsNotLimited) {
  QuotaLimits limits;
  limits.max_sessions = 1;
  limits.plans_per_second = 1.0;
  PrincipalQuotas quotas(limits);
  const Principal anonymous;
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(quotas.TakePlan(anonymous, kStart).ok());
    ASSERT_TRUE(quotas.Reserve(PrincipalQuotas::Limit::kSessions, "").ok());
  }
}

TEST(QuotaLimitsTest, BadValuesNameTheirFlag) {
  const auto message = [](QuotaLimits limits) { return std::string(limits.Validate().message()); };
  QuotaLimits limits;
  EXPECT_TRUE(limits.Validate().ok());
  limits.max_sessions = -1;
  EXPECT_THAT(message(limits), HasSubstr("--principal-max-sessions"));
  limits = QuotaLimits();
  limits.max_streams = -1;
  EXPECT_THAT(message(limits), HasSubstr("--principal-max-streams"));
  limits = QuotaLimits();
  limits.plans_per_second = -2;
  EXPECT_THAT(message(limits), HasSubstr("--principal-plans-per-second"));
  limits = QuotaLimits();
  limits.updates_per_second = std::nan("");
  EXPECT_THAT(message(limits), HasSubstr("--principal-updates-per-second"));
  limits = QuotaLimits();
  limits.burst = absl::ZeroDuration();
  EXPECT_THAT(message(limits), HasSubstr("--principal-burst"));
}

}  // namespace
}  // namespace rbplan::server
