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
#include "core/planners/planner.h"
#include "world/maps/map_family.h"
#include "core/models/localization/localization_scenario.h"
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
      return absl::Status(record.status().code(), absl::StrCat(map.name, ", ", point.label,
                                                               ", episode ", e, ": ",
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
    "map", "tuning_map", "budget_ms", "iterations", "planner", "episodes", "mean_return",
    "se_return", "goal_rate", "obstacle_rate", "mean_plan_ms", "mean_iterations",
    "diff_vs_reference", "se_diff", "reference"};
const std::vector<std::string> kComparisonNumeric = {
    "budget_ms", "iterations", "episodes", "mean_return", "se_return", "goal_rate",
    "obstacle_rate", "mean_plan_ms", "mean_iterations", "diff_vs_reference", "se_diff"};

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
      std::printf("  %-16s %-26s return %7.2f ± %4.2f  vs %s %+6.2f ± %4.2f  goal %.2f  "
                  "collision %.2f  %.3f ms/plan  %.0f it/plan\n",
                  map.name.c_str(), point.label.c_str(), s.mean_return, s.se_return,
                  points[0].label.c_str(), diff, se, s.goal_rate, s.obstacle_rate,
                  s.mean_plan_ms, s.mean_iterations);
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

absl::Status RunEqualTimeOnMaps(const ExperimentSettings& settings) {
  absl::StatusOr<std::vector<NamedMap>> maps = ExperimentMaps(settings);
  if (!maps.ok()) return maps.status();
  const std::vector<double> budgets =
      settings.quick ? std::vector<double>{1, 5} : std::vector<double>{1, 2, 5, 10, 20};
  CsvTable table(kComparisonHeader);
  for (const double ms : budgets) {
    std::printf(" budget %.0f ms\n", ms);
    const std::vector<PlannerPoint> points = {
        WithBudget(DefaultPomcpowPoint(), kIterationCap, ms),
        WithBudget(DefaultRbPomcpowPoint(), kIterationCap, ms)};
    if (absl::Status s = CompareOnMaps(points, *maps, settings, &table); !s.ok()) return s;
  }
  const std::string path = OutputPath(settings, "equal_time_maps.csv");
  if (absl::Status s = table.Write(path); !s.ok()) return s;
  return CheckCsv(path, static_cast<int>(budgets.size() * maps->size() * 2), kComparisonNumeric);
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
      settings.quick ? std::vector<int>{10, 50} : std::vector<int>{5, 10, 20, 50, 100, 200, 500};
  const std::vector<int> pomcpow_iterations =
      settings.quick ? std::vector<int>{50, 200}
                     : std::vector<int>{10, 20, 50, 100, 200, 500, 1000, 2000, 5000};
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
                        Cell(s.episodes), Cell(s.mean_return), Cell(s.se_return),
                        Cell(s.goal_rate), Cell(s.obstacle_rate), Cell(s.mean_plan_ms)});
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
  CsvTable table({"reference", "reference_ms", "reference_return", "pomcpow_ms_to_match", "how",
                  "speedup"});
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

// The true value of each first action from the canonical start: the action
// forced, then `continuation` closed loop, over `starts` world seeds (the
// same seeds for every action). value[a], se[a].
struct TrueValues {
  std::vector<double> value;
  std::vector<double> se;
};

absl::StatusOr<TrueValues> GroundTruth(const PlannerPoint& continuation, int starts,
                                       const ExperimentSettings& settings,
                                       const std::shared_ptr<QuadratureRuleCache>& rules) {
  const int actions = static_cast<int>(LocalizationOptions::DefaultActions().size());
  std::vector<std::vector<double>> returns(static_cast<size_t>(actions),
                                           std::vector<double>(static_cast<size_t>(starts)));
  const absl::Status status = ParallelFor(actions * starts, settings.threads, [&](int job) {
    const int a = job % actions;
    const int e = job / actions;
    const uint64_t world_seed = settings.base_seed + 100000 + static_cast<uint64_t>(e);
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
  TrueValues truth;
  for (const std::vector<double>& r : returns) {
    truth.value.push_back(Mean(r));
    truth.se.push_back(StandardError(r));
  }
  return truth;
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
  const int plan_seeds = settings.quick ? 4 : 40;
  constexpr int kIterations = 50;
  auto rules = std::make_shared<QuadratureRuleCache>();
  // The continuation: the default RB-POMCPOW with ten times the iterations.
  const PlannerPoint continuation = WithBudget(DefaultRbPomcpowPoint(), 500, 0);
  absl::StatusOr<TrueValues> truth = GroundTruth(continuation, starts, settings, rules);
  if (!truth.ok()) return truth.status();
  const int actions = static_cast<int>(truth->value.size());
  for (int a = 0; a < actions; ++a) {
    std::printf("  true Q(%s) = %.2f ± %.2f\n",
                LocalizationOptions::DefaultActions()[static_cast<size_t>(a)].name.c_str(),
                truth->value[static_cast<size_t>(a)], truth->se[static_cast<size_t>(a)]);
  }
  const int true_best = static_cast<int>(
      std::max_element(truth->value.begin(), truth->value.end()) - truth->value.begin());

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

  CsvTable per_action({"planner", "action", "true_q", "true_q_se", "mean_q", "spread_q",
                       "visited_share", "bias"});
  CsvTable summary({"planner", "mean_bias", "mean_abs_bias", "mean_spread", "correlation",
                    "regret", "best_action_share"});
  for (const PlannerPoint& point : points) {
    // Plans from the prior belief (one belief per planner, the same seed),
    // with different plan seeds: the agent's plan seed follows its seed.
    std::vector<PlanResult> plans(static_cast<size_t>(plan_seeds));
    const absl::Status status = ParallelFor(plan_seeds, settings.threads, [&](int s) {
      AgentConfig config = point.agent;
      config.seed = AgentSeed(settings.base_seed + 500000 + static_cast<uint64_t>(s));
      absl::StatusOr<std::unique_ptr<PlanningAgent>> agent = PlanningAgent::Create(config, rules);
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
    std::vector<double> mean_q, true_q, biases;
    double spread_sum = 0.0;
    int with_spread = 0;
    for (int a = 0; a < actions; ++a) {
      const std::vector<double>& values = q[static_cast<size_t>(a)];
      const double tq = truth->value[static_cast<size_t>(a)];
      const double mq = values.empty() ? 0.0 : Mean(values);
      const double spread =
          values.size() > 1 ? StandardError(values) * std::sqrt(static_cast<double>(values.size()))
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
      per_action.AddRow({point.label,
                         LocalizationOptions::DefaultActions()[static_cast<size_t>(a)].name,
                         Cell(tq), Cell(truth->se[static_cast<size_t>(a)]), Cell(mq),
                         Cell(spread),
                         Cell(static_cast<double>(values.size()) / plan_seeds),
                         Cell(values.empty() ? 0.0 : mq - tq)});
    }
    double regret = 0.0, best_share = 0.0;
    for (const int c : chosen) {
      regret += truth->value[static_cast<size_t>(true_best)] - truth->value[static_cast<size_t>(c)];
      best_share += c == true_best;
    }
    regret /= plan_seeds;
    best_share /= plan_seeds;
    double abs_bias = 0.0;
    for (const double b : biases) abs_bias += std::abs(b);
    abs_bias /= std::max<size_t>(1, biases.size());
    const double correlation = Correlation(mean_q, true_q);
    summary.AddRow({point.label, Cell(Mean(biases)), Cell(abs_bias),
                    Cell(with_spread > 0 ? spread_sum / with_spread : 0.0), Cell(correlation),
                    Cell(regret), Cell(best_share)});
    std::printf("  %-26s bias %+7.2f  |bias| %6.2f  spread %5.2f  corr %+5.2f  regret %5.2f  "
                "best %.2f\n",
                point.label.c_str(), Mean(biases), abs_bias,
                with_spread > 0 ? spread_sum / with_spread : 0.0, correlation, regret, best_share);
    std::fflush(stdout);
  }
  const std::string per_action_path = OutputPath(settings, "root_q_actions.csv");
  const std::string summary_path = OutputPath(settings, "root_q_summary.csv");
  if (absl::Status s = per_action.Write(per_action_path); !s.ok()) return s;
  if (absl::Status s = summary.Write(summary_path); !s.ok()) return s;
  if (absl::Status s = CheckCsv(per_action_path, static_cast<int>(points.size()) * actions,
                                {"true_q", "true_q_se", "mean_q", "spread_q", "visited_share"});
      !s.ok()) {
    return s;
  }
  return CheckCsv(summary_path, static_cast<int>(points.size()),
                  {"mean_bias", "mean_abs_bias", "mean_spread", "regret", "best_action_share"});
}

}  // namespace rbplan::sim::experiments
