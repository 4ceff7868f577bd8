// FormatTextReport: the ghz-like summary for people.

#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/load/load_report.h"
#include "client/load/report_internal.h"
#include "client/load/session_workload.h"

namespace rbplan::load {
namespace {

using report_internal::Ms;

std::string OptionsLine(const LoadOptions& options) {
  std::string line = absl::StrCat(
      "rbplan-load: mode=", LoadModeName(options.mode), " scenario=", options.ScenarioName(),
      " server=", options.server, " sessions=", options.effective_sessions(),
      " concurrency=", options.concurrency, " connections=", options.connections,
      " budget=", absl::FormatDuration(options.budget),
      " deadline=", absl::FormatDuration(options.call_deadline()),
      " iterations=", options.iterations ? absl::StrCat(*options.iterations) : "session default");
  if (options.rate > 0.0) {
    absl::StrAppendFormat(&line, " open loop at %.1f/s", options.rate);
  } else {
    absl::StrAppend(&line, " closed loop");
  }
  if (options.calls) absl::StrAppend(&line, " calls=", *options.calls);
  if (options.duration)
    absl::StrAppend(&line, " duration=", absl::FormatDuration(*options.duration));
  absl::StrAppend(&line, " warmup=", WarmupToString(options.warmup));
  if (options.retry.max_retries > 0) {
    absl::StrAppend(&line, " retries=", options.retry.max_retries,
                    " backoff=", absl::FormatDuration(options.retry.initial_backoff), "..",
                    absl::FormatDuration(options.retry.max_backoff));
  }
  absl::StrAppend(&line, "\n");
  return line;
}

// "p50 1.234 ms, p99 2.345 ms, max 3.456 ms" or "-" when empty.
std::string Brief(const LatencyHistogram& histogram) {
  if (histogram.count() == 0) return "-";
  return absl::StrFormat("p50 %.3f ms, p99 %.3f ms, max %.3f ms", Ms(histogram.Percentile(50)),
                         Ms(histogram.Percentile(99)), Ms(histogram.max()));
}

void AppendOperations(const CallRecorder& recorder, std::string* out) {
  for (const auto& [name, stats] : recorder.operations()) {
    if (name == kCallOp) continue;
    absl::StrAppendFormat(out, "  %-14s count %-7d ok %-7d refused %-6d failed %-6d  %s%s\n", name,
                          stats.count(), stats.ok.count(), stats.refused.count(),
                          stats.failed.count(), Brief(stats.ok),
                          stats.retries > 0 ? absl::StrCat("  (", stats.retries, " retries)") : "");
  }
}

}  // namespace

std::string FormatTextReport(const LoadResult& result) {
  const OperationStats& calls = result.measured.operation(kCallOp);
  const LatencyHistogram& ok = calls.ok;
  const absl::Duration total = result.total_time();
  std::string out = OptionsLine(result.options);
  absl::StrAppend(&out, "\nSummary:\n");
  absl::StrAppendFormat(&out, "  Count:        %d (accepted %d, refused %d, failed %d)\n",
                        calls.count(), ok.count(), calls.refused.count(), calls.failed.count());
  absl::StrAppendFormat(&out, "  Total:        %.2f ms\n", Ms(total));
  absl::StrAppendFormat(&out, "  Slowest:      %.3f ms\n", Ms(ok.max()));
  absl::StrAppendFormat(&out, "  Fastest:      %.3f ms\n", Ms(ok.min()));
  absl::StrAppendFormat(&out, "  Average:      %.3f ms\n", ok.mean() * 1e-6);
  absl::StrAppendFormat(&out, "  Requests/sec: %.2f (accepted %.2f)\n",
                        report_internal::PerSecond(calls.count(), total),
                        report_internal::PerSecond(ok.count(), total));
  absl::StrAppend(&out, "  (latencies of accepted calls; ", result.warmup_calls,
                  " warmup calls not counted)\n");
  if (result.options.retry.max_retries > 0) {
    absl::StrAppend(
        &out, "  Retries:      ", result.measured.total_retries(),
        " (RPCs tried again after RESOURCE_EXHAUSTED or UNAVAILABLE; the waits count in "
        "the latency)\n");
  }
  if (result.truncated) absl::StrAppend(&out, "  STOPPED EARLY: --max-time ran out\n");
  if (result.options.rate > 0.0) {
    absl::StrAppend(&out, "  Late starts:  ", result.late_starts,
                    " (every thread busy at the scheduled time; latency counts from it)\n");
  }

  absl::StrAppend(&out, "\nResponse time histogram (ms):\n", FormatAsciiHistogram(ok));
  absl::StrAppend(&out, "\nLatency distribution:\n");
  for (const auto& spec : report_internal::ReportedPercentiles()) {
    absl::StrAppendFormat(&out, "  %s %% in %.3f ms\n", spec.label,
                          Ms(ok.Percentile(spec.percentile)));
  }

  absl::StrAppend(&out, "\nRefused (RESOURCE_EXHAUSTED, answered at once by admission control):\n");
  absl::StrAppendFormat(&out, "  Count:   %d\n", calls.refused.count());
  absl::StrAppend(&out, "  Latency: ", Brief(calls.refused), "\n");

  absl::StrAppend(&out, "\nStatus code distribution:\n");
  for (const auto& [code, count] : calls.codes) {
    absl::StrAppendFormat(&out, "  [%s]%*s%d responses\n", code,
                          std::max(1, 22 - static_cast<int>(code.size())), "", count);
  }
  if (!calls.example_messages.empty()) {
    absl::StrAppend(&out, "\nError distribution (one example per code):\n");
    for (const auto& [code, message] : calls.example_messages) {
      const auto found = calls.codes.find(code);
      absl::StrAppendFormat(&out, "  [%d]   %s: %s\n",
                            found == calls.codes.end() ? 0 : found->second, code, message);
    }
  }

  absl::StrAppend(&out, "\nRPCs:\n");
  AppendOperations(result.measured, &out);

  const PlanServerStats& server = result.measured.plan_server();
  if (server.search.count() > 0) {
    absl::StrAppend(&out, "\nServer side (accepted plans, from PlanStatistics):\n");
    absl::StrAppend(&out, "  search:     ", Brief(server.search), "\n");
    absl::StrAppend(&out, "  queue wait: ", Brief(server.queue_wait), "\n");
    absl::StrAppend(&out, "  overhead:   ", Brief(server.overhead),
                    result.options.mode == LoadMode::kRun
                        ? "  (client latency - search - queue wait; includes the filter step)\n"
                        : "  (client latency - search - queue wait)\n");
    absl::StrAppendFormat(
        &out, "  iterations: %.1f per plan; stopped on budget %d, on iteration cap %d\n",
        static_cast<double>(server.iterations) / static_cast<double>(server.search.count()),
        server.stopped_on_deadline, server.stopped_on_iterations);
  }

  absl::StrAppendFormat(&out, "\nSetup: %.1f ms, teardown: %.1f ms, episodes restarted: %d\n",
                        Ms(result.setup_time), Ms(result.teardown_time), result.episodes_restarted);
  AppendOperations(result.setup, &out);

  if (result.options.server_pid > 0) {
    absl::StrAppend(&out, "\nServer memory (VmRSS of pid ", result.options.server_pid, "):\n");
    auto mib = [](const std::optional<int64_t>& kib) {
      return kib ? absl::StrFormat("%.1f MiB", static_cast<double>(*kib) / 1024.0)
                 : std::string("-");
    };
    absl::StrAppend(&out, "  before sessions: ", mib(result.rss_before_kib),
                    ", after setup: ", mib(result.rss_after_setup_kib),
                    ", after run: ", mib(result.rss_after_run_kib), "\n");
    if (result.rss_before_kib && result.rss_after_setup_kib) {
      absl::StrAppendFormat(
          &out, "  per session: %.2f KiB\n",
          static_cast<double>(*result.rss_after_setup_kib - *result.rss_before_kib) /
              result.options.effective_sessions());
    }
    if (!result.rss_error.empty()) absl::StrAppend(&out, "  (", result.rss_error, ")\n");
  }

  const SloVerdict slo = CheckSlo(result);
  if (slo.checked) {
    absl::StrAppendFormat(
        &out, "\nSLO: p99 %s <= %.3f ms: %s\n",
        slo.p99_ms ? absl::StrFormat("%.3f ms", *slo.p99_ms) : "(no accepted call)", slo.limit_ms,
        slo.met ? "met" : "BREACHED");
  }
  return out;
}

}  // namespace rbplan::load
