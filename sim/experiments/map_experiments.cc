#include "sim/experiments/map_experiments.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/models/localization/localization_scenario.h"
#include "core/planners/planner.h"
#include "world/maps/map_family.h"
#include "world/world.h"

namespace rbplan::sim::experiments {
namespace {

// The wall clock decides in the equal-time rows; the cap only guards
// against a runaway tree.
constexpr int kIterationCap = 1000000;

// Episodes of several points on one map, in an order that puts the points
// of one episode next to each other (so that every point sees the same
// machine load). records[p][e] is point p's episode e.
absl::StatusOr<std::vector<std::vector<EpisodeRecord>>> PlayPaired(
    const std::vector<PlannerPoint>& points, const NamedMap& map,
    const ExperimentSettings& settings, const std::shared_ptr<QuadratureRuleCache>& rules) {
  const int n = static_cast<int>(points.size());
  std::vector<std::vector<EpisodeRecord>> records(
      points.size(), std::vector<EpisodeRecord>(static_cast<size_t>(settings.episodes)));
  const absl::Status status = ParallelFor(settings.episodes * n, settings.threads, [&](int job) {
    const int p = job % n;
    const int e = job / n;
    PlannerPoint point = points[static_cast<size_t>(p)];
    point.agent.scenario = MakeLocalizationScenario(map.scenario);
    absl::StatusOr<EpisodeRecord> record = PlayEpisode(point, WorldSeed(settings, e), rules);
    if (!record.ok()) {
      return absl::Status(record.status().code(),
                          absl::StrCat(map.name, ", ", point.label, ", episode ", e, ": ",
                                       record.status().message()));
    }
    records[static_cast<size_t>(p)][static_cast<size_t>(e)] = *record;
    return absl::OkStatus();
  });
  if (!status.ok()) return status;
  return records;
}

PlannerPoint WithBudget(PlannerPoint point, int iterations, double budget_ms) {
  point.budget.max_iterations = iterations;
  point.budget.time_budget_nanos = static_cast<int64_t>(budget_ms * 1e6);
  point.agent.planner.max_iterations = std::min(iterations, PlannerOptions::kMaxIterations);
  return point;
}

const std::vector<std::string> kComparisonHeader = {
    "map",          "tuning_map",      "budget_ms",         "iterations", "planner",
    "episodes",     "mean_return",     "se_return",         "goal_rate",  "obstacle_rate",
    "mean_plan_ms", "mean_iterations", "diff_vs_reference", "se_diff",    "reference"};
const std::vector<std::string> kComparisonNumeric = {
    "budget_ms",       "iterations",        "episodes",      "mean_return",
    "se_return",       "goal_rate",         "obstacle_rate", "mean_plan_ms",
    "mean_iterations", "diff_vs_reference", "se_diff"};

// Plays `points` on every map and writes one row per (map, point), with the
// paired difference to points[0].
absl::Status CompareOnMaps(const std::vector<PlannerPoint>& points,
                           const std::vector<NamedMap>& maps, const ExperimentSettings& settings,
                           CsvTable* table) {
  auto rules = std::make_shared<QuadratureRuleCache>();
  for (const NamedMap& map : maps) {
    absl::StatusOr<std::vector<std::vector<EpisodeRecord>>> records =
        PlayPaired(points, map, settings, rules);
    if (!records.ok()) return records.status();
    for (size_t p = 0; p < points.size(); ++p) {
      const PointSummary s = SummarizeEpisodes((*records)[p]);
      const auto [diff, se] = PairedReturnDifference((*records)[p], (*records)[0]);
      const PlannerPoint& point = points[p];
      const double budget_ms = static_cast<double>(point.budget.time_budget_nanos) * 1e-6;
      table->AddRow({map.name, map.tuning ? "1" : "0", Cell(budget_ms),
                     Cell(point.budget.max_iterations), point.label, Cell(s.episodes),
                     Cell(s.mean_return), Cell(s.se_return), Cell(s.goal_rate),
                     Cell(s.obstacle_rate), Cell(s.mean_plan_ms), Cell(s.mean_iterations),
                     Cell(diff), Cell(se), points[0].label});
      std::printf(
          "  %-16s %-26s return %7.2f ± %4.2f  vs %s %+6.2f ± %4.2f  goal %.2f  "
          "collision %.2f  %.3f ms/plan  %.0f it/plan\n",
          map.name.c_str(), point.label.c_str(), s.mean_return, s.se_return,
          points[0].label.c_str(), diff, se, s.goal_rate, s.obstacle_rate, s.mean_plan_ms,
          s.mean_iterations);
    }
    std::fflush(stdout);
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<NamedMap>> ExperimentMaps(const ExperimentSettings& settings) {
  // --quick: the canonical map and one more, to exercise the code in CI.
  return SelectMaps(settings.quick ? "canonical,two-obstacles" : "all");
}

}  // namespace

PlannerPoint DefaultRbPomcpowPoint() {
  PlannerPoint point;
  point.label = "rb-pomcpow";
  point.filter_label = "rbpf-100";
  point.agent.filter = FilterKind::kRbpf;
  point.agent.rbpf.num_particles = 100;
  point.agent.planner.algorithm = PlannerAlgorithm::kRbPomcpow;
  return point;
}

PlannerPoint DefaultPomcpowPoint() {
  PlannerPoint point;
  point.label = "pomcpow";
  point.filter_label = "sirpf-1000";
  point.agent.filter = FilterKind::kSirpf;
  point.agent.sirpf.num_particles = 1000;
  point.agent.planner.algorithm = PlannerAlgorithm::kPomcpow;
  return point;
}

namespace {

// Issue 25: the equal-time run's world seeds are --seed + 1000 + i (1001,
// 1002, ... at the default --seed=1), disjoint from the tuning runs' 1-60
// (docs/PLANNER_TUNING.md), so that no reported cell scores a world the
// defaults were chosen on.
constexpr uint64_t kReportingSeedOffset = 1000;
// The calibration worlds of the matched SIR filter: no reporting or tuning
// run reaches them.
constexpr uint64_t kCalibrationSeedBase = 1000000;
constexpr int kCalibrationEpisodes = 4;

// The mean belief-update time (ms) of `point` over the calibration worlds of
// `map`, planning at 50 iterations (the update's cost depends on the path,
// not on the budget).
absl::StatusOr<double> CalibratedUpdateMs(PlannerPoint point, const NamedMap& map,
                                          const std::shared_ptr<QuadratureRuleCache>& rules) {
  point = WithBudget(point, 50, 0);
  point.agent.scenario = MakeLocalizationScenario(map.scenario);
  std::vector<EpisodeRecord> records;
  for (int e = 0; e < kCalibrationEpisodes; ++e) {
    absl::StatusOr<EpisodeRecord> record =
        PlayEpisode(point, kCalibrationSeedBase + static_cast<uint64_t>(e), rules);
    if (!record.ok()) return record.status();
    records.push_back(*record);
  }
  return SummarizeEpisodes(records).mean_update_ms;
}

// The equal-time arms (issue 25, item 3), the reference first: RB-POMCPOW
// on RBPF-100; POMCPOW on RBPF-100 samples (the same belief, the planner
// alone differs); POMCPOW on SIRPF-1000 (the planner and the filter differ);
// POMCPOW on a SIR filter sized to the RBPF's update time, `matched_sir`
// particles (the filters cost the same, the belief update's time is equal).
std::vector<PlannerPoint> EqualTimeArms(int matched_sir) {
  PlannerPoint rb_sampled = DefaultRbPomcpowPoint();
  rb_sampled.label = "pomcpow-rb-sampled";
  rb_sampled.agent.planner.algorithm = PlannerAlgorithm::kPomcpowRbSampled;
  PlannerPoint matched = DefaultPomcpowPoint();
  matched.label = absl::StrCat("pomcpow sirpf-", matched_sir);
  matched.filter_label = absl::StrCat("sirpf-", matched_sir);
  matched.agent.sirpf.num_particles = matched_sir;
  PlannerPoint sir = DefaultPomcpowPoint();
  sir.label = "pomcpow sirpf-1000";
  return {DefaultRbPomcpowPoint(), rb_sampled, sir, matched};
}

}  // namespace

absl::Status RunEqualTimeOnMaps(const ExperimentSettings& settings) {
  absl::StatusOr<std::vector<NamedMap>> maps = ExperimentMaps(settings);
  if (!maps.ok()) return maps.status();
  auto rules = std::make_shared<QuadratureRuleCache>();
  // The matched SIR count: SIR's update is linear in its particles, so a
  // 1,000-particle measurement is scaled to the RBPF-100's time.
  absl::StatusOr<double> rb_ms = CalibratedUpdateMs(DefaultRbPomcpowPoint(), maps->front(), rules);
  if (!rb_ms.ok()) return rb_ms.status();
  absl::StatusOr<double> sir_ms = CalibratedUpdateMs(DefaultPomcpowPoint(), maps->front(), rules);
  if (!sir_ms.ok()) return sir_ms.status();
  const int matched_sir = std::clamp(
      static_cast<int>(std::lround(1000.0 * *rb_ms / std::max(*sir_ms, 1e-9))), 20, 20000);
  std::printf("  calibration (%s): rbpf-100 update %.4f ms, sirpf-1000 %.4f ms -> sirpf-%d\n",
              maps->front().name.c_str(), *rb_ms, *sir_ms, matched_sir);
  // Below the plateau (0.05-0.5 ms: tens of iterations) up to 20 ms.
  const std::vector<double> budgets =
      settings.quick ? std::vector<double>{0.1, 1}
                     : std::vector<double>{0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 20};
  const std::vector<PlannerPoint> arms = EqualTimeArms(matched_sir);
  const uint64_t seed = settings.base_seed + kReportingSeedOffset;
  CsvTable table({"map", "tuning_map", "budget_ms", "planner", "filter", "episodes", "first_seed",
                  "mean_return", "se_return", "goal_rate", "obstacle_rate", "mean_plan_ms",
                  "mean_update_ms", "mean_step_ms", "mean_iterations", "diff_vs_reference",
                  "se_diff", "reference"});
  // Pooled over the held-out maps: for each seed, the mean over the maps of
  // the paired difference; the standard error over the seeds (the maps'
  // episodes of one seed share their noise streams, so the seed, not the
  // (map, seed) pair, is the independent unit).
  CsvTable pooled({"maps", "budget_ms", "planner", "reference", "seeds", "rb_minus_arm",
                   "se_rb_minus_arm", "arm_step_ms", "reference_step_ms", "arm_goal_rate",
                   "reference_goal_rate"});
  for (const double ms : budgets) {
    std::printf(" budget %g ms\n", ms);
    std::vector<PlannerPoint> points;
    for (const PlannerPoint& arm : arms) points.push_back(WithBudget(arm, kIterationCap, ms));
    absl::StatusOr<MapPointRecords> records =
        PlayOnMaps(points, *maps, settings.episodes, seed, settings.threads, rules);
    if (!records.ok()) return records.status();
    for (size_t m = 0; m < maps->size(); ++m) {
      const NamedMap& map = (*maps)[m];
      for (size_t p = 0; p < points.size(); ++p) {
        const std::vector<EpisodeRecord>& r = (*records)[m][p];
        const PointSummary s = SummarizeEpisodes(r);
        const auto [diff, se] = PairedReturnDifference(r, (*records)[m][0]);
        table.AddRow({map.name, map.tuning ? "1" : "0", Cell(ms), points[p].label,
                      points[p].filter_label, Cell(s.episodes), Cell(static_cast<int64_t>(seed)),
                      Cell(s.mean_return), Cell(s.se_return), Cell(s.goal_rate),
                      Cell(s.obstacle_rate), Cell(s.mean_plan_ms), Cell(s.mean_update_ms),
                      Cell(s.mean_plan_ms + s.mean_update_ms), Cell(s.mean_iterations), Cell(diff),
                      Cell(se), points[0].label});
        std::printf(
            "  %-16s %-26s return %7.2f ± %4.2f  vs %s %+6.2f ± %4.2f  goal %.2f  "
            "%.3f + %.3f ms/step  %.0f it/plan\n",
            map.name.c_str(), points[p].label.c_str(), s.mean_return, s.se_return,
            points[0].label.c_str(), diff, se, s.goal_rate, s.mean_plan_ms, s.mean_update_ms,
            s.mean_iterations);
      }
    }
    for (const bool tuning : {false, true}) {
      std::vector<size_t> chosen;
      for (size_t m = 0; m < maps->size(); ++m) {
        if ((*maps)[m].tuning == tuning) chosen.push_back(m);
      }
      if (chosen.empty()) continue;
      for (size_t p = 1; p < points.size(); ++p) {
        std::vector<double> by_seed(static_cast<size_t>(settings.episodes), 0.0);
        std::vector<EpisodeRecord> arm_records, reference_records;
        for (const size_t m : chosen) {
          for (int e = 0; e < settings.episodes; ++e) {
            const auto i = static_cast<size_t>(e);
            by_seed[i] +=
                ((*records)[m][0][i].discounted_return - (*records)[m][p][i].discounted_return) /
                static_cast<double>(chosen.size());
          }
          arm_records.insert(arm_records.end(), (*records)[m][p].begin(), (*records)[m][p].end());
          reference_records.insert(reference_records.end(), (*records)[m][0].begin(),
                                   (*records)[m][0].end());
        }
        const PointSummary a = SummarizeEpisodes(arm_records);
        const PointSummary r = SummarizeEpisodes(reference_records);
        pooled.AddRow({tuning ? "tuning" : "held-out", Cell(ms), points[p].label, points[0].label,
                       Cell(settings.episodes), Cell(Mean(by_seed)), Cell(StandardError(by_seed)),
                       Cell(a.mean_plan_ms + a.mean_update_ms),
                       Cell(r.mean_plan_ms + r.mean_update_ms), Cell(a.goal_rate),
                       Cell(r.goal_rate)});
        std::printf(
            "  %-9s maps: %s minus %s %+6.2f ± %4.2f (seed-clustered; step %.3f vs "
            "%.3f ms)\n",
            tuning ? "tuning" : "held-out", points[0].label.c_str(), points[p].label.c_str(),
            Mean(by_seed), StandardError(by_seed), r.mean_plan_ms + r.mean_update_ms,
            a.mean_plan_ms + a.mean_update_ms);
      }
    }
    std::fflush(stdout);
  }
  const std::string path = OutputPath(settings, "equal_time_maps.csv");
  if (absl::Status s = table.Write(path); !s.ok()) return s;
  if (absl::Status s = CheckCsv(path, static_cast<int>(budgets.size() * maps->size() * arms.size()),
                                {"budget_ms", "episodes", "mean_return", "se_return", "goal_rate",
                                 "obstacle_rate", "mean_plan_ms", "mean_update_ms", "mean_step_ms",
                                 "mean_iterations", "diff_vs_reference", "se_diff"});
      !s.ok()) {
    return s;
  }
  const std::string pooled_path = OutputPath(settings, "equal_time_pooled.csv");
  if (absl::Status s = pooled.Write(pooled_path); !s.ok()) return s;
  // Rows: every budget, each arm but the reference, for each kind of map
  // present (--quick's two maps are one of each).
  return CheckCsv(pooled_path, -static_cast<int>(budgets.size() * (arms.size() - 1)),
                  {"budget_ms", "seeds", "rb_minus_arm", "se_rb_minus_arm", "arm_step_ms",
                   "reference_step_ms", "arm_goal_rate", "reference_goal_rate"});
}

absl::Status RunPresetsOnMaps(const ExperimentSettings& settings) {
  absl::StatusOr<std::vector<NamedMap>> maps = ExperimentMaps(settings);
  if (!maps.ok()) return maps.status();
  constexpr int kIterations = 50;
  PlannerPoint paper = DefaultRbPomcpowPoint();
  paper.label = "rb-pomcpow paper preset";
  absl::StatusOr<PlannerOptions> preset = PlannerPreset("paper");
  if (!preset.ok()) return preset.status();
  paper.agent.planner = *preset;
  const std::vector<PlannerPoint> points = {WithBudget(paper, kIterations, 0),
                                            WithBudget(DefaultRbPomcpowPoint(), kIterations, 0),
                                            WithBudget(DefaultPomcpowPoint(), kIterations, 0)};
  CsvTable table(kComparisonHeader);
  if (absl::Status s = CompareOnMaps(points, *maps, settings, &table); !s.ok()) return s;
  const std::string path = OutputPath(settings, "presets_maps.csv");
  if (absl::Status s = table.Write(path); !s.ok()) return s;
  return CheckCsv(path, static_cast<int>(maps->size() * points.size()), kComparisonNumeric);
}

absl::Status RunSpeedupAtEqualReward(const ExperimentSettings& settings) {
  absl::StatusOr<std::vector<NamedMap>> maps = SelectMaps("canonical");
  if (!maps.ok()) return maps.status();
  const std::vector<int> rb_iterations =
      settings.quick ? std::vector<int>{10, 50} : std::vector<int>{2, 5, 10, 20, 50, 100, 200, 500};
  const std::vector<int> pomcpow_iterations =
      settings.quick ? std::vector<int>{50, 200}
                     : std::vector<int>{2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000};
  std::vector<PlannerPoint> points;
  for (const int n : rb_iterations) {
    PlannerPoint p = WithBudget(DefaultRbPomcpowPoint(), n, 0);
    p.label = absl::StrCat("rb-pomcpow@", n);
    points.push_back(p);
  }
  for (const int n : pomcpow_iterations) {
    PlannerPoint p = WithBudget(DefaultPomcpowPoint(), n, 0);
    p.label = absl::StrCat("pomcpow@", n);
    points.push_back(p);
  }
  auto rules = std::make_shared<QuadratureRuleCache>();
  absl::StatusOr<std::vector<std::vector<EpisodeRecord>>> records =
      PlayPaired(points, maps->front(), settings, rules);
  if (!records.ok()) return records.status();
  CsvTable curve_table({"planner", "iterations", "episodes", "mean_return", "se_return",
                        "goal_rate", "obstacle_rate", "mean_plan_ms"});
  std::vector<CurvePoint> pomcpow_curve;
  std::vector<std::pair<std::string, CurvePoint>> rb_points;
  for (size_t p = 0; p < points.size(); ++p) {
    const PointSummary s = SummarizeEpisodes((*records)[p]);
    const bool rb = p < rb_iterations.size();
    curve_table.AddRow({rb ? "rb-pomcpow" : "pomcpow", Cell(points[p].budget.max_iterations),
                        Cell(s.episodes), Cell(s.mean_return), Cell(s.se_return), Cell(s.goal_rate),
                        Cell(s.obstacle_rate), Cell(s.mean_plan_ms)});
    std::printf("  %-18s return %7.2f ± %4.2f  %.3f ms/plan\n", points[p].label.c_str(),
                s.mean_return, s.se_return, s.mean_plan_ms);
    const CurvePoint point{s.mean_plan_ms, s.mean_return, points[p].label};
    if (rb) {
      rb_points.emplace_back(points[p].label, point);
    } else {
      pomcpow_curve.push_back(point);
    }
  }
  const std::string curve_path = OutputPath(settings, "speedup_curves.csv");
  if (absl::Status s = curve_table.Write(curve_path); !s.ok()) return s;
  CsvTable table(
      {"reference", "reference_ms", "reference_return", "pomcpow_ms_to_match", "how", "speedup"});
  for (const auto& [label, ref] : rb_points) {
    const auto [ms, how] = TimeToReach(pomcpow_curve, ref.reward);
    const double speedup = how == "never" || ref.ms <= 0 ? 0.0 : ms / ref.ms;
    table.AddRow({label, Cell(ref.ms), Cell(ref.reward), Cell(ms), how, Cell(speedup)});
    std::printf("  %s (%.3f ms, return %.2f): POMCPOW needs %s\n", label.c_str(), ref.ms,
                ref.reward,
                how == "never" ? "more than any iteration count tried"
                               : absl::StrCat(ms, " ms (", how, "): ", speedup, "x").c_str());
  }
  const std::string path = OutputPath(settings, "speedup_equal_reward.csv");
  if (absl::Status s = table.Write(path); !s.ok()) return s;
  if (absl::Status s = CheckCsv(curve_path, static_cast<int>(points.size()),
                                {"iterations", "mean_return", "se_return", "mean_plan_ms"});
      !s.ok()) {
    return s;
  }
  return CheckCsv(path, static_cast<int>(rb_points.size()),
                  {"reference_ms", "reference_return", "pomcpow_ms_to_match", "speedup"});
}

namespace {

// The returns of each first action from the canonical start: the action
// forced, then `continuation` closed loop, in the worlds of starts
// [first, first + count) (world seed --seed + 100000 + start; the same
// worlds for every action, so that differences between actions are
// paired). returns[a][i].
absl::StatusOr<std::vector<std::vector<double>>> ForcedActionReturns(
    const PlannerPoint& continuation, int first, int count, const ExperimentSettings& settings,
    const std::shared_ptr<QuadratureRuleCache>& rules) {
  const int actions = static_cast<int>(LocalizationOptions::DefaultActions().size());
  std::vector<std::vector<double>> returns(static_cast<size_t>(actions),
                                           std::vector<double>(static_cast<size_t>(count)));
  const absl::Status status = ParallelFor(actions * count, settings.threads, [&](int job) {
    const int a = job % actions;
    const int e = job / actions;
    const uint64_t world_seed =
        settings.base_seed + 100000 + static_cast<uint64_t>(first) + static_cast<uint64_t>(e);
    AgentConfig config = continuation.agent;
    config.seed = AgentSeed(world_seed);
    absl::StatusOr<std::unique_ptr<PlanningAgent>> agent = PlanningAgent::Create(config, rules);
    if (!agent.ok()) return agent.status();
    absl::StatusOr<std::unique_ptr<TrueWorld>> made =
        WorldFactories::BuiltIn().Create(*config.scenario, world_seed);
    if (!made.ok()) return made.status();
    TrueWorld* world = made->get();
    int action = a;  // forced first action
    while (!world->done()) {
      absl::StatusOr<WorldStep> step = world->Step(action);
      if (!step.ok()) return step.status();
      if (world->done()) break;
      absl::StatusOr<FilterStepReport> report = (*agent)->UpdateBelief(action, step->observation);
      if (!report.ok()) return report.status();
      absl::StatusOr<PlanResult> plan = (*agent)->Plan(continuation.budget);
      if (!plan.ok()) return plan.status();
      action = plan->best_action;
    }
    returns[static_cast<size_t>(a)][static_cast<size_t>(e)] = world->discounted_return();
    return absl::OkStatus();
  });
  if (!status.ok()) return status;
  return returns;
}

// The true value of each first action under one continuation, and whether
// it identifies the best action: the best's lead over the second exceeds
// twice the paired standard error of that lead.
struct TrueValues {
  std::string continuation;
  int starts = 0;
  std::vector<double> value;
  std::vector<double> se;
  int best = 0;
  int second = 0;
  double lead = 0.0;     // value[best] - value[second]
  double lead_se = 0.0;  // paired over the starts
  // The best action is identified when its lead is two paired standard
  // errors (a one-sided chance of about 2 % that the second is the better):
  // at one s.e. (16 %) regret against the truth would be half noise.
  bool identified() const { return lead > 2.0 * lead_se; }
};

TrueValues SummarizeTruth(const std::string& name,
                          const std::vector<std::vector<double>>& returns) {
  TrueValues truth;
  truth.continuation = name;
  truth.starts = returns.empty() ? 0 : static_cast<int>(returns[0].size());
  for (const std::vector<double>& r : returns) {
    truth.value.push_back(Mean(r));
    truth.se.push_back(StandardError(r));
  }
  std::vector<int> order(truth.value.size());
  for (size_t a = 0; a < order.size(); ++a) order[a] = static_cast<int>(a);
  std::sort(order.begin(), order.end(), [&](int x, int y) {
    return truth.value[static_cast<size_t>(x)] > truth.value[static_cast<size_t>(y)];
  });
  truth.best = order[0];
  truth.second = order.size() > 1 ? order[1] : order[0];
  std::vector<double> lead;
  for (size_t i = 0; i < returns[0].size(); ++i) {
    lead.push_back(returns[static_cast<size_t>(truth.best)][i] -
                   returns[static_cast<size_t>(truth.second)][i]);
  }
  truth.lead = Mean(lead);
  truth.lead_se = StandardError(lead);
  return truth;
}

// Ground truth under `continuation`: `starts` starts, doubled (common
// worlds: the first starts are kept) until the best action is identified or
// `max_starts` is reached.
absl::StatusOr<TrueValues> GroundTruth(const std::string& name, const PlannerPoint& continuation,
                                       int starts, int max_starts,
                                       const ExperimentSettings& settings,
                                       const std::shared_ptr<QuadratureRuleCache>& rules) {
  std::vector<std::vector<double>> returns;
  int have = 0;
  for (int want = starts;; want = std::min(2 * want, max_starts)) {
    absl::StatusOr<std::vector<std::vector<double>>> more =
        ForcedActionReturns(continuation, have, want - have, settings, rules);
    if (!more.ok()) return more.status();
    if (returns.empty()) returns.resize(more->size());
    for (size_t a = 0; a < more->size(); ++a) {
      returns[a].insert(returns[a].end(), (*more)[a].begin(), (*more)[a].end());
    }
    have = want;
    const TrueValues truth = SummarizeTruth(name, returns);
    std::printf("  truth under %s, %d starts: best %s leads by %.3f ± %.3f%s\n", name.c_str(), have,
                LocalizationOptions::DefaultActions()[static_cast<size_t>(truth.best)].name.c_str(),
                truth.lead, truth.lead_se, truth.identified() ? "" : " (not identified)");
    std::fflush(stdout);
    if (truth.identified() || have >= max_starts) return truth;
  }
}

double Correlation(const std::vector<double>& x, const std::vector<double>& y) {
  const double mx = Mean(x), my = Mean(y);
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0.0;
}

}  // namespace

absl::Status RunRootQuality(const ExperimentSettings& settings) {
  const int starts = settings.quick ? 4 : 200;
  const int max_starts = settings.quick ? 4 : 3200;
  const int plan_seeds = settings.quick ? 4 : 40;
  constexpr int kIterations = 50;
  auto rules = std::make_shared<QuadratureRuleCache>();
  // Issue 25, item 6: the truth under each of the two planners under test,
  // at long budgets of about equal time (an RB-POMCPOW iteration costs
  // 2.7 POMCPOW iterations at the defaults, docs/PERFORMANCE.md), so that
  // neither planner's own biases define what is true.
  std::vector<TrueValues> truths;
  for (const auto& [name, point] : std::vector<std::pair<std::string, PlannerPoint>>{
           {"rb-pomcpow@500", WithBudget(DefaultRbPomcpowPoint(), 500, 0)},
           {"pomcpow@1500", WithBudget(DefaultPomcpowPoint(), 1500, 0)}}) {
    absl::StatusOr<TrueValues> truth =
        GroundTruth(name, point, starts, max_starts, settings, rules);
    if (!truth.ok()) return truth.status();
    truths.push_back(*std::move(truth));
  }
  const int actions = static_cast<int>(truths[0].value.size());
  for (int a = 0; a < actions; ++a) {
    const auto i = static_cast<size_t>(a);
    std::printf("  true Q(%s) = %.2f ± %.2f under %s, %.2f ± %.2f under %s\n",
                LocalizationOptions::DefaultActions()[i].name.c_str(), truths[0].value[i],
                truths[0].se[i], truths[0].continuation.c_str(), truths[1].value[i],
                truths[1].se[i], truths[1].continuation.c_str());
  }

  std::vector<PlannerPoint> points;
  const auto rb_with = [&](const std::string& label, QuadratureSpec rule) {
    PlannerPoint p = WithBudget(DefaultRbPomcpowPoint(), kIterations, 0);
    p.label = label;
    p.agent.planner.simulate_quadrature = rule;
    points.push_back(p);
  };
  for (int q = 1; q <= (settings.quick ? 2 : 5); ++q) {
    rb_with(absl::StrCat("rb-pomcpow smolyak:", q), {QuadratureKind::kSmolyak, q});
  }
  for (int n = 2; n <= (settings.quick ? 2 : 4); ++n) {
    rb_with(absl::StrCat("rb-pomcpow gh:", n), {QuadratureKind::kGaussHermite, n});
  }
  {
    PlannerPoint paper = DefaultRbPomcpowPoint();
    paper.label = "rb-pomcpow paper preset";
    absl::StatusOr<PlannerOptions> preset = PlannerPreset("paper");
    if (!preset.ok()) return preset.status();
    paper.agent.planner = *preset;
    points.push_back(WithBudget(paper, kIterations, 0));
  }
  points.push_back(WithBudget(DefaultPomcpowPoint(), kIterations, 0));

  CsvTable per_action({"planner", "action", "truth", "true_q", "true_q_se", "mean_q", "spread_q",
                       "visited_share", "bias"});
  CsvTable summary({"planner", "truth", "truth_starts", "truth_identified", "truth_lead",
                    "truth_lead_se", "mean_bias", "mean_abs_bias", "mean_spread", "correlation",
                    "regret", "regret_se", "best_action_share"});
  for (const PlannerPoint& point : points) {
    // Plans from the prior belief: one belief (the filter seeded once),
    // restored under a different agent seed for each plan, so that only the
    // search seed differs between the plans.
    AgentConfig belief_config = point.agent;
    belief_config.seed = AgentSeed(settings.base_seed + 500000);
    absl::StatusOr<std::unique_ptr<PlanningAgent>> believer =
        PlanningAgent::Create(belief_config, rules);
    if (!believer.ok()) return believer.status();
    const FilterSnapshot prior = (*believer)->Snapshot();
    std::vector<PlanResult> plans(static_cast<size_t>(plan_seeds));
    const absl::Status status = ParallelFor(plan_seeds, settings.threads, [&](int s) {
      AgentConfig config = point.agent;
      config.seed = AgentSeed(settings.base_seed + 500001 + static_cast<uint64_t>(s));
      absl::StatusOr<std::unique_ptr<PlanningAgent>> agent =
          PlanningAgent::Restore(config, rules, prior);
      if (!agent.ok()) return agent.status();
      absl::StatusOr<PlanResult> plan = (*agent)->Plan(point.budget);
      if (!plan.ok()) return plan.status();
      plans[static_cast<size_t>(s)] = *std::move(plan);
      return absl::OkStatus();
    });
    if (!status.ok()) return status;
    std::vector<std::vector<double>> q(static_cast<size_t>(actions));
    std::vector<int> chosen;
    for (const PlanResult& plan : plans) {
      chosen.push_back(plan.best_action);
      for (const ActionStatistics& stats : plan.actions) {
        if (stats.visits > 0) q[static_cast<size_t>(stats.action)].push_back(stats.q);
      }
    }
    for (const TrueValues& truth : truths) {
      std::vector<double> mean_q, true_q, biases;
      double spread_sum = 0.0;
      int with_spread = 0;
      for (int a = 0; a < actions; ++a) {
        const std::vector<double>& values = q[static_cast<size_t>(a)];
        const double tq = truth.value[static_cast<size_t>(a)];
        const double mq = values.empty() ? 0.0 : Mean(values);
        const double spread = values.size() > 1 ? StandardError(values) *
                                                      std::sqrt(static_cast<double>(values.size()))
                                                : 0.0;
        if (!values.empty()) {
          mean_q.push_back(mq);
          true_q.push_back(tq);
          biases.push_back(mq - tq);
        }
        if (values.size() > 1) {
          spread_sum += spread;
          ++with_spread;
        }
        per_action.AddRow(
            {point.label, LocalizationOptions::DefaultActions()[static_cast<size_t>(a)].name,
             truth.continuation, Cell(tq), Cell(truth.se[static_cast<size_t>(a)]), Cell(mq),
             Cell(spread), Cell(static_cast<double>(values.size()) / plan_seeds),
             Cell(values.empty() ? 0.0 : mq - tq)});
      }
      // Regret over the plan seeds (its s.e. is the plans' spread; the
      // truth's own uncertainty is truth_lead_se).
      std::vector<double> regrets;
      double best_share = 0.0;
      for (const int c : chosen) {
        regrets.push_back(truth.value[static_cast<size_t>(truth.best)] -
                          truth.value[static_cast<size_t>(c)]);
        best_share += c == truth.best;
      }
      best_share /= plan_seeds;
      double abs_bias = 0.0;
      for (const double b : biases) abs_bias += std::abs(b);
      abs_bias /= static_cast<double>(std::max<size_t>(1, biases.size()));
      const double correlation = Correlation(mean_q, true_q);
      const double mean_spread = with_spread > 0 ? spread_sum / with_spread : 0.0;
      summary.AddRow({point.label, truth.continuation, Cell(truth.starts),
                      truth.identified() ? "1" : "0", Cell(truth.lead), Cell(truth.lead_se),
                      Cell(Mean(biases)), Cell(abs_bias), Cell(mean_spread), Cell(correlation),
                      Cell(Mean(regrets)), Cell(StandardError(regrets)), Cell(best_share)});
      std::printf(
          "  %-26s vs %-15s bias %+7.2f  |bias| %6.2f  spread %5.2f  corr %+5.2f  "
          "regret %5.2f ± %4.2f  best %.2f\n",
          point.label.c_str(), truth.continuation.c_str(), Mean(biases), abs_bias, mean_spread,
          correlation, Mean(regrets), StandardError(regrets), best_share);
    }
    std::fflush(stdout);
  }
  const std::string per_action_path = OutputPath(settings, "root_q_actions.csv");
  const std::string summary_path = OutputPath(settings, "root_q_summary.csv");
  if (absl::Status s = per_action.Write(per_action_path); !s.ok()) return s;
  if (absl::Status s = summary.Write(summary_path); !s.ok()) return s;
  const int rows = static_cast<int>(points.size() * truths.size());
  if (absl::Status s = CheckCsv(per_action_path, rows * actions,
                                {"true_q", "true_q_se", "mean_q", "spread_q", "visited_share"});
      !s.ok()) {
    return s;
  }
  return CheckCsv(summary_path, rows,
                  {"truth_starts", "truth_lead", "truth_lead_se", "mean_bias", "mean_abs_bias",
                   "mean_spread", "regret", "regret_se", "best_action_share"});
}

}  // namespace rbplan::sim::experiments
