// FormatJsonReport: the same numbers as the text report, for scripts.
// Latencies are in ms (fractional), counts are integers.

#include <string>

#include "client/load/json_writer.h"
#include "client/load/load_report.h"
#include "client/load/report_internal.h"
#include "client/load/session_workload.h"
#include "rbplan/v1/config.pb.h"

namespace rbplan::load {
namespace {

using report_internal::Ms;

void WriteLatency(const LatencyHistogram& histogram, JsonWriter& json) {
  json.BeginObject();
  json.Key("count").Int(histogram.count());
  json.Key("fastest").Number(Ms(histogram.min()));
  json.Key("slowest").Number(Ms(histogram.max()));
  json.Key("average").Number(histogram.mean() * 1e-6);
  for (const auto& spec : report_internal::ReportedPercentiles()) {
    json.Key(spec.key).Number(Ms(histogram.Percentile(spec.percentile)));
  }
  json.EndObject();
}

void WriteCodes(const OperationStats& stats, JsonWriter& json) {
  json.BeginObject();
  for (const auto& [code, count] : stats.codes) json.Key(code).Int(count);
  json.EndObject();
}

void WriteOperations(const CallRecorder& recorder, JsonWriter& json) {
  json.BeginObject();
  for (const auto& [name, stats] : recorder.operations()) {
    if (name == kCallOp) continue;
    json.Key(name).BeginObject();
    json.Key("count").Int(stats.count());
    json.Key("retries").Int(stats.retries);
    json.Key("status_codes");
    WriteCodes(stats, json);
    json.Key("latency_ms");
    WriteLatency(stats.ok, json);
    json.Key("refused_latency_ms");
    WriteLatency(stats.refused, json);
    json.EndObject();
  }
  json.EndObject();
}

void WriteOptions(const LoadOptions& options, JsonWriter& json) {
  json.BeginObject();
  json.Key("server").String(options.server);
  json.Key("mode").String(LoadModeName(options.mode));
  json.Key("sessions").Int(options.effective_sessions());
  json.Key("concurrency").Int(options.concurrency);
  json.Key("connections").Int(options.connections);
  json.Key("calls");
  options.calls ? json.Int(*options.calls) : json.Null();
  json.Key("duration_s");
  options.duration ? json.Number(absl::ToDoubleSeconds(*options.duration)) : json.Null();
  json.Key("warmup").String(WarmupToString(options.warmup));
  json.Key("rate_per_s").Number(options.rate);
  json.Key("loop").String(options.rate > 0.0 ? "open" : "closed");
  json.Key("budget_ms").Number(Ms(options.budget));
  json.Key("deadline_ms").Number(Ms(options.call_deadline()));
  json.Key("iterations");
  options.iterations ? json.Int(*options.iterations) : json.Null();
  // The model the sessions (and, in step and run modes, the worlds) are of.
  json.Key("scenario").String(options.ScenarioName());
  const client::SessionSettings& session = options.session;
  json.Key("filter");
  session.filter ? json.String(rbplan::v1::FilterKind_Name(*session.filter)) : json.Null();
  json.Key("particles");
  session.particles ? json.Int(*session.particles) : json.Null();
  json.Key("planner");
  session.planner ? json.String(rbplan::v1::PlannerAlgorithm_Name(*session.planner)) : json.Null();
  json.Key("planner_threads");
  session.threads ? json.Int(*session.threads) : json.Null();
  json.Key("planner_preset");
  session.planner_preset ? json.String(*session.planner_preset) : json.Null();
  json.Key("rollout_policy");
  session.rollout_policy ? json.String(rbplan::v1::RolloutPolicy_Name(*session.rollout_policy))
                         : json.Null();
  json.Key("leaf_value");
  session.leaf_value ? json.String(rbplan::v1::LeafValue_Name(*session.leaf_value)) : json.Null();
  json.Key("condition_on_survival");
  session.condition_on_survival ? json.Bool(*session.condition_on_survival) : json.Null();
  json.Key("seed");
  session.seed ? json.Int(static_cast<int64_t>(*session.seed)) : json.Null();
  json.Key("max_p99_ms");
  options.max_p99_ms ? json.Number(*options.max_p99_ms) : json.Null();
  json.Key("max_retries").Int(options.retry.max_retries);
  json.Key("retry_initial_backoff_ms").Number(Ms(options.retry.initial_backoff));
  json.Key("retry_max_backoff_ms").Number(Ms(options.retry.max_backoff));
  json.EndObject();
}

void WriteServerSide(const LoadResult& result, JsonWriter& json) {
  const PlanServerStats& server = result.measured.plan_server();
  json.BeginObject();
  json.Key("plans").Int(server.search.count());
  json.Key("search_ms");
  WriteLatency(server.search, json);
  json.Key("queue_wait_ms");
  WriteLatency(server.queue_wait, json);
  json.Key("overhead_ms");
  WriteLatency(server.overhead, json);
  json.Key("iterations_per_plan")
      .Number(server.search.count() == 0 ? 0.0
                                         : static_cast<double>(server.iterations) /
                                               static_cast<double>(server.search.count()));
  json.Key("stopped_on_budget").Int(server.stopped_on_deadline);
  json.Key("stopped_on_iterations").Int(server.stopped_on_iterations);
  json.EndObject();
}

void WriteMemory(const LoadResult& result, JsonWriter& json) {
  json.BeginObject();
  json.Key("server_pid").Int(result.options.server_pid);
  auto kib = [&json](const char* key, const std::optional<int64_t>& value) {
    json.Key(key);
    value ? json.Int(*value) : json.Null();
  };
  kib("vmrss_kib_before", result.rss_before_kib);
  kib("vmrss_kib_after_setup", result.rss_after_setup_kib);
  kib("vmrss_kib_after_run", result.rss_after_run_kib);
  json.Key("per_session_kib");
  if (result.rss_before_kib && result.rss_after_setup_kib) {
    json.Number(static_cast<double>(*result.rss_after_setup_kib - *result.rss_before_kib) /
                result.options.effective_sessions());
  } else {
    json.Null();
  }
  json.Key("error").String(result.rss_error);
  json.EndObject();
}

}  // namespace

std::string FormatJsonReport(const LoadResult& result) {
  const OperationStats& calls = result.measured.operation(kCallOp);
  const absl::Duration total = result.total_time();
  JsonWriter json;
  json.BeginObject();
  json.Key("tool").String("rbplan-load");
  json.Key("options");
  WriteOptions(result.options, json);
  json.Key("count").Int(calls.count());
  json.Key("ok").Int(calls.ok.count());
  json.Key("refused").Int(calls.refused.count());
  json.Key("failed").Int(calls.failed.count());
  json.Key("retries").Int(result.measured.total_retries());
  json.Key("warmup_calls").Int(result.warmup_calls);
  json.Key("total_ms").Number(Ms(total));
  json.Key("requests_per_sec").Number(report_internal::PerSecond(calls.count(), total));
  json.Key("accepted_per_sec").Number(report_internal::PerSecond(calls.ok.count(), total));
  json.Key("truncated").Bool(result.truncated);
  json.Key("late_starts").Int(result.late_starts);
  json.Key("episodes_restarted").Int(result.episodes_restarted);
  json.Key("percentile_method").String(report_internal::kPercentileMethod);
  json.Key("latency_ms");
  WriteLatency(calls.ok, json);
  json.Key("refused_latency_ms");
  WriteLatency(calls.refused, json);
  json.Key("failed_latency_ms");
  WriteLatency(calls.failed, json);
  json.Key("histogram").BeginArray();
  for (const auto& bin : report_internal::LinearBins(calls.ok, 10)) {
    json.BeginObject();
    json.Key("upper_ms").Number(Ms(bin.upper_nanos));
    json.Key("count").Int(bin.count);
    json.EndObject();
  }
  json.EndArray();
  json.Key("status_codes");
  WriteCodes(calls, json);
  json.Key("error_examples").BeginObject();
  for (const auto& [code, message] : calls.example_messages) json.Key(code).String(message);
  json.EndObject();
  json.Key("rpcs");
  WriteOperations(result.measured, json);
  json.Key("server");
  WriteServerSide(result, json);
  json.Key("setup").BeginObject();
  json.Key("setup_ms").Number(Ms(result.setup_time));
  json.Key("teardown_ms").Number(Ms(result.teardown_time));
  json.Key("rpcs");
  WriteOperations(result.setup, json);
  json.EndObject();
  if (result.options.server_pid > 0) {
    json.Key("memory");
    WriteMemory(result, json);
  }
  const SloVerdict slo = CheckSlo(result);
  json.Key("slo");
  if (slo.checked) {
    json.BeginObject();
    json.Key("max_p99_ms").Number(slo.limit_ms);
    json.Key("p99_ms");
    slo.p99_ms ? json.Number(*slo.p99_ms) : json.Null();
    json.Key("met").Bool(slo.met);
    json.EndObject();
  } else {
    json.Null();
  }
  json.EndObject();
  return json.Finish();
}

}  // namespace rbplan::load
