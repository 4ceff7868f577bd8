#include "core/util/command_line.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace rbplan {
namespace {

// argv[0] is always "prog"; `args` are the rest.
std::vector<std::string> Rewrite(const std::vector<std::string>& args) {
  std::vector<const char*> argv = {"prog"};
  for (const std::string& arg : args) argv.push_back(arg.c_str());
  std::vector<std::string> rewritten =
      WithUnderscoreFlagNames(static_cast<int>(argv.size()), argv.data());
  EXPECT_EQ(rewritten.front(), "prog");
  return std::vector<std::string>(rewritten.begin() + 1, rewritten.end());
}

using Args = std::vector<std::string>;

TEST(WithUnderscoreFlagNamesTest, RewritesDashesInFlagNames) {
  EXPECT_EQ(Rewrite({"--max-sessions=5"}), Args({"--max_sessions=5"}));
  EXPECT_EQ(Rewrite({"--a-b"}), Args({"--a_b"}));
  EXPECT_EQ(Rewrite({"--session-idle-ttl", "1h"}), Args({"--session_idle_ttl", "1h"}));
  EXPECT_EQ(Rewrite({"--a-b-c-d=1"}), Args({"--a_b_c_d=1"}));
}

TEST(WithUnderscoreFlagNamesTest, KeepsUnderscoreSpellings) {
  EXPECT_EQ(Rewrite({"--max_sessions=5", "--print_steps"}),
            Args({"--max_sessions=5", "--print_steps"}));
}

TEST(WithUnderscoreFlagNamesTest, KeepsValues) {
  EXPECT_EQ(Rewrite({"--target=dns:///a-b:1"}), Args({"--target=dns:///a-b:1"}));
  EXPECT_EQ(Rewrite({"--name=x-y"}), Args({"--name=x-y"}));
  EXPECT_EQ(Rewrite({"--steps-csv=out-1.csv"}), Args({"--steps_csv=out-1.csv"}));
  // Only the first '=' ends the name.
  EXPECT_EQ(Rewrite({"--config-json={\"a-b\":\"c=d-e\"}"}),
            Args({"--config_json={\"a-b\":\"c=d-e\"}"}));
  // A value given as the next argument is an argument of its own.
  EXPECT_EQ(Rewrite({"--server", "a-b:50051"}), Args({"--server", "a-b:50051"}));
  // A negative number after a flag is a value, not a flag.
  EXPECT_EQ(Rewrite({"--metrics-port", "-1"}), Args({"--metrics_port", "-1"}));
}

TEST(WithUnderscoreFlagNamesTest, KeepsSingleDashAndPositionalArguments) {
  EXPECT_EQ(Rewrite({"-v", "-max-sessions=5", "plan", "sessions/abc-def", "a-b"}),
            Args({"-v", "-max-sessions=5", "plan", "sessions/abc-def", "a-b"}));
  EXPECT_EQ(Rewrite({"-"}), Args({"-"}));
  EXPECT_EQ(Rewrite({"--="}), Args({"--="}));
}

TEST(WithUnderscoreFlagNamesTest, StopsAtBareDoubleDash) {
  EXPECT_EQ(Rewrite({"--max-sessions=5", "--", "--max-sessions=6", "x-y"}),
            Args({"--max_sessions=5", "--", "--max-sessions=6", "x-y"}));
  EXPECT_EQ(Rewrite({"--", "--a-b"}), Args({"--", "--a-b"}));
}

TEST(WithUnderscoreFlagNamesTest, KeepsArgvZero) {
  const char* argv[] = {"/opt/rbplan-server/bin/rbplan-server", "--max-sessions=1"};
  EXPECT_EQ(WithUnderscoreFlagNames(2, argv),
            Args({"/opt/rbplan-server/bin/rbplan-server", "--max_sessions=1"}));
  const char* dashed_zero[] = {"--a-b"};
  EXPECT_EQ(WithUnderscoreFlagNames(1, dashed_zero), Args({"--a-b"}));
}

// absl negates a bool flag `foo` with --nofoo: "--noprint-steps" becomes
// "--noprint_steps", which absl reads as print_steps=false; the spellings
// that worked before keep working.
TEST(WithUnderscoreFlagNamesTest, KeepsBoolNegation) {
  EXPECT_EQ(Rewrite({"--noprint-steps", "--noprint_steps", "--noquiet", "--quick=false"}),
            Args({"--noprint_steps", "--noprint_steps", "--noquiet", "--quick=false"}));
}

TEST(WithUnderscoreFlagNamesTest, EmptyCommandLine) {
  EXPECT_TRUE(WithUnderscoreFlagNames(0, nullptr).empty());
  EXPECT_EQ(Rewrite({}), Args());
}

TEST(UnderscoreFlagArgvTest, GivesMainStyleArgv) {
  const char* argv[] = {"prog", "--max-sessions=5", "sessions/abc-def", "--", "--x-y"};
  UnderscoreFlagArgv args(5, argv);
  ASSERT_EQ(args.argc(), 5);
  EXPECT_STREQ(args.argv()[0], "prog");
  EXPECT_STREQ(args.argv()[1], "--max_sessions=5");
  EXPECT_STREQ(args.argv()[2], "sessions/abc-def");
  EXPECT_STREQ(args.argv()[3], "--");
  EXPECT_STREQ(args.argv()[4], "--x-y");
  EXPECT_EQ(args.argv()[5], nullptr);
  // The caller's argv is not touched.
  EXPECT_STREQ(argv[1], "--max-sessions=5");
}

}  // namespace
}  // namespace rbplan
