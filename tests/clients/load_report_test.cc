// rbplan-load's report: the JSON parses back (through protobuf's JSON parser
// into a google.protobuf.Struct) with the numbers recorded, the text report
// carries the same figures, and the SLO verdict. No server needed.

#include "client/load/load_report.h"

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "absl/status/status.h"
#include "client/load/json_writer.h"
#include "client/load/load_driver.h"
#include "client/load/session_workload.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace rbplan::load {
namespace {

using google::protobuf::Struct;
using google::protobuf::Value;
using testing::HasSubstr;

Struct ParseJson(const std::string& json) {
  Struct parsed;
  const auto status = google::protobuf::util::JsonStringToMessage(json, &parsed);
  EXPECT_TRUE(status.ok()) << status.ToString() << "\n" << json;
  return parsed;
}

const Value& Field(const Struct& object, const std::string& key) {
  const auto it = object.fields().find(key);
  if (it == object.fields().end()) {
    ADD_FAILURE() << "no field " << key;
    static const Value* const kNull = new Value();
    return *kNull;
  }
  return it->second;
}

double Number(const Struct& object, const std::string& key) {
  return Field(object, key).number_value();
}

const Struct& Object(const Struct& object, const std::string& key) {
  return Field(object, key).struct_value();
}

// 1000 accepted plans of 20.000..20.999 ms, 40 refusals of 0.1..0.139 ms and
// 2 deadline failures, over a span of exactly 10 s.
LoadResult SyntheticResult() {
  LoadResult result;
  result.options.server = "127.0.0.1:1234";
  result.options.mode = LoadMode::kPlan;
  result.options.concurrency = 2;
  result.options.calls = 1042;
  result.options.iterations = 1000000;
  result.options.max_p99_ms = 25.0;
  CallRecorder& measured = result.measured;
  for (int i = 0; i < 1000; ++i) {
    const int64_t latency = 20'000'000 + i * 1000;
    measured.Record(kCallOp, absl::OkStatus(), latency);
    measured.Record(kPlanOp, absl::OkStatus(), latency);
    measured.RecordPlanServerSide(latency, latency - 300'000, 50'000, 400, true, false);
  }
  for (int i = 0; i < 40; ++i) {
    const absl::Status refused = absl::ResourceExhaustedError("server overloaded: \"quoted\"\n");
    measured.Record(kCallOp, refused, 100'000 + i * 1000);
    measured.Record(kPlanOp, refused, 100'000 + i * 1000);
  }
  for (int i = 0; i < 2; ++i) {
    measured.Record(kCallOp, absl::DeadlineExceededError("Deadline Exceeded"), 30'000'000);
    measured.Record(kPlanOp, absl::DeadlineExceededError("Deadline Exceeded"), 30'000'000);
  }
  measured.NoteSpan(1'000'000'000, 11'000'000'000);
  result.setup.Record(kCreateSessionOp, absl::OkStatus(), 1'500'000);
  result.setup.Record(kCreateSessionOp, absl::OkStatus(), 2'500'000);
  result.warmup_calls = 10;
  return result;
}

TEST(JsonWriterTest, EscapesAndNests) {
  JsonWriter json;
  json.BeginObject();
  json.Key("text").String("a \"b\" \\ c\n\t\x01");
  json.Key("list").BeginArray().Int(1).Number(2.5).Bool(true).Null().EndArray();
  json.Key("empty").BeginObject().EndObject();
  json.Key("nan").Number(std::nan(""));
  json.EndObject();
  const Struct parsed = ParseJson(json.Finish());
  EXPECT_EQ(Field(parsed, "text").string_value(), "a \"b\" \\ c\n\t\x01");
  const auto& list = Field(parsed, "list").list_value();
  ASSERT_EQ(list.values_size(), 4);
  EXPECT_EQ(list.values(0).number_value(), 1);
  EXPECT_EQ(list.values(1).number_value(), 2.5);
  EXPECT_TRUE(list.values(2).bool_value());
  EXPECT_TRUE(list.values(3).has_null_value());
  EXPECT_TRUE(Field(parsed, "nan").has_null_value());
  EXPECT_EQ(Object(parsed, "empty").fields_size(), 0);
}

TEST(LoadReportTest, JsonParsesBackWithTheRecordedNumbers) {
  const LoadResult result = SyntheticResult();
  const Struct report = ParseJson(FormatJsonReport(result));

  EXPECT_EQ(Field(report, "tool").string_value(), "rbplan-load");
  EXPECT_EQ(Number(report, "count"), 1042);
  EXPECT_EQ(Number(report, "ok"), 1000);
  EXPECT_EQ(Number(report, "refused"), 40);
  EXPECT_EQ(Number(report, "failed"), 2);
  EXPECT_EQ(Number(report, "warmup_calls"), 10);
  EXPECT_DOUBLE_EQ(Number(report, "total_ms"), 10'000);
  EXPECT_DOUBLE_EQ(Number(report, "requests_per_sec"), 104.2);
  EXPECT_DOUBLE_EQ(Number(report, "accepted_per_sec"), 100);

  const Struct& latency = Object(report, "latency_ms");
  EXPECT_EQ(Number(latency, "count"), 1000);
  EXPECT_DOUBLE_EQ(Number(latency, "fastest"), 20.0);
  EXPECT_DOUBLE_EQ(Number(latency, "slowest"), 20.999);
  EXPECT_NEAR(Number(latency, "average"), 20.4995, 1e-6);
  // Exact nearest-rank p50 is the 500th value, 20.499 ms; p99 the 990th.
  EXPECT_NEAR(Number(latency, "p50"), 20.499, 20.499 * 0.01);
  EXPECT_NEAR(Number(latency, "p99"), 20.989, 20.989 * 0.01);
  double previous = 0;
  for (const char* key :
       {"fastest", "p10", "p25", "p50", "p75", "p90", "p95", "p99", "p99_9", "slowest"}) {
    EXPECT_GE(Number(latency, key), previous) << key;
    previous = Number(latency, key);
  }

  const Struct& refused = Object(report, "refused_latency_ms");
  EXPECT_EQ(Number(refused, "count"), 40);
  EXPECT_DOUBLE_EQ(Number(refused, "fastest"), 0.1);
  EXPECT_DOUBLE_EQ(Number(refused, "slowest"), 0.139);

  const Struct& codes = Object(report, "status_codes");
  EXPECT_EQ(Number(codes, "OK"), 1000);
  EXPECT_EQ(Number(codes, "RESOURCE_EXHAUSTED"), 40);
  EXPECT_EQ(Number(codes, "DEADLINE_EXCEEDED"), 2);
  EXPECT_EQ(Field(Object(report, "error_examples"), "RESOURCE_EXHAUSTED").string_value(),
            "server overloaded: \"quoted\"\n");

  int64_t binned = 0;
  for (const Value& bin : Field(report, "histogram").list_value().values()) {
    binned += static_cast<int64_t>(Number(bin.struct_value(), "count"));
  }
  EXPECT_EQ(binned, 1000);

  const Struct& plan = Object(Object(report, "rpcs"), "Plan");
  EXPECT_EQ(Number(plan, "count"), 1042);
  EXPECT_EQ(Object(report, "rpcs").fields().count("call"), 0u);  // the load call is the summary

  const Struct& server = Object(report, "server");
  EXPECT_EQ(Number(server, "plans"), 1000);
  EXPECT_EQ(Number(server, "iterations_per_plan"), 400);
  EXPECT_EQ(Number(server, "stopped_on_budget"), 1000);
  EXPECT_NEAR(Number(Object(server, "overhead_ms"), "p50"), 0.25, 0.25 * 0.01);

  const Struct& create = Object(Object(Object(report, "setup"), "rpcs"), "CreateSession");
  EXPECT_EQ(Number(create, "count"), 2);
  EXPECT_DOUBLE_EQ(Number(Object(create, "latency_ms"), "slowest"), 2.5);

  const Struct& options = Object(report, "options");
  EXPECT_EQ(Field(options, "mode").string_value(), "plan");
  EXPECT_EQ(Number(options, "iterations"), 1000000);
  EXPECT_TRUE(Field(options, "duration_s").has_null_value());
  EXPECT_EQ(Number(options, "deadline_ms"), 30);
  // Planner settings not given are null (the server's defaults), not guessed.
  for (const char* key :
       {"planner", "planner_preset", "rollout_policy", "leaf_value", "condition_on_survival"}) {
    EXPECT_TRUE(Field(options, key).has_null_value()) << key;
  }

  const Struct& slo = Object(report, "slo");
  EXPECT_TRUE(Field(slo, "met").bool_value());
  EXPECT_EQ(Number(slo, "max_p99_ms"), 25);
  EXPECT_EQ(report.fields().count("memory"), 0u);  // no --server-pid
}

TEST(LoadReportTest, OptionsNameThePlannerSettingsGiven) {
  LoadResult result = SyntheticResult();
  result.options.session.planner_preset = "paper";
  result.options.session.rollout_policy = rbplan::v1::ROLLOUT_POLICY_GUIDED;
  result.options.session.leaf_value = rbplan::v1::LEAF_VALUE_ZERO;
  result.options.session.condition_on_survival = false;
  const Struct options = Object(ParseJson(FormatJsonReport(result)), "options");
  EXPECT_EQ(Field(options, "planner_preset").string_value(), "paper");
  EXPECT_EQ(Field(options, "rollout_policy").string_value(), "ROLLOUT_POLICY_GUIDED");
  EXPECT_EQ(Field(options, "leaf_value").string_value(), "LEAF_VALUE_ZERO");
  ASSERT_EQ(Field(options, "condition_on_survival").kind_case(), Value::kBoolValue);
  EXPECT_FALSE(Field(options, "condition_on_survival").bool_value());
}

TEST(LoadReportTest, OptionsNameTheScenario) {
  LoadResult result = SyntheticResult();
  // No --config_json: the canonical localization problem.
  EXPECT_EQ(
      Field(Object(ParseJson(FormatJsonReport(result)), "options"), "scenario").string_value(),
      "localization");
  rbplan::v1::SessionConfig config;
  result.options.config = config;  // the scenario unset: the server's canonical one
  EXPECT_EQ(result.options.ScenarioName(), "localization");
  config.mutable_search_rescue();
  result.options.config = config;
  EXPECT_EQ(
      Field(Object(ParseJson(FormatJsonReport(result)), "options"), "scenario").string_value(),
      "search_rescue");
  EXPECT_NE(FormatTextReport(result).find(" scenario=search_rescue "), std::string::npos);
  config.mutable_named()->set_model("beacon");
  result.options.config = config;
  EXPECT_EQ(result.options.ScenarioName(), "beacon");
}

TEST(LoadReportTest, SloVerdicts) {
  LoadResult result = SyntheticResult();
  EXPECT_TRUE(CheckSlo(result).met);
  result.options.max_p99_ms = 0.001;
  const SloVerdict breached = CheckSlo(result);
  EXPECT_TRUE(breached.checked);
  EXPECT_FALSE(breached.met);
  EXPECT_NEAR(*breached.p99_ms, 20.989, 0.21);

  result.options.max_p99_ms.reset();
  EXPECT_FALSE(CheckSlo(result).checked);

  // Nothing accepted: the SLO cannot have been met.
  LoadResult refused_only;
  refused_only.options.max_p99_ms = 1000;
  refused_only.measured.Record(kCallOp, absl::ResourceExhaustedError("x"), 100);
  EXPECT_FALSE(CheckSlo(refused_only).met);
  EXPECT_FALSE(CheckSlo(refused_only).p99_ms.has_value());
  const Struct report = ParseJson(FormatJsonReport(refused_only));
  EXPECT_TRUE(Field(Object(report, "slo"), "p99_ms").has_null_value());
  EXPECT_EQ(Number(report, "total_ms"), 0);  // no span recorded
}

TEST(LoadReportTest, TextCarriesTheSameFigures) {
  LoadResult result = SyntheticResult();
  result.options.server_pid = 42;
  result.rss_before_kib = 10 * 1024;
  result.rss_after_setup_kib = 20 * 1024;
  const std::string text = FormatTextReport(result);
  EXPECT_THAT(text, HasSubstr("Count:        1042 (accepted 1000, refused 40, failed 2)"));
  EXPECT_THAT(text, HasSubstr("Total:        10000.00 ms"));
  EXPECT_THAT(text, HasSubstr("Slowest:      20.999 ms"));
  EXPECT_THAT(text, HasSubstr("Fastest:      20.000 ms"));
  EXPECT_THAT(text, HasSubstr("Requests/sec: 104.20 (accepted 100.00)"));
  EXPECT_THAT(text, HasSubstr("Response time histogram (ms):"));
  EXPECT_THAT(text, HasSubstr("99.9 % in "));
  EXPECT_THAT(text, HasSubstr("[RESOURCE_EXHAUSTED]"));
  EXPECT_THAT(text, HasSubstr("p50 0.1"));  // the refusals' latency
  EXPECT_THAT(text, HasSubstr("CreateSession"));
  // 10 MiB over the 2 sessions (one per thread).
  EXPECT_THAT(text, HasSubstr("per session: 5120.00 KiB"));
  EXPECT_THAT(text, HasSubstr("SLO: p99 "));
  EXPECT_THAT(text, HasSubstr(": met"));
  // Exactly ten bars, one per bin, the fullest 40 wide.
  const std::string histogram = FormatAsciiHistogram(result.measured.operation(kCallOp).ok);
  EXPECT_EQ(std::count(histogram.begin(), histogram.end(), '\n'), 10);
  EXPECT_THAT(histogram, HasSubstr(std::string(40, '#')));
}

TEST(LoadReportTest, MemoryInJsonWhenAServerPidIsGiven) {
  LoadResult result = SyntheticResult();
  result.options.server_pid = 42;
  result.options.sessions = 4;
  result.rss_before_kib = 1000;
  result.rss_after_setup_kib = 1400;
  const Struct memory = Object(ParseJson(FormatJsonReport(result)), "memory");
  EXPECT_EQ(Number(memory, "server_pid"), 42);
  EXPECT_EQ(Number(memory, "vmrss_kib_after_setup"), 1400);
  EXPECT_EQ(Number(memory, "per_session_kib"), 100);
  EXPECT_TRUE(Field(memory, "vmrss_kib_after_run").has_null_value());
}

}  // namespace
}  // namespace rbplan::load
