// rbplan_budget_floor: how late a perfect anytime planner returns from a time
// budget on this machine. Each "plan" runs iterations of a fixed cost (a spin
// on the clock, no memory, no allocation) under the planner's own stopping
// rule (core/planners/search_terminator.h: no iteration is started that is
// expected to overrun the deadline), on --threads threads at once like the
// server's workers. Whatever overrun remains is the machine's: the thread
// lost its CPU (to the hypervisor, the kernel or another thread) inside the
// plan's last iteration. It also reports every gap of over 1 ms between two
// consecutive clock readings, i.e. the stalls themselves.
//
//   rbplan_budget_floor [--budget=20ms] [--plans=500] [--iteration=20us] [--threads=2]
//
// docs/PERFORMANCE.md ("Where the p99 goes") sets a plan's p99 over the wire
// beside this floor.

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <thread>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/time/time.h"
#include "core/planners/planner_budget.h"
#include "core/planners/search_terminator.h"
#include "core/util/command_line.h"

ABSL_FLAG(absl::Duration, budget, absl::Milliseconds(20), "Time budget of each plan.");
ABSL_FLAG(int, plans, 500, "Plans per thread.");
ABSL_FLAG(absl::Duration, iteration, absl::Microseconds(20),
          "Cost of one synthetic iteration (the planners' are 10-300 us).");
ABSL_FLAG(int, threads, 2, "Threads planning at once (the server's workers).");

namespace {

struct ThreadResult {
  std::vector<double> plan_ms;
  std::vector<double> gap_ms;  // clock gaps over 1 ms
  double run_seconds = 0;
};

// Spins until `until`, recording gaps between consecutive clock readings.
void SpinUntil(const rbplan::SteadyPlannerClock& clock, int64_t until, int64_t* last_reading,
               std::vector<double>* gaps) {
  while (true) {
    const int64_t now = clock.NowNanos();
    if (now - *last_reading > 1000000) gaps->push_back((now - *last_reading) * 1e-6);
    *last_reading = now;
    if (now >= until) return;
  }
}

ThreadResult RunPlans(int plans, int64_t budget_nanos, int64_t iteration_nanos) {
  const rbplan::SteadyPlannerClock clock;
  ThreadResult result;
  const int64_t run_start = clock.NowNanos();
  int64_t last_reading = run_start;
  for (int i = 0; i < plans; ++i) {
    const int64_t start = clock.NowNanos();
    rbplan::planner_internal::SearchTerminator terminator(&clock, start, budget_nanos,
                                                          INT64_MAX, nullptr);
    while (terminator.ShouldStartIteration()) {
      SpinUntil(clock, clock.NowNanos() + iteration_nanos, &last_reading, &result.gap_ms);
      terminator.IterationDone();
    }
    result.plan_ms.push_back((clock.NowNanos() - start) * 1e-6);
  }
  result.run_seconds = (clock.NowNanos() - run_start) * 1e-9;
  return result;
}

double Percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0;
  const size_t index = std::min(sorted.size() - 1, static_cast<size_t>(p / 100 * sorted.size()));
  return sorted[index];
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage("rbplan_budget_floor: a perfect planner's overrun on this machine.");
  rbplan::ListOwnFlagsInHelp();
  rbplan::UnderscoreFlagArgv args(argc, argv);
  absl::ParseCommandLine(args.argc(), args.argv());
  const int64_t budget_nanos = absl::ToInt64Nanoseconds(absl::GetFlag(FLAGS_budget));
  const int64_t iteration_nanos = absl::ToInt64Nanoseconds(absl::GetFlag(FLAGS_iteration));
  const int plans = absl::GetFlag(FLAGS_plans);
  const int threads = absl::GetFlag(FLAGS_threads);
  if (budget_nanos <= 0 || iteration_nanos <= 0 || iteration_nanos > budget_nanos || plans < 1 ||
      threads < 1) {
    std::fprintf(stderr,
                 "rbplan_budget_floor: need --budget > 0, 0 < --iteration <= --budget, "
                 "--plans >= 1, --threads >= 1\n");
    return 2;
  }
  std::vector<ThreadResult> results(threads);
  std::vector<std::thread> workers;
  for (int t = 0; t < threads; ++t) {
    workers.emplace_back([&, t] { results[t] = RunPlans(plans, budget_nanos, iteration_nanos); });
  }
  for (std::thread& worker : workers) worker.join();

  std::vector<double> plan_ms, gap_ms;
  double seconds = 0;
  for (const ThreadResult& r : results) {
    plan_ms.insert(plan_ms.end(), r.plan_ms.begin(), r.plan_ms.end());
    gap_ms.insert(gap_ms.end(), r.gap_ms.begin(), r.gap_ms.end());
    seconds = std::max(seconds, r.run_seconds);
  }
  std::sort(plan_ms.begin(), plan_ms.end());
  std::sort(gap_ms.begin(), gap_ms.end());
  const double budget_ms = budget_nanos * 1e-6;
  const auto over = std::count_if(plan_ms.begin(), plan_ms.end(),
                                  [&](double ms) { return ms > budget_ms + 2; });
  double lost_ms = 0;
  for (double g : gap_ms) lost_ms += g;
  std::printf("rbplan_budget_floor: %d threads x %d plans of %.3g ms, iterations of %.3g us\n",
              threads, plans, budget_ms, iteration_nanos * 1e-3);
  std::printf("  plan time   p50 %.3f  p90 %.3f  p99 %.3f  p99.9 %.3f  max %.3f ms\n",
              Percentile(plan_ms, 50), Percentile(plan_ms, 90), Percentile(plan_ms, 99),
              Percentile(plan_ms, 99.9), plan_ms.back());
  std::printf("  over budget + 2 ms: %lld of %zu (%.2f%%)\n", static_cast<long long>(over),
              plan_ms.size(), 100.0 * over / plan_ms.size());
  std::printf("  clock gaps > 1 ms: %zu in %.1f s of %d threads (%.1f/s per thread), %.0f ms lost",
              gap_ms.size(), seconds, threads, gap_ms.size() / seconds / threads, lost_ms);
  if (!gap_ms.empty()) {
    std::printf(", p50 %.2f, p90 %.2f, max %.2f ms", Percentile(gap_ms, 50),
                Percentile(gap_ms, 90), gap_ms.back());
  }
  std::printf("\n");
  return 0;
}
