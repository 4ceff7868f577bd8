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
#include "core/agent/planning_agent.h"
#include "core/util/command_line.h"
#include "core/util/heap_retention.h"
#include "sim/world.h"

ABSL_FLAG(uint64_t, seed, 1, "Seed of the true world; the agent uses seed + 1000.");
ABSL_FLAG(std::string, filter, "rbpf", "Belief filter: rbpf or sirpf.");
ABSL_FLAG(int, particles, 0, "Particles (0: 100 for the RBPF, 1000 for the SIRPF).");
ABSL_FLAG(std::string, planner, "rb-pomcpow",
          "rb-pomcpow, pomcpow, pomcpow-rb-sampled, rb-pomcp or pomcp.");
ABSL_FLAG(int, iterations, 50, "Tree iterations per plan.");
ABSL_FLAG(double, budget_ms, 0.0, "Wall-clock budget per plan in ms (0: iterations only).");
ABSL_FLAG(std::string, quadrature, "",
          "Rule in Simulate: mean, mc:<n>, gh:<n> or smolyak:<q> (empty: the planner's "
          "default).");
ABSL_FLAG(bool, quiet, false, "Print only the summary line.");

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

  absl::StatusOr<std::unique_ptr<PlanningAgent>> agent =
      PlanningAgent::Create(config, std::make_shared<QuadratureRuleCache>());
  absl::StatusOr<LocalizationWorld> world =
      LocalizationWorld::Create(config.scenario, absl::GetFlag(FLAGS_seed));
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
  while (!world->done()) {
    absl::StatusOr<PlanResult> plan = (*agent)->Plan(budget);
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
              EpisodeOutcomeName(world->outcome()).c_str(), world->steps(),
              world->undiscounted_return(), world->discounted_return(), world->upper_bound(),
              1e3 * plan_seconds / world->steps());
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
