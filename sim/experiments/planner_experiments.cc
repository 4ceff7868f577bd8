#include "sim/experiments/planner_experiments.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "sim/experiments/closed_loop.h"

namespace rbplan::sim::experiments {
namespace {

const std::vector<std::string> kRewardHeader = {
    "planner", "filter", "quadrature", "iterations", "budget_ms", "episodes", "mean_return",
    "se_return", "goal_rate", "obstacle_rate", "mean_steps", "mean_plan_ms", "mean_iterations",
    "upper_bound"};
const std::vector<std::string> kRewardNumeric = {
    "iterations", "budget_ms", "episodes", "mean_return", "se_return", "goal_rate",
    "obstacle_rate", "mean_steps", "mean_plan_ms", "mean_iterations", "upper_bound"};

std::string QuadratureLabel(const PlannerPoint& point) {
  // Only the Rao-Blackwellized planners integrate with a rule.
  if (!IsRaoBlackwellized(point.agent.planner.algorithm)) return "none";
  return absl::StrCat(point.agent.planner.simulate_quadrature.ToString(), "/",
                      point.agent.planner.rollout_quadrature.ToString());
}

// Runs every point and writes one row per point.
absl::Status RunGrid(const std::vector<PlannerPoint>& points, const ExperimentSettings& settings,
                     const std::string& file) {
  auto rules = std::make_shared<QuadratureRuleCache>();
  CsvTable table(kRewardHeader);
  for (const PlannerPoint& point : points) {
    absl::StatusOr<PointSummary> s = RunPoint(point, settings, rules);
    if (!s.ok()) return s.status();
    const double budget_ms = static_cast<double>(point.budget.time_budget_nanos) * 1e-6;
    table.AddRow({point.label, point.filter_label, QuadratureLabel(point),
                  Cell(point.budget.max_iterations), Cell(budget_ms), Cell(s->episodes),
                  Cell(s->mean_return), Cell(s->se_return), Cell(s->goal_rate),
                  Cell(s->obstacle_rate), Cell(s->mean_steps), Cell(s->mean_plan_ms),
                  Cell(s->mean_iterations), Cell(s->mean_upper_bound)});
    std::printf("  %-20s %-10s it=%-7lld budget=%4.0f ms: return %7.2f ± %5.2f  goal %.2f  "
                "%.3f ms/plan  %.0f it/plan\n",
                point.label.c_str(), point.filter_label.c_str(),
                static_cast<long long>(point.budget.max_iterations), budget_ms, s->mean_return,
                s->se_return, s->goal_rate, s->mean_plan_ms, s->mean_iterations);
    std::fflush(stdout);
  }
  const std::string path = OutputPath(settings, file);
  if (absl::Status status = table.Write(path); !status.ok()) return status;
  return CheckCsv(path, static_cast<int>(points.size()), kRewardNumeric);
}

}  // namespace

absl::Status RunRewardVsIterations(const ExperimentSettings& settings) {
  const std::vector<int> levels =
      settings.quick ? std::vector<int>{1, 3} : std::vector<int>{1, 2, 3, 4, 5};
  const std::vector<int> iterations = settings.quick ? std::vector<int>{50, 200}
                                                     : std::vector<int>{50, 100, 200, 500, 1000};
  // Beyond the paper's grid: RB-POMCPOW q = 3 at more iterations, so that its
  // reward-against-time curve has points past 50 iterations.
  const std::vector<int> rb_extra =
      settings.quick ? std::vector<int>{} : std::vector<int>{200, 1000};
  std::vector<PlannerPoint> points;
  for (const int q : levels) points.push_back(RbPomcpowPoint(q, 50));
  for (const int n : rb_extra) points.push_back(RbPomcpowPoint(3, n));
  for (const int n : iterations) points.push_back(PomcpowSirpfPoint(n));
  for (const int n : iterations) points.push_back(PomcpowRbSampledPoint(n));
  return RunGrid(points, settings, "reward_vs_iterations.csv");
}

absl::Status RunRewardVsTime(const ExperimentSettings& settings) {
  const std::vector<double> budgets_ms =
      settings.quick ? std::vector<double>{5, 10} : std::vector<double>{5, 10, 20, 50};
  // The wall clock decides; the cap only guards against a runaway tree.
  constexpr int kIterationCap = 1000000;
  std::vector<PlannerPoint> points;
  for (const double ms : budgets_ms) {
    for (PlannerPoint point : {RbPomcpowPoint(3, kIterationCap), PomcpowSirpfPoint(kIterationCap),
                               PomcpowRbSampledPoint(kIterationCap)}) {
      point.budget.time_budget_nanos = static_cast<int64_t>(ms * 1e6);
      points.push_back(point);
    }
  }
  return RunGrid(points, settings, "reward_vs_time.csv");
}

absl::Status RunSpeedup(const ExperimentSettings& settings) {
  // Every row of both tables, keyed by planner, as (time per plan, reward).
  std::map<std::string, std::vector<CurvePoint>> curves;
  std::map<std::string, CurvePoint> named;  // "planner@iterations" for the paper's pairs
  for (const std::string file : {"reward_vs_iterations.csv", "reward_vs_time.csv"}) {
    absl::StatusOr<CsvData> data = ReadCsv(OutputPath(settings, file));
    if (!data.ok()) {
      return absl::FailedPreconditionError(absl::StrCat(
          "speedup needs reward_vs_iterations and reward_vs_time first: ", data.status().message()));
    }
    const int planner = data->Column("planner"), ms = data->Column("mean_plan_ms"),
              reward = data->Column("mean_return"), iterations = data->Column("iterations"),
              budget = data->Column("budget_ms");
    if (planner < 0 || ms < 0 || reward < 0 || iterations < 0 || budget < 0) {
      return absl::DataLossError(absl::StrCat(file, ": missing columns"));
    }
    for (const auto& row : data->rows) {
      CurvePoint point;
      double budget_ms = 0.0;
      if (!absl::SimpleAtod(row[ms], &point.ms) || !absl::SimpleAtod(row[reward], &point.reward) ||
          !absl::SimpleAtod(row[budget], &budget_ms)) {
        return absl::DataLossError(absl::StrCat(file, ": bad number"));
      }
      point.source = budget_ms > 0 ? absl::StrCat(row[budget], " ms budget")
                                   : absl::StrCat(row[iterations], " iterations");
      // Only q = 3 is on RB-POMCPOW's time curve: the other levels are a
      // different planner (the paper varies q at a fixed iteration count).
      const std::string& name = row[planner];
      if (name.rfind("rb-pomcpow", 0) == 0 && name != "rb-pomcpow q=3") continue;
      curves[name].push_back(point);
      if (budget_ms <= 0) named[absl::StrCat(name, "@", row[iterations])] = point;
    }
  }
  CsvTable table({"reference", "reference_ms", "reference_return", "other", "other_ms_to_match",
                  "how", "time_ratio_other_over_reference"});
  const auto add = [&](const std::string& reference_key, const std::string& other) {
    const auto it = named.find(reference_key);
    if (it == named.end() || curves.count(other) == 0) return;
    const CurvePoint& ref = it->second;
    const auto [ms, how] = TimeToReach(curves[other], ref.reward);
    table.AddRow({reference_key, Cell(ref.ms), Cell(ref.reward), other, Cell(ms), how,
                  Cell(how == "never" || ref.ms <= 0 ? 0.0 : ms / ref.ms)});
    std::printf("  %s (%.3f ms, return %.2f): %s needs %s\n", reference_key.c_str(), ref.ms,
                ref.reward, other.c_str(),
                how == "never" ? "more than any budget tried"
                               : absl::StrCat(ms, " ms (", how, ")").c_str());
  };
  // The paper's claim: POMCPOW needs about seven times RB-POMCPOW's (q = 3,
  // 50 iterations) planning time to match its reward; and the reverse.
  for (const std::string other : {"pomcpow", "pomcpow-rb-sampled"}) {
    add("rb-pomcpow q=3@50", other);
  }
  const int top = settings.quick ? 200 : 1000;
  for (const std::string reference : {"pomcpow", "pomcpow-rb-sampled"}) {
    add(absl::StrCat(reference, "@", top), "rb-pomcpow q=3");
  }
  const std::string path = OutputPath(settings, "speedup.csv");
  if (absl::Status status = table.Write(path); !status.ok()) return status;
  return CheckCsv(path, 4, {"reference_ms", "reference_return", "other_ms_to_match",
                            "time_ratio_other_over_reference"});
}

}  // namespace rbplan::sim::experiments
