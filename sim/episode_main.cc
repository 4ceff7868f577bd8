// rbplan-episode: one episode of the canonical scenario in a single process
// (the RBPF belief and the planner linked in, no server). It is the README's
// first demo until the service lands, and a quick way to try planner settings.
//
//   rbplan-episode --seed=3 --planner=rb-pomcpow --iterations=50 --quadrature=gh:3
#include <cstdio>
#include <memory>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/str_cat.h"
#include "client/viewer/viewer_page.h"
#include "core/agent/planning_agent.h"
#include "core/math/angles.h"
#include "core/util/command_line.h"
#include "core/util/heap_retention.h"
#include "sim/episode_viewer.h"
#include "core/models/localization/localization_scenario.h"
#include "world/models/localization/localization_world.h"

ABSL_FLAG(uint64_t, seed, 1, "Seed of the true world; the agent uses seed + 1000.");
ABSL_FLAG(std::string, filter, "rbpf", "Belief filter: rbpf or sirpf.");
ABSL_FLAG(int, particles, 0, "Particles (0: 100 for the RBPF, 1000 for the SIRPF).");
ABSL_FLAG(std::string, planner, "rb-pomcpow",
          "rb-pomcpow, pomcpow, pomcpow-rb-sampled, rb-pomcp or pomcp.");
ABSL_FLAG(int, iterations, 50, "Tree iterations per plan.");
ABSL_FLAG(double, budget_ms, 0.0, "Wall-clock budget per plan in ms (0: iterations only).");
ABSL_FLAG(std::string, quadrature, "",
          "Rule in Simulate: mean, cubature, mc:<n>, gh:<n>, smolyak:<q> or auto:<n> (empty: the planner's "
          "default).");
ABSL_FLAG(bool, quiet, false, "Print only the summary line.");
ABSL_FLAG(std::string, html, "",
          "Write the episode viewer to this HTML file (self-contained). See docs/VIEWER.md.");
ABSL_FLAG(int, html_particles, 300,
          "Particles drawn per step in the viewer, at most (the heaviest; 0: none).");
ABSL_FLAG(int, tree_depth, -1,
          "With --html: every plan returns its search trees to this depth for the viewer's "
          "tree view (-1: none).");

namespace rbplan::sim {
namespace {

int Run() {
  AgentConfig config;
  absl::StatusOr<FilterKind> filter = ParseFilterKind(absl::GetFlag(FLAGS_filter));
  absl::StatusOr<PlannerAlgorithm> algorithm = ParsePlannerAlgorithm(absl::GetFlag(FLAGS_planner));
  const std::string quadrature_text = absl::GetFlag(FLAGS_quadrature);
  absl::StatusOr<QuadratureSpec> quadrature =
      quadrature_text.empty() ? absl::StatusOr<QuadratureSpec>(PlannerOptions().simulate_quadrature)
                              : ParseQuadratureSpec(quadrature_text);
  for (const absl::Status& status : {filter.status(), algorithm.status(), quadrature.status()}) {
    if (!status.ok()) {
      std::fprintf(stderr, "rbplan-episode: %s\n", std::string(status.message()).c_str());
      return 2;
    }
  }
  config.filter = *filter;
  if (absl::GetFlag(FLAGS_particles) > 0) {
    config.rbpf.num_particles = absl::GetFlag(FLAGS_particles);
    config.sirpf.num_particles = absl::GetFlag(FLAGS_particles);
  }
  config.planner.algorithm = *algorithm;
  config.planner.max_iterations = absl::GetFlag(FLAGS_iterations);
  config.planner.simulate_quadrature = *quadrature;
  config.seed = absl::GetFlag(FLAGS_seed) + 1000;
  const std::string html = absl::GetFlag(FLAGS_html);
  const int html_particles = absl::GetFlag(FLAGS_html_particles);
  const int tree_depth = absl::GetFlag(FLAGS_tree_depth);
  // The same bounds as rbplan-sim's (SimOptions::Validate).
  if (html_particles < 0 || html_particles > 5000) {
    std::fprintf(stderr, "rbplan-episode: html_particles: must be in [0, 5000], got %d\n",
                 html_particles);
    return 2;
  }
  if (tree_depth >= 0 && html.empty()) {
    std::fprintf(stderr, "rbplan-episode: tree_depth: only the --html viewer shows trees; set "
                         "--html\n");
    return 2;
  }

  absl::StatusOr<std::unique_ptr<PlanningAgent>> agent =
      PlanningAgent::Create(config, std::make_shared<QuadratureRuleCache>());
  // rbplan-episode plays the canonical scenario, a localization one.
  const LocalizationOptions& scenario = *LocalizationOptionsOf(config);
  absl::StatusOr<LocalizationWorld> world =
      LocalizationWorld::Create(scenario, absl::GetFlag(FLAGS_seed));
  if (!agent.ok() || !world.ok()) {
    const absl::Status& status = agent.ok() ? world.status() : agent.status();
    std::fprintf(stderr, "rbplan-episode: %s\n", std::string(status.message()).c_str());
    return 2;
  }
  const bool quiet = absl::GetFlag(FLAGS_quiet);
  if (!quiet) {
    std::printf("rbplan-episode: in-process episode (no server): %s belief, %s planner, %d "
                "iterations, %s in Simulate, seed %llu\n",
                FilterKindName(config.filter).c_str(), PlannerAlgorithmName(config.planner.algorithm).c_str(),
                config.planner.max_iterations, config.planner.simulate_quadrature.ToString().c_str(),
                static_cast<unsigned long long>(absl::GetFlag(FLAGS_seed)));
    std::printf("%4s %-14s %8s %8s %8s %8s %8s %6s %8s\n", "step", "action", "true_x", "true_y",
                "mean_x", "mean_y", "reward", "ess", "plan_ms");
  }
  PlannerBudget budget;
  budget.max_iterations = config.planner.max_iterations;
  budget.time_budget_nanos = static_cast<int64_t>(absl::GetFlag(FLAGS_budget_ms) * 1e6);
  double plan_seconds = 0.0;
  // The viewer's frames (docs/VIEWER.md): frame k is the world after k
  // steps, the belief after k updates and the plan made from it.
  viewer::ViewerEpisode episode;
  if (!html.empty()) {
    episode.world_seed = absl::GetFlag(FLAGS_seed);
    episode.session_seed = config.seed;
    episode.session = "in process";
    episode.filter = FilterKindName(config.filter);
    episode.planner = PlannerAlgorithmName(config.planner.algorithm);
    episode.scenario = ViewerScenarioFromOptions(scenario);
    viewer::ViewerFrame start;
    start.true_state = {world->state()(0), world->state()(1), WrapAngle(world->state()(2))};
    start.belief = ViewerBeliefFromAgent(**agent, html_particles);
    episode.frames.push_back(std::move(start));
  }
  while (!world->done()) {
    absl::StatusOr<PlanResult> plan = (*agent)->Plan(budget, html.empty() ? -1 : tree_depth);
    if (!plan.ok()) {
      std::fprintf(stderr, "rbplan-episode: plan: %s\n", std::string(plan.status().message()).c_str());
      return 1;
    }
    plan_seconds += plan->elapsed_nanos * 1e-9;
    absl::StatusOr<WorldStep> step = world->Step(plan->best_action);
    if (!step.ok()) {
      std::fprintf(stderr, "rbplan-episode: world: %s\n", std::string(step.status().message()).c_str());
      return 1;
    }
    absl::StatusOr<FilterStepReport> report =
        (*agent)->UpdateBelief(plan->best_action, step->observation);
    if (!report.ok()) {
      std::fprintf(stderr, "rbplan-episode: update: %s\n", std::string(report.status().message()).c_str());
      return 1;
    }
    if (!html.empty()) {
      episode.frames.back().plan = ViewerPlanFromResult(*plan, **agent, tree_depth);
      viewer::ViewerFrame frame;
      frame.step = world->steps();
      frame.true_state = {world->state()(0), world->state()(1), WrapAngle(world->state()(2))};
      frame.action_taken = (*agent)->action(plan->best_action).name;
      frame.reward = step->reward;
      frame.belief = ViewerBeliefFromAgent(**agent, html_particles);
      episode.frames.push_back(std::move(frame));
    }
    if (!quiet) {
      const BeliefSummary summary = (*agent)->Summary();
      std::printf("%4d %-14s %8.2f %8.2f %8.2f %8.2f %8.2f %6.3f %8.2f\n", world->steps(),
                  (*agent)->action(plan->best_action).name.c_str(), world->state()(0),
                  world->state()(1), summary.mean(0), summary.mean(1), step->reward,
                  report->normalized_ess, plan->elapsed_nanos * 1e-6);
    }
  }
  std::printf("episode: outcome=%s steps=%d return=%.2f discounted_return=%.2f upper_bound=%.2f "
              "mean_plan_ms=%.2f\n",
              world->outcome_name().c_str(), world->steps(),
              world->undiscounted_return(), world->discounted_return(), world->upper_bound(),
              1e3 * plan_seconds / world->steps());
  if (!html.empty()) {
    episode.outcome = world->outcome_name();
    episode.steps = world->steps();
    episode.discounted_return = world->discounted_return();
    episode.undiscounted_return = world->undiscounted_return();
    episode.upper_bound = world->upper_bound();
    episode.label = absl::StrCat("in-process episode (seed ", episode.world_seed, "): ",
                                 episode.outcome, " after ", episode.steps, " steps");
    viewer::ViewerDocument page;
    page.generator = "rbplan-episode";
    page.title = absl::StrCat("rbplan-episode: seed ", episode.world_seed);
    page.particle_cap = html_particles;
    page.episodes.push_back(std::move(episode));
    if (absl::Status s = viewer::WriteViewerHtml(page, html); !s.ok()) {
      std::fprintf(stderr, "rbplan-episode: %s\n", std::string(s.message()).c_str());
      return 1;
    }
    std::fprintf(stderr, "rbplan-episode: viewer written to %s\n", html.c_str());
  }
  return 0;
}

}  // namespace
}  // namespace rbplan::sim

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage("Runs one in-process episode of the canonical scenario.");
  rbplan::RetainFreedHeapMemory();
  rbplan::ListOwnFlagsInHelp();
  rbplan::UnderscoreFlagArgv args(argc, argv);
  absl::ParseCommandLine(args.argc(), args.argv());
  return rbplan::sim::Run();
}
