// SessionLimits::Validate: each bad limit is INVALID_ARGUMENT naming its flag.

#include "server/admission/session_limits.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

namespace rbplan::server {
namespace {

using ::testing::HasSubstr;

TEST(SessionLimitsTest, DefaultsAreValid) { EXPECT_TRUE(SessionLimits{}.Validate().ok()); }

TEST(SessionLimitsTest, EachBadLimitNamesItsFlag) {
  struct Case {
    std::string flag;
    std::function<void(SessionLimits&)> spoil;
  };
  const std::vector<Case> cases = {
      {"--max-sessions", [](SessionLimits& l) { l.max_sessions = 0; }},
      {"--max-particles", [](SessionLimits& l) { l.max_particles = -3; }},
      {"--max-budget", [](SessionLimits& l) { l.max_budget = absl::ZeroDuration(); }},
      {"--max-budget", [](SessionLimits& l) { l.max_budget = absl::InfiniteDuration(); }},
      {"--deadline-margin", [](SessionLimits& l) { l.deadline_margin = -absl::Milliseconds(1); }},
      {"--session-idle-ttl", [](SessionLimits& l) { l.session_idle_ttl = -absl::Seconds(1); }},
      {"--workers", [](SessionLimits& l) { l.workers = 0; }},
      {"--worker-nice", [](SessionLimits& l) { l.worker_nice = -1; }},
      {"--worker-nice", [](SessionLimits& l) { l.worker_nice = 20; }},
      {"--worker-idle-spin", [](SessionLimits& l) { l.worker_idle_spin = -absl::Microseconds(1); }},
      {"--worker-idle-spin", [](SessionLimits& l) { l.worker_idle_spin = absl::Seconds(1); }},
  };
  for (const Case& c : cases) {
    SessionLimits limits;
    c.spoil(limits);
    const absl::Status status = limits.Validate();
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << c.flag;
    EXPECT_THAT(std::string(status.message()), HasSubstr(c.flag));
  }
}

TEST(SessionLimitsTest, BoundsOfTheWorkerSettingsAreAccepted) {
  SessionLimits limits;
  limits.worker_nice = 0;
  limits.worker_idle_spin = absl::ZeroDuration();
  EXPECT_TRUE(limits.Validate().ok());
  limits.worker_nice = 19;
  limits.worker_idle_spin = absl::Milliseconds(100);
  EXPECT_TRUE(limits.Validate().ok());
}

}  // namespace
}  // namespace rbplan::server
