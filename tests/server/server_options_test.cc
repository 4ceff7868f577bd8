// ServerOptions: the defaults are valid and their shutdown fits in 10 s;
// every bad connection or shutdown setting is INVALID_ARGUMENT naming its
// flag; the open-files limit is described as the log shows it.

#include "server/server_options.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "server/network/open_files_limit.h"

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

TEST(TlsOptionsTest, LoopbackIsTheOnlyPlaceForPlaintextWithoutInsecure) {
  for (const char* host : {"127.0.0.1", "127.1.2.3", "::1", "[::1]", "localhost", "LocalHost"}) {
    EXPECT_TRUE(IsLoopbackHost(host)) << host;
    EXPECT_TRUE(TlsOptions().Validate(host).ok()) << host;
  }
  for (const char* host : {"0.0.0.0", "::", "10.0.0.1", "128.0.0.1", "example.org", "::2"}) {
    EXPECT_FALSE(IsLoopbackHost(host)) << host;
    const absl::Status status = TlsOptions().Validate(host);
    EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument) << host;
    EXPECT_THAT(std::string(status.message()), HasSubstr("--insecure"));
    TlsOptions insecure;
    insecure.insecure = true;
    EXPECT_TRUE(insecure.Validate(host).ok()) << host;
  }
}

// A readable file that is not PEM, made for the test.
std::string NotPemFile() {
  const std::string path =
      (std::filesystem::temp_directory_path() / "rbplan-server-options-not-pem.txt").string();
  std::ofstream(path) << "not a certificate\n";
  return path;
}

TEST(TlsOptionsTest, FlagsThatDoNotFitNameTheFlag) {
  const std::string text = NotPemFile();
  TlsOptions cert_only;
  cert_only.cert_path = text;
  EXPECT_THAT(std::string(cert_only.Validate("127.0.0.1").message()), HasSubstr("--tls-key"));
  TlsOptions key_only;
  key_only.key_path = text;
  EXPECT_THAT(std::string(key_only.Validate("127.0.0.1").message()), HasSubstr("--tls-cert"));
  TlsOptions ca_only;
  ca_only.client_ca_path = text;
  EXPECT_THAT(std::string(ca_only.Validate("127.0.0.1").message()), HasSubstr("--tls-client-ca"));
  TlsOptions missing;
  missing.cert_path = "/nonexistent/cert.pem";
  missing.key_path = "/nonexistent/key.pem";
  EXPECT_THAT(std::string(missing.Validate("127.0.0.1").message()),
              HasSubstr("--tls-cert: cannot read"));
  TlsOptions not_pem;
  not_pem.cert_path = text;
  not_pem.key_path = text;
  EXPECT_THAT(std::string(not_pem.Validate("127.0.0.1").message()), HasSubstr("not a PEM file"));
  TlsOptions fast;
  fast.reload_interval = absl::Milliseconds(500);
  EXPECT_THAT(std::string(fast.Validate("127.0.0.1").message()),
              HasSubstr("--tls-reload-interval"));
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
