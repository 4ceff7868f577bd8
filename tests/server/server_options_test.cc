// ServerOptions: the defaults are valid and their shutdown fits in 10 s;
// every bad connection or shutdown setting is INVALID_ARGUMENT naming its
// flag; the open-files limit is described as the log shows it.

#include "server/server_options.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "server/open_files_limit.h"

namespace rbplan::server {
namespace {

using ::testing::HasSubstr;

TEST(ServerOptionsTest, DefaultsAreValidAndTheirShutdownFitsInTenSeconds) {
  const ServerOptions options;
  EXPECT_TRUE(options.Validate().ok()) << options.Validate();
  // docker stop's and compose's default stop timeout.
  EXPECT_LE(options.LongestShutdown(), absl::Seconds(10));
  // Long enough for a load balancer's health checks to notice.
  EXPECT_GE(options.drain_delay, absl::Seconds(2));
  // rbplan's clients ping every 20-30 s while calls are in flight.
  EXPECT_LT(options.keepalive_min_ping_interval, absl::Seconds(20));
}

TEST(ServerOptionsTest, OffAndInfiniteSettingsAreValid) {
  ServerOptions options;
  options.keepalive_time = absl::InfiniteDuration();
  options.keepalive_min_ping_interval = absl::ZeroDuration();
  options.max_connection_idle = absl::ZeroDuration();
  options.max_connection_age = absl::InfiniteDuration();
  options.max_connection_age_grace = absl::InfiniteDuration();
  options.drain_delay = absl::ZeroDuration();
  options.shutdown_grace = absl::ZeroDuration();
  EXPECT_TRUE(options.Validate().ok()) << options.Validate();
}

TEST(ServerOptionsTest, EachBadSettingNamesItsFlag) {
  struct Case {
    std::string flag;
    std::function<void(ServerOptions&)> spoil;
  };
  const std::vector<Case> cases = {
      {"--keepalive-time", [](ServerOptions& o) { o.keepalive_time = absl::ZeroDuration(); }},
      {"--keepalive-time", [](ServerOptions& o) { o.keepalive_time = absl::Hours(24 * 25); }},
      {"--keepalive-timeout",
       [](ServerOptions& o) { o.keepalive_timeout = absl::InfiniteDuration(); }},
      {"--keepalive-timeout", [](ServerOptions& o) { o.keepalive_timeout = -absl::Seconds(1); }},
      {"--keepalive-min-ping-interval",
       [](ServerOptions& o) { o.keepalive_min_ping_interval = -absl::Milliseconds(1); }},
      {"--max-connection-idle",
       [](ServerOptions& o) { o.max_connection_idle = -absl::Seconds(1); }},
      {"--max-connection-age", [](ServerOptions& o) { o.max_connection_age = absl::Hours(9999); }},
      {"--max-connection-age-grace",
       [](ServerOptions& o) { o.max_connection_age_grace = -absl::Seconds(1); }},
      {"--max-concurrent-streams", [](ServerOptions& o) { o.max_concurrent_streams = 0; }},
      {"--drain-delay", [](ServerOptions& o) { o.drain_delay = absl::InfiniteDuration(); }},
      {"--shutdown-grace", [](ServerOptions& o) { o.shutdown_grace = -absl::Seconds(1); }},
  };
  for (const Case& c : cases) {
    ServerOptions options;
    c.spoil(options);
    const absl::Status status = options.Validate();
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << c.flag;
    EXPECT_THAT(std::string(status.message()), HasSubstr(c.flag));
  }
}

TEST(OpenFilesLimitTest, DescribesWhatItGot) {
  EXPECT_EQ((OpenFilesLimit{1024, 524288, 524288}).Describe(),
            "open files limit 524288 (raised from 1024 to the hard limit)");
  EXPECT_EQ((OpenFilesLimit{64, 64, 64}).Describe(), "open files limit 64 (the hard limit)");
  EXPECT_EQ((OpenFilesLimit{1024, 1024, 4096}).Describe(),
            "open files limit 1024 (hard limit 4096)");
}

TEST(OpenFilesLimitTest, RaisesTheSoftLimitToTheHardOne) {
  absl::StatusOr<OpenFilesLimit> limit = RaiseOpenFilesLimit();
  ASSERT_TRUE(limit.ok()) << limit.status();
  EXPECT_EQ(limit->now, limit->hard);
  EXPECT_GE(limit->now, limit->before);
}

}  // namespace
}  // namespace rbplan::server
