// The client library's pieces that need no server: status and duration
// conversions, session names, SessionConfig helpers, the channel arguments,
// the retry back-off and the CLI's parsers.

#include <gmock/gmock.h>
#include <grpc/grpc.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_split.h"
#include "client/cli/commands.h"
#include "client/cli/output.h"
#include "client/rbplan_client.h"

namespace rbplan::client {
namespace {

using ::testing::HasSubstr;

TEST(StatusConversionTest, KeepsEveryCanonicalCodeAndTheMessage) {
  for (int code = 1; code <= 16; ++code) {
    const grpc::Status grpc_status(static_cast<grpc::StatusCode>(code), "the message");
    const absl::Status status = FromGrpcStatus(grpc_status);
    EXPECT_EQ(static_cast<int>(status.code()), code);
    EXPECT_EQ(status.message(), "the message");
    const grpc::Status back = ToGrpcStatus(status);
    EXPECT_EQ(back.error_code(), grpc_status.error_code());
    EXPECT_EQ(back.error_message(), "the message");
  }
  EXPECT_TRUE(FromGrpcStatus(grpc::Status::OK).ok());
  EXPECT_TRUE(ToGrpcStatus(absl::OkStatus()).ok());
}

TEST(StatusConversionTest, ToStringShowsTheCodeName) {
  const absl::Status status =
      FromGrpcStatus(grpc::Status(grpc::StatusCode::NOT_FOUND, "no session sessions/x"));
  EXPECT_EQ(status.ToString(), "NOT_FOUND: no session sessions/x");
}

TEST(DurationConversionTest, RoundTripsExactly) {
  for (const absl::Duration duration :
       {absl::ZeroDuration(), absl::Milliseconds(50), absl::Seconds(3) + absl::Nanoseconds(7),
        -absl::Milliseconds(1500), absl::Hours(30)}) {
    const google::protobuf::Duration proto = ToProtoDuration(duration);
    // Seconds and nanos share a sign, as google.protobuf.Duration requires.
    EXPECT_TRUE(proto.seconds() == 0 || proto.nanos() == 0 ||
                (proto.seconds() > 0) == (proto.nanos() > 0));
    EXPECT_EQ(FromProtoDuration(proto), duration);
  }
  EXPECT_EQ(ToProtoDuration(absl::Milliseconds(50)).nanos(), 50'000'000);
  EXPECT_EQ(ToProtoDuration(absl::InfiniteDuration()).seconds(), 315'576'000'000);
}

// The integer arguments of a channel, by name.
std::map<std::string, int> IntArguments(const grpc::ChannelArguments& arguments) {
  std::map<std::string, int> ints;
  const grpc_channel_args c_args = arguments.c_channel_args();
  for (size_t i = 0; i < c_args.num_args; ++i) {
    if (c_args.args[i].type == GRPC_ARG_INTEGER) {
      ints[c_args.args[i].key] = c_args.args[i].value.integer;
    }
  }
  return ints;
}

TEST(ChannelArgumentsTest, EveryChannelGetsKeepaliveAServerWithDefaultEnforcementAccepts) {
  const std::map<std::string, int> ints = IntArguments(ClientChannelArguments(ClientOptions{}));
  // A ping every 30 s while calls are in flight, none without calls, at most
  // 2 until data is sent: a default gRPC server (5 minutes between pings on
  // a connection it sends nothing on) never sees too many.
  EXPECT_EQ(ints.at(GRPC_ARG_KEEPALIVE_TIME_MS), 30'000);
  EXPECT_EQ(ints.at(GRPC_ARG_KEEPALIVE_TIMEOUT_MS), 10'000);
  EXPECT_EQ(ints.at(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS), 0);
  EXPECT_EQ(ints.at(GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA), 2);
  EXPECT_EQ(ints.at(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS), 10'000);
  EXPECT_EQ(ints.at(GRPC_ARG_MAX_RECEIVE_MESSAGE_LENGTH), 64 << 20);

  ClientOptions mine;
  mine.keepalive.time = absl::Seconds(45);
  mine.keepalive.timeout = absl::Milliseconds(2500);
  mine.max_receive_message_bytes = 1 << 20;
  const std::map<std::string, int> custom = IntArguments(ClientChannelArguments(mine));
  EXPECT_EQ(custom.at(GRPC_ARG_KEEPALIVE_TIME_MS), 45'000);
  EXPECT_EQ(custom.at(GRPC_ARG_KEEPALIVE_TIMEOUT_MS), 2'500);
  EXPECT_EQ(custom.at(GRPC_ARG_MAX_RECEIVE_MESSAGE_LENGTH), 1 << 20);

  ClientOptions off;
  off.keepalive.time = absl::ZeroDuration();
  EXPECT_EQ(IntArguments(ClientChannelArguments(off)).count(GRPC_ARG_KEEPALIVE_TIME_MS), 0u);
}

TEST(ChannelArgumentsTest, ValidationNamesTheField) {
  ClientOptions options;
  options.keepalive.timeout = absl::ZeroDuration();
  EXPECT_THAT(options.Validate().message(), HasSubstr("keepalive.timeout"));
  options = ClientOptions{};
  options.default_step_deadline = absl::ZeroDuration();
  EXPECT_THAT(options.Validate().message(), HasSubstr("default_step_deadline"));
  options = ClientOptions{};
  options.keepalive.max_pings_without_data = -1;
  EXPECT_THAT(options.Validate().message(), HasSubstr("max_pings_without_data"));
  EXPECT_TRUE(ClientOptions{}.Validate().ok());
}

TEST(RetryPolicyTest, CeilingDoublesUpToTheCap) {
  RetryPolicy policy;
  policy.max_retries = 10;
  policy.initial_backoff = absl::Milliseconds(100);
  policy.max_backoff = absl::Milliseconds(700);
  EXPECT_EQ(policy.Ceiling(1), absl::Milliseconds(100));
  EXPECT_EQ(policy.Ceiling(2), absl::Milliseconds(200));
  EXPECT_EQ(policy.Ceiling(3), absl::Milliseconds(400));
  EXPECT_EQ(policy.Ceiling(4), absl::Milliseconds(700));
  EXPECT_EQ(policy.Ceiling(1000), absl::Milliseconds(700));  // no overflow
}

TEST(RetryPolicyTest, FullJitterStaysUnderTheCeilingAndSpreads) {
  RetryPolicy policy;
  policy.max_retries = 3;
  policy.initial_backoff = absl::Milliseconds(100);
  policy.max_backoff = absl::Seconds(1);
  absl::Duration lowest = absl::InfiniteDuration(), highest = absl::ZeroDuration();
  for (uint64_t seed = 1; seed <= 200; ++seed) {
    Backoff backoff(policy, seed);
    for (int retry = 1; retry <= 3; ++retry) {
      ASSERT_TRUE(backoff.CanRetry());
      const absl::Duration wait = backoff.Next();
      EXPECT_GE(wait, absl::ZeroDuration());
      EXPECT_LE(wait, policy.Ceiling(retry));
      if (retry == 1) {
        lowest = std::min(lowest, wait);
        highest = std::max(highest, wait);
      }
    }
    EXPECT_FALSE(backoff.CanRetry());
    EXPECT_EQ(backoff.retries(), 3);
    backoff.Reset();
    EXPECT_TRUE(backoff.CanRetry());
  }
  // Uniform over [0, 100 ms]: 200 draws reach both ends of it.
  EXPECT_LT(lowest, absl::Milliseconds(10));
  EXPECT_GT(highest, absl::Milliseconds(90));
}

TEST(RetryPolicyTest, ValidationNamesTheFlag) {
  RetryPolicy policy;
  policy.max_retries = -1;
  EXPECT_THAT(policy.Validate().message(), HasSubstr("max_retries"));
  policy = RetryPolicy{};
  policy.initial_backoff = absl::Seconds(2);
  policy.max_backoff = absl::Seconds(1);
  EXPECT_THAT(policy.Validate().message(), HasSubstr("retry_max_backoff"));
  policy = RetryPolicy{};
  policy.initial_backoff = -absl::Seconds(1);
  EXPECT_THAT(policy.Validate().message(), HasSubstr("retry_initial_backoff"));
  // 0 is allowed: retries at once, the storm rbplan-load compares with.
  policy = RetryPolicy{};
  policy.initial_backoff = absl::ZeroDuration();
  policy.max_backoff = absl::ZeroDuration();
  EXPECT_TRUE(policy.Validate().ok());
  EXPECT_EQ(Backoff(policy, 1).Next(), absl::ZeroDuration());
}

TEST(SessionNameTest, AcceptsIdsAndNames) {
  EXPECT_EQ(SessionName("abc"), "sessions/abc");
  EXPECT_EQ(SessionName("sessions/abc"), "sessions/abc");
  EXPECT_EQ(SessionId("sessions/abc"), "abc");
  EXPECT_EQ(SessionId("abc"), "abc");
}

TEST(SessionConfigTest, DefaultIsTheCanonicalScenarioWithServerDefaults) {
  const rbplan::v1::SessionConfig config = DefaultSessionConfig();
  EXPECT_TRUE(config.has_localization());
  EXPECT_FALSE(config.has_seed());
  EXPECT_FALSE(config.filter().has_particles());
  EXPECT_EQ(config.planner().algorithm(), rbplan::v1::PLANNER_ALGORITHM_UNSPECIFIED);
}

TEST(SessionConfigTest, SettingsSetOnlyWhatIsGiven) {
  SessionSettings settings;
  settings.filter = rbplan::v1::FILTER_KIND_SIRPF;
  settings.particles = 500;
  settings.iterations = 30;
  settings.default_budget = absl::Milliseconds(20);
  settings.seed = 42;
  absl::StatusOr<rbplan::v1::SessionConfig> config = MakeSessionConfig(settings);
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->filter().kind(), rbplan::v1::FILTER_KIND_SIRPF);
  EXPECT_EQ(config->filter().particles(), 500);
  EXPECT_EQ(config->planner().max_iterations(), 30);
  EXPECT_EQ(config->planner().default_budget().nanos(), 20'000'000);
  EXPECT_EQ(config->seed(), 42u);
  EXPECT_FALSE(config->planner().has_threads());
  EXPECT_FALSE(config->filter().has_ess_threshold());
}

TEST(SessionConfigTest, PlannerChoicesAreSetOnlyWhenGiven) {
  absl::StatusOr<rbplan::v1::SessionConfig> none = MakeSessionConfig(SessionSettings());
  ASSERT_TRUE(none.ok()) << none.status();
  EXPECT_EQ(none->planner().rollout_policy(), rbplan::v1::ROLLOUT_POLICY_UNSPECIFIED);
  EXPECT_EQ(none->planner().leaf_value(), rbplan::v1::LEAF_VALUE_UNSPECIFIED);
  EXPECT_FALSE(none->planner().has_condition_on_survival());
  EXPECT_EQ(none->planner().preset(), "");

  SessionSettings settings;
  settings.rollout_policy = rbplan::v1::ROLLOUT_POLICY_GUIDED;
  settings.leaf_value = rbplan::v1::LEAF_VALUE_HEURISTIC;
  settings.condition_on_survival = false;  // false is a value, not "unset"
  settings.planner_preset = "paper";
  absl::StatusOr<rbplan::v1::SessionConfig> config = MakeSessionConfig(settings);
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->planner().rollout_policy(), rbplan::v1::ROLLOUT_POLICY_GUIDED);
  EXPECT_EQ(config->planner().leaf_value(), rbplan::v1::LEAF_VALUE_HEURISTIC);
  ASSERT_TRUE(config->planner().has_condition_on_survival());
  EXPECT_FALSE(config->planner().condition_on_survival());
  EXPECT_EQ(config->planner().preset(), "paper");
  EXPECT_FALSE(config->planner().has_max_iterations());
}

TEST(SessionConfigTest, PlannerFlagsParseIntoTheSettings) {
  PlannerFlags flags;
  flags.rollout_policy = "guided";
  flags.leaf_value = "ZERO";
  flags.condition_on_survival = false;
  flags.preset = "paper";
  SessionSettings settings;
  ASSERT_TRUE(ApplyPlannerFlags(flags, &settings).ok());
  EXPECT_EQ(settings.rollout_policy, rbplan::v1::ROLLOUT_POLICY_GUIDED);
  EXPECT_EQ(settings.leaf_value, rbplan::v1::LEAF_VALUE_ZERO);
  EXPECT_EQ(settings.condition_on_survival, false);
  EXPECT_EQ(settings.planner_preset, "paper");

  // Flags not given leave the settings alone.
  SessionSettings untouched;
  ASSERT_TRUE(ApplyPlannerFlags(PlannerFlags(), &untouched).ok());
  EXPECT_FALSE(untouched.rollout_policy.has_value());
  EXPECT_FALSE(untouched.leaf_value.has_value());
  EXPECT_FALSE(untouched.condition_on_survival.has_value());
  EXPECT_FALSE(untouched.planner_preset.has_value());

  // A bad value names the flag and what it accepts.
  PlannerFlags bad_leaf;
  bad_leaf.leaf_value = "greedy";
  const absl::Status leaf_status = ApplyPlannerFlags(bad_leaf, &untouched);
  EXPECT_TRUE(absl::IsInvalidArgument(leaf_status));
  EXPECT_THAT(std::string(leaf_status.message()), HasSubstr("--leaf-value: "));
  EXPECT_THAT(std::string(leaf_status.message()), HasSubstr("rollout, zero, heuristic"));
  PlannerFlags bad_policy;
  bad_policy.rollout_policy = "unspecified";
  const absl::Status policy_status = ApplyPlannerFlags(bad_policy, &untouched);
  EXPECT_TRUE(absl::IsInvalidArgument(policy_status));
  EXPECT_THAT(std::string(policy_status.message()), HasSubstr("--rollout-policy: "));
  EXPECT_THAT(std::string(policy_status.message()), HasSubstr("random, heuristic, guided"));
  EXPECT_FALSE(untouched.leaf_value.has_value());
  EXPECT_FALSE(untouched.rollout_policy.has_value());
}

TEST(SessionConfigTest, ValidateRefusesWhatTheServerWould) {
  SessionSettings settings;
  settings.particles = 0;
  EXPECT_TRUE(absl::IsInvalidArgument(settings.Validate()));
  settings = {};
  settings.default_budget = absl::ZeroDuration();
  EXPECT_TRUE(absl::IsInvalidArgument(MakeSessionConfig(settings).status()));
  settings = {};
  settings.planner = rbplan::v1::PLANNER_ALGORITHM_UNSPECIFIED;
  EXPECT_TRUE(absl::IsInvalidArgument(settings.Validate()));
  settings = {};
  settings.leaf_value = rbplan::v1::LEAF_VALUE_UNSPECIFIED;
  EXPECT_TRUE(absl::IsInvalidArgument(settings.Validate()));
  settings = {};
  settings.rollout_policy = rbplan::v1::ROLLOUT_POLICY_UNSPECIFIED;
  EXPECT_TRUE(absl::IsInvalidArgument(MakeSessionConfig(settings).status()));
}

TEST(SessionConfigTest, ApplyOverridesAJsonConfig) {
  absl::StatusOr<rbplan::v1::SessionConfig> config = SessionConfigFromJson(
      R"({"filter": {"kind": "FILTER_KIND_RBPF", "particles": 10, "essThreshold": 0.3},
          "planner": {"max_iterations": 5}, "localization": {"dt": 0.5}})");
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_DOUBLE_EQ(config->localization().dt(), 0.5);
  EXPECT_EQ(config->planner().max_iterations(), 5);  // proto names are accepted too
  SessionSettings settings;
  settings.particles = 64;
  ASSERT_TRUE(ApplySessionSettings(settings, &*config).ok());
  EXPECT_EQ(config->filter().particles(), 64);
  EXPECT_DOUBLE_EQ(config->filter().ess_threshold(), 0.3);
}

TEST(SessionConfigTest, JsonTyposAreErrors) {
  EXPECT_TRUE(
      absl::IsInvalidArgument(SessionConfigFromJson(R"({"filter": {"particle": 10}})").status()));
  EXPECT_TRUE(absl::IsInvalidArgument(SessionConfigFromJson("{not json").status()));
}

TEST(EnumParsingTest, AcceptsShortAndFullNames) {
  for (const char* text : {"rbpf", "RBPF", "FILTER_KIND_RBPF"}) {
    absl::StatusOr<rbplan::v1::FilterKind> kind = ParseFilterKind(text);
    ASSERT_TRUE(kind.ok()) << text;
    EXPECT_EQ(*kind, rbplan::v1::FILTER_KIND_RBPF);
  }
  for (const char* text : {"rb-pomcpow", "rb_pomcpow", "PLANNER_ALGORITHM_RB_POMCPOW"}) {
    absl::StatusOr<rbplan::v1::PlannerAlgorithm> algorithm = ParsePlannerAlgorithm(text);
    ASSERT_TRUE(algorithm.ok()) << text;
    EXPECT_EQ(*algorithm, rbplan::v1::PLANNER_ALGORITHM_RB_POMCPOW);
  }
  EXPECT_EQ(*ParsePlannerAlgorithm("pomcpow-rb-sampled"),
            rbplan::v1::PLANNER_ALGORITHM_POMCPOW_RB_SAMPLED);
  for (const char* text : {"guided", "GUIDED", "ROLLOUT_POLICY_GUIDED"}) {
    absl::StatusOr<rbplan::v1::RolloutPolicy> policy = ParseRolloutPolicy(text);
    ASSERT_TRUE(policy.ok()) << text;
    EXPECT_EQ(*policy, rbplan::v1::ROLLOUT_POLICY_GUIDED);
  }
  EXPECT_EQ(*ParseRolloutPolicy("random"), rbplan::v1::ROLLOUT_POLICY_RANDOM);
  EXPECT_EQ(*ParseRolloutPolicy("heuristic"), rbplan::v1::ROLLOUT_POLICY_HEURISTIC);
  for (const char* text : {"zero", "Zero", "LEAF_VALUE_ZERO", "leaf-value-zero"}) {
    absl::StatusOr<rbplan::v1::LeafValue> leaf = ParseLeafValue(text);
    ASSERT_TRUE(leaf.ok()) << text;
    EXPECT_EQ(*leaf, rbplan::v1::LEAF_VALUE_ZERO);
  }
  EXPECT_EQ(*ParseLeafValue("rollout"), rbplan::v1::LEAF_VALUE_ROLLOUT);
  EXPECT_EQ(*ParseLeafValue("heuristic"), rbplan::v1::LEAF_VALUE_HEURISTIC);
  EXPECT_FALSE(ParseLeafValue("unspecified").ok());
  EXPECT_FALSE(ParseRolloutPolicy("").ok());
  EXPECT_FALSE(ParseRolloutPolicy("greedy").ok());
  EXPECT_FALSE(ParseFilterKind("kalman").ok());
  EXPECT_FALSE(ParseFilterKind("unspecified").ok());
  EXPECT_FALSE(ParsePlannerAlgorithm("").ok());
}

TEST(CliParsingTest, ObservationIsACommaSeparatedListOfFiniteNumbersOrNan) {
  absl::StatusOr<std::vector<double>> values = cli::ParseObservation("1.5, -0.25,3e1");
  ASSERT_TRUE(values.ok()) << values.status();
  EXPECT_EQ(*values, (std::vector<double>{1.5, -0.25, 30.0}));
  EXPECT_TRUE(absl::IsInvalidArgument(cli::ParseObservation("1,,2").status()));
  EXPECT_TRUE(absl::IsInvalidArgument(cli::ParseObservation("1,abc").status()));
  EXPECT_TRUE(absl::IsInvalidArgument(cli::ParseObservation("inf").status()));
  EXPECT_TRUE(absl::IsInvalidArgument(cli::ParseObservation("1,-inf").status()));
  // search_rescue's flat form marks what was not read with NaN; the server
  // refuses it for models that take none.
  values = cli::ParseObservation("4.9, 0.6, NaN,nan,nan,nan");
  ASSERT_TRUE(values.ok()) << values.status();
  ASSERT_EQ(values->size(), 6u);
  EXPECT_EQ((*values)[0], 4.9);
  EXPECT_EQ((*values)[1], 0.6);
  for (size_t i = 2; i < 6; ++i) EXPECT_TRUE(std::isnan((*values)[i])) << i;
}

TEST(CliParsingTest, ReadingsAndDetectionsByLandmark) {
  absl::StatusOr<rbplan::v1::LandmarkObservation> observation =
      cli::ParseLandmarkObservation(" 0:4.9:0.63, 2 : 11.25 : -2.5e-1 ", "0:1,2:0");
  ASSERT_TRUE(observation.ok()) << observation.status();
  ASSERT_EQ(observation->readings_size(), 2);
  EXPECT_EQ(observation->readings(0).landmark(), 0);
  EXPECT_EQ(observation->readings(0).range(), 4.9);
  EXPECT_EQ(observation->readings(0).bearing(), 0.63);
  EXPECT_EQ(observation->readings(1).landmark(), 2);
  EXPECT_EQ(observation->readings(1).range(), 11.25);
  EXPECT_EQ(observation->readings(1).bearing(), -0.25);
  ASSERT_EQ(observation->detections_size(), 2);
  EXPECT_EQ(observation->detections(0).landmark(), 0);
  EXPECT_TRUE(observation->detections(0).detected());
  EXPECT_EQ(observation->detections(1).landmark(), 2);
  EXPECT_FALSE(observation->detections(1).detected());

  // "none" and a flag not given (empty) are both nothing.
  for (const auto& [readings, detections] :
       std::vector<std::pair<std::string, std::string>>{{"none", ""}, {"", "NONE"}, {"", ""}}) {
    observation = cli::ParseLandmarkObservation(readings, detections);
    ASSERT_TRUE(observation.ok()) << observation.status();
    EXPECT_EQ(observation->readings_size(), 0);
    EXPECT_EQ(observation->detections_size(), 0);
  }
  // What the server judges passes: a landmark the map may not have, a range
  // beyond any sensor, a repeated landmark.
  observation = cli::ParseLandmarkObservation("-1:500:0,-1:1:1", "7:1");
  ASSERT_TRUE(observation.ok()) << observation.status();
  EXPECT_EQ(observation->readings_size(), 2);
}

TEST(CliParsingTest, MalformedPiecesNameTheFlagAndThePiece) {
  struct Case {
    std::string readings;
    std::string detections;
    std::vector<std::string> says;
  };
  const std::vector<Case> cases = {
      {"0:4.9", "", {"--readings", "piece 1", "\"0:4.9\"", "LANDMARK:RANGE:BEARING"}},
      {"0:4.9:0.6,1:2:3:4", "", {"--readings", "piece 2", "\"1:2:3:4\""}},
      {"0:4.9:0.6,", "", {"--readings", "piece 2", "empty"}},
      {"x:4.9:0.6", "", {"--readings", "LANDMARK \"x\""}},
      {"1.5:4.9:0.6", "", {"--readings", "LANDMARK \"1.5\""}},
      {"99999999999:4.9:0.6", "", {"--readings", "LANDMARK"}},
      {"0:abc:0.6", "", {"--readings", "RANGE \"abc\""}},
      {"0:nan:0.6", "", {"--readings", "RANGE \"nan\""}},
      {"0:4.9:inf", "", {"--readings", "BEARING \"inf\""}},
      {"none,0:4.9:0.6", "", {"--readings", "piece 1", "\"none\""}},
      {"", "0", {"--detections", "piece 1", "\"0\"", "LANDMARK:0 or LANDMARK:1"}},
      {"", "0:1,1:yes", {"--detections", "piece 2", "\"yes\"", "neither 0 nor 1"}},
      {"", "0:2", {"--detections", "\"2\""}},
      {"", "a:1", {"--detections", "LANDMARK \"a\""}},
      {"0:4.9:0.6", "0:1,,", {"--detections", "piece 2", "empty"}},
  };
  for (const Case& c : cases) {
    const absl::Status status = cli::ParseLandmarkObservation(c.readings, c.detections).status();
    EXPECT_TRUE(absl::IsInvalidArgument(status)) << c.readings << " | " << c.detections;
    for (const std::string& part : c.says) {
      EXPECT_THAT(std::string(status.message()), HasSubstr(part))
          << c.readings << " | " << c.detections;
    }
  }
}

TEST(CliParsingTest, OutputFormats) {
  EXPECT_EQ(*cli::ParseOutputFormat("json"), cli::OutputFormat::kJson);
  EXPECT_EQ(*cli::ParseOutputFormat("TEXT"), cli::OutputFormat::kText);
  EXPECT_FALSE(cli::ParseOutputFormat("yaml").ok());
}

TEST(CliOutputTest, JsonPrintsZerosSoScriptsFindEveryField) {
  rbplan::v1::Session session;
  session.set_name("sessions/abc");
  absl::StatusOr<std::string> json = cli::ToJson(session);
  ASSERT_TRUE(json.ok()) << json.status();
  EXPECT_NE(json->find("\"step\": \"0\""), std::string::npos) << *json;
  EXPECT_NE(json->find("\"observationDim\": 0"), std::string::npos) << *json;
}

TEST(CliOutputTest, TextShowsEachLandmarkOfASummary) {
  rbplan::v1::Belief belief;
  belief.set_name("sessions/abc/belief");
  rbplan::v1::BeliefSummary* summary = belief.mutable_summary();
  summary->set_step(3);
  for (int i = 0; i < 2; ++i) {
    rbplan::v1::LandmarkSummary* landmark = summary->add_landmarks();
    landmark->set_x(4.25 + i);
    landmark->set_y(-3.5);
    for (double v : {0.5, 0.125, 0.125, 0.25 * (i + 1)}) landmark->add_covariance(v);
    landmark->set_victim_probability(i == 0 ? 0.75 : 0.0625);
    landmark->set_visited(i == 0);
  }
  const std::string text = cli::BeliefText(belief);
  const std::vector<std::string> lines = absl::StrSplit(text, '\n');
  const auto line_with = [&](absl::string_view part) {
    return std::count_if(lines.begin(), lines.end(),
                         [&](const std::string& line) { return absl::StrContains(line, part); });
  };
  EXPECT_EQ(line_with("landmarks"), 1) << text;
  EXPECT_EQ(line_with("(4.25, -3.5)"), 1) << text;
  EXPECT_EQ(line_with("(5.25, -3.5)"), 1) << text;
  EXPECT_EQ(line_with("(0.5, 0.125, 0.125, 0.25)"), 1) << text;
  EXPECT_EQ(line_with("(0.5, 0.125, 0.125, 0.5)"), 1) << text;
  EXPECT_EQ(line_with("victim 0.7500  visited yes"), 1) << text;
  EXPECT_EQ(line_with("victim 0.0625  visited no"), 1) << text;
  rbplan::v1::Session session;
  *session.mutable_belief() = *summary;
  EXPECT_THAT(cli::SessionText(session), HasSubstr("(4.25, -3.5)"));
  rbplan::v1::UpdateBeliefResponse update;
  *update.mutable_belief() = *summary;
  EXPECT_THAT(cli::UpdateText(update), HasSubstr("(5.25, -3.5)"));

  // A model without landmarks (localization) prints no such line.
  summary->clear_landmarks();
  EXPECT_THAT(cli::BeliefText(belief), ::testing::Not(HasSubstr("landmarks")));
}

}  // namespace
}  // namespace rbplan::client
