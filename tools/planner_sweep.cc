// rbplan_planner_sweep: closed-loop tuning sweeps of the planners on the
// canonical scenario (DESIGN §3.2), in process (no server): the true world
// from the model, an RBPF (100 particles) or SIRPF (1000 particles) belief
// updated each step, the planner's action applied, at most max_steps steps.
// Every configuration plays the same episode seeds (common random numbers),
// so that differences between rows are not differences between worlds.
//
//   rbplan_planner_sweep [--sweep=rb|rb-grid|rb-rollout|pomcpow|final|all] [--episodes=N]
//                        [--seed=S] [--only=SUBSTRING]
//
// Prints one Markdown table per sweep (the format of docs/PLANNER_TUNING.md).

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "core/filters/rb_particle_filter.h"
#include "core/filters/sir_particle_filter.h"
#include "core/math/rng.h"
#include "core/models/localization_model.h"
#include "core/planners/planner.h"
#include "core/planners/planner_options.h"
#include "core/quadrature/rule_cache.h"

namespace rbplan {
namespace {

struct SweepConfig {
  std::string label;
  PlannerOptions options;
  int iterations = 50;
};

struct EpisodeResult {
  bool goal = false;
  bool obstacle = false;
  double discounted_return = 0.0;
  double total_reward = 0.0;
  int steps = 0;
  double plan_seconds = 0.0;
  int plans = 0;
};

using Model = LocalizationModel;

// Plays one episode with the belief the algorithm needs.
EpisodeResult PlayEpisode(const std::shared_ptr<const Model>& model, const Planner<Model>& planner,
                          int iterations, uint64_t seed) {
  Rng world(seed);
  Model::State state = model->SampleInitialState(world);
  const bool rb_belief = NeedsRbBelief(planner.options().algorithm);
  RbpfOptions rb_options;
  rb_options.num_particles = 100;
  SirpfOptions sir_options;
  sir_options.num_particles = 1000;
  absl::StatusOr<RbParticleFilter<Model>> rbpf =
      RbParticleFilter<Model>::Create(model, rb_options, seed ^ 0xF11EULL);
  absl::StatusOr<SirParticleFilter<Model>> sirpf =
      SirParticleFilter<Model>::Create(model, sir_options, seed ^ 0xF11EULL);
  if (!rbpf.ok() || !sirpf.ok()) {
    std::fprintf(stderr, "filter: %s %s\n", rbpf.status().ToString().c_str(),
                 sirpf.status().ToString().c_str());
    std::exit(1);
  }
  EpisodeResult result;
  double discount = 1.0;
  PlannerBudget budget;
  budget.max_iterations = iterations;
  for (int step = 0; step < model->max_steps(); ++step) {
    const uint64_t plan_seed = seed * 1000003ULL + static_cast<uint64_t>(step);
    const auto start = std::chrono::steady_clock::now();
    absl::StatusOr<PlanResult> plan =
        rb_belief
            ? planner.PlanFromRb(rbpf->particles(), rbpf->weights(), rb_options.ukf, budget,
                                 plan_seed, -1)
            : planner.PlanFromStates(sirpf->particles(), sirpf->weights(), budget, plan_seed, -1);
    result.plan_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ++result.plans;
    if (!plan.ok()) {
      std::fprintf(stderr, "plan: %s\n", plan.status().ToString().c_str());
      std::exit(1);
    }
    const int action = plan->best_action;
    state = model->SampleTransition(state, action, world);
    const Model::AlphaState position = Model::AlphaPart(state);
    const StepOutcome outcome = model->EvaluateStep(Model::PiPart(state), position, action);
    result.discounted_return += discount * outcome.reward;
    result.total_reward += outcome.reward;
    discount *= model->discount();
    result.steps = step + 1;
    if (outcome.terminal) {
      result.obstacle = model->options().obstacle.Contains(position);
      result.goal = !result.obstacle;
      break;
    }
    const ObservationVector observation = model->SampleObservation(state, world);
    const bool updated = rb_belief ? rbpf->Update(action, observation).ok()
                                   : sirpf->Update(action, observation).ok();
    if (!updated) {
      std::fprintf(stderr, "filter update failed\n");
      std::exit(1);
    }
  }
  return result;
}

void RunSweep(const std::string& title, const std::vector<SweepConfig>& configs, int episodes,
              uint64_t seed, const std::string& only) {
  absl::StatusOr<Model> created = Model::Create(LocalizationOptions());
  if (!created.ok()) {
    std::fprintf(stderr, "model: %s\n", created.status().ToString().c_str());
    std::exit(1);
  }
  const auto model = std::make_shared<const Model>(*created);
  auto cache = std::make_shared<QuadratureRuleCache>();
  std::printf("\n### %s (%d episodes, seeds %llu..%llu)\n\n", title.c_str(), episodes,
              static_cast<unsigned long long>(seed),
              static_cast<unsigned long long>(seed + episodes - 1));
  std::printf(
      "| configuration | goal | obstacle | timeout | discounted return (± s.e.) | "
      "undiscounted return | steps | ms / plan |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const SweepConfig& config : configs) {
    if (!only.empty() && !absl::StrContains(config.label, only)) continue;
    absl::StatusOr<Planner<Model>> planner = Planner<Model>::Create(model, config.options, cache);
    if (!planner.ok()) {
      std::fprintf(stderr, "%s: %s\n", config.label.c_str(), planner.status().ToString().c_str());
      std::exit(1);
    }
    double goals = 0, obstacles = 0, sum = 0, sum_squares = 0, total = 0, steps = 0;
    double plan_seconds = 0;
    int plans = 0;
    for (int e = 0; e < episodes; ++e) {
      const EpisodeResult r =
          PlayEpisode(model, *planner, config.iterations, seed + static_cast<uint64_t>(e));
      goals += r.goal;
      obstacles += r.obstacle;
      sum += r.discounted_return;
      sum_squares += r.discounted_return * r.discounted_return;
      total += r.total_reward;
      steps += r.steps;
      plan_seconds += r.plan_seconds;
      plans += r.plans;
    }
    const double n = episodes;
    const double mean = sum / n;
    const double variance = std::max(0.0, sum_squares / n - mean * mean) * n / std::max(1.0, n - 1);
    std::printf("| %s | %.2f | %.2f | %.2f | %.1f ± %.1f | %.1f | %.1f | %.3f |\n",
                config.label.c_str(), goals / n, obstacles / n, 1.0 - (goals + obstacles) / n, mean,
                std::sqrt(variance / n), total / n, steps / n,
                1e3 * plan_seconds / std::max(1, plans));
    std::fflush(stdout);
  }
}

// RB-POMCPOW as in the paper: Smolyak q = 3 in Simulate, the mean in Rollout,
// 50 iterations; one knob changed per row, the rest at `base`.
std::vector<SweepConfig> RbSweep(const PlannerOptions& base) {
  std::vector<SweepConfig> configs;
  const auto add = [&](const std::string& label, const std::function<void(PlannerOptions&)>& f) {
    SweepConfig c;
    c.label = label;
    c.options = base;
    c.options.algorithm = PlannerAlgorithm::kRbPomcpow;
    c.options.simulate_quadrature = {QuadratureKind::kSmolyak, 3};
    c.options.rollout_quadrature = {QuadratureKind::kMean, 1};
    f(c.options);
    c.iterations = 50;
    configs.push_back(c);
  };
  add("base", [](PlannerOptions&) {});
  for (const double c : {1.0, 3.0, 10.0, 30.0, 100.0}) {
    add(absl::StrCat("c=", c), [c](PlannerOptions& o) { o.exploration_constant = c; });
  }
  for (const auto& [k, alpha] : std::vector<std::pair<double, double>>{
           {1.0, 0.5}, {2.0, 0.5}, {2.0, 0.25}, {4.0, 0.25}, {6.0, 0.5}, {10.0, 0.5}}) {
    add(absl::StrCat("k_a=", k, " α_a=", alpha), [k = k, alpha = alpha](PlannerOptions& o) {
      o.action_widening_k = k;
      o.action_widening_alpha = alpha;
    });
  }
  for (const auto& [k, alpha] : std::vector<std::pair<double, double>>{
           {1.0, 0.1}, {2.0, 0.1}, {4.0, 0.1}, {8.0, 0.1}, {2.0, 0.25}, {4.0, 0.3}, {1.0, 0.5}}) {
    add(absl::StrCat("k_o=", k, " α_o=", alpha), [k = k, alpha = alpha](PlannerOptions& o) {
      o.observation_widening_k = k;
      o.observation_widening_alpha = alpha;
    });
  }
  for (const int depth : {5, 10, 20, 40}) {
    add(absl::StrCat("d_max=", depth), [depth](PlannerOptions& o) { o.max_depth = depth; });
  }
  for (const int rollout : {10, 25, 50, 100}) {
    add(absl::StrCat("max_rollout_depth=", rollout),
        [rollout](PlannerOptions& o) { o.max_rollout_depth = rollout; });
  }
  add("rollout=random", [](PlannerOptions& o) { o.rollout_policy = RolloutPolicyKind::kRandom; });
  return configs;
}

// The second stage: a grid over the knobs the first stage found to matter
// (c and the observation widening), and the Rollout rule.
std::vector<SweepConfig> RbGridSweep(const PlannerOptions& base) {
  std::vector<SweepConfig> configs;
  for (const double c : {30.0, 100.0, 300.0}) {
    for (const auto& [k, alpha] :
         std::vector<std::pair<double, double>>{{1.0, 0.1}, {2.0, 0.1}, {2.0, 0.25}, {4.0, 0.1}}) {
      SweepConfig config;
      config.label = absl::StrCat("c=", c, " k_o=", k, " α_o=", alpha);
      config.options = base;
      config.options.algorithm = PlannerAlgorithm::kRbPomcpow;
      config.options.simulate_quadrature = {QuadratureKind::kSmolyak, 3};
      config.options.rollout_quadrature = {QuadratureKind::kMean, 1};
      config.options.exploration_constant = c;
      config.options.observation_widening_k = k;
      config.options.observation_widening_alpha = alpha;
      config.iterations = 50;
      configs.push_back(config);
    }
  }
  for (const QuadratureSpec rollout : {QuadratureSpec{QuadratureKind::kSmolyak, 2},
                                       QuadratureSpec{QuadratureKind::kMonteCarlo, 1}}) {
    SweepConfig config;
    config.label = absl::StrCat("base, rollout rule ", rollout.ToString());
    config.options = base;
    config.options.algorithm = PlannerAlgorithm::kRbPomcpow;
    config.options.simulate_quadrature = {QuadratureKind::kSmolyak, 3};
    config.options.rollout_quadrature = rollout;
    config.iterations = 50;
    configs.push_back(config);
  }
  return configs;
}

// The Rollout rule at the defaults (the paper uses the mean).
std::vector<SweepConfig> RbRolloutSweep(const PlannerOptions& base) {
  std::vector<SweepConfig> configs;
  for (const QuadratureSpec rollout :
       {QuadratureSpec{QuadratureKind::kMean, 1}, QuadratureSpec{QuadratureKind::kMonteCarlo, 1},
        QuadratureSpec{QuadratureKind::kMonteCarlo, 4},
        QuadratureSpec{QuadratureKind::kGaussHermite, 2},
        QuadratureSpec{QuadratureKind::kSmolyak, 2}}) {
    SweepConfig config;
    config.label = absl::StrCat("rollout rule ", rollout.ToString());
    config.options = base;
    config.options.algorithm = PlannerAlgorithm::kRbPomcpow;
    config.options.simulate_quadrature = {QuadratureKind::kSmolyak, 3};
    config.options.rollout_quadrature = rollout;
    config.iterations = 50;
    configs.push_back(config);
  }
  return configs;
}

// POMCPOW from a 1000-particle SIRPF, 1000 iterations: the knobs it is most
// sensitive to, to check that the defaults chosen on RB-POMCPOW suit it too.
std::vector<SweepConfig> PomcpowSweep(const PlannerOptions& base) {
  std::vector<SweepConfig> configs;
  const auto add = [&](const std::string& label, const std::function<void(PlannerOptions&)>& f) {
    SweepConfig c;
    c.label = absl::StrCat("pomcpow ", label);
    c.options = base;
    c.options.algorithm = PlannerAlgorithm::kPomcpow;
    f(c.options);
    c.iterations = 1000;
    configs.push_back(c);
  };
  add("base", [](PlannerOptions&) {});
  for (const double c : {3.0, 10.0, 30.0, 100.0}) {
    add(absl::StrCat("c=", c), [c](PlannerOptions& o) { o.exploration_constant = c; });
  }
  for (const auto& [k, alpha] :
       std::vector<std::pair<double, double>>{{2.0, 0.1}, {4.0, 0.1}, {8.0, 0.1}, {2.0, 0.25}}) {
    add(absl::StrCat("k_o=", k, " α_o=", alpha), [k = k, alpha = alpha](PlannerOptions& o) {
      o.observation_widening_k = k;
      o.observation_widening_alpha = alpha;
    });
  }
  for (const auto& [k, alpha] : std::vector<std::pair<double, double>>{{2.0, 0.5}, {6.0, 0.5}}) {
    add(absl::StrCat("k_a=", k, " α_a=", alpha), [k = k, alpha = alpha](PlannerOptions& o) {
      o.action_widening_k = k;
      o.action_widening_alpha = alpha;
    });
  }
  for (const int depth : {10, 20}) {
    add(absl::StrCat("d_max=", depth), [depth](PlannerOptions& o) { o.max_depth = depth; });
  }
  return configs;
}

// Every algorithm at the defaults: the paper's comparison (Fig. 4).
std::vector<SweepConfig> FinalSweep(const PlannerOptions& base) {
  std::vector<SweepConfig> configs;
  for (int q = 1; q <= 5; ++q) {
    SweepConfig c;
    c.label = absl::StrCat("rb-pomcpow smolyak(", q, ")/mean, 50 it");
    c.options = base;
    c.options.algorithm = PlannerAlgorithm::kRbPomcpow;
    c.options.simulate_quadrature = {QuadratureKind::kSmolyak, q};
    c.options.rollout_quadrature = {QuadratureKind::kMean, 1};
    c.iterations = 50;
    configs.push_back(c);
  }
  for (const int iterations : {200, 1000}) {
    // About POMCPOW-1000's planning time, and the same iterations.
    SweepConfig c;
    c.label = absl::StrCat("rb-pomcpow smolyak(3)/mean, ", iterations, " it");
    c.options = base;
    c.options.algorithm = PlannerAlgorithm::kRbPomcpow;
    c.options.simulate_quadrature = {QuadratureKind::kSmolyak, 3};
    c.options.rollout_quadrature = {QuadratureKind::kMean, 1};
    c.iterations = iterations;
    configs.push_back(c);
  }
  for (const int iterations : {50, 200, 1000}) {
    SweepConfig c;
    c.label = absl::StrCat("pomcpow (SIRPF 1000), ", iterations, " it");
    c.options = base;
    c.options.algorithm = PlannerAlgorithm::kPomcpow;
    c.iterations = iterations;
    configs.push_back(c);
    c.label = absl::StrCat("pomcpow-rb-sampled (RBPF 100), ", iterations, " it");
    c.options.algorithm = PlannerAlgorithm::kPomcpowRbSampled;
    configs.push_back(c);
  }
  SweepConfig rb_pomcp;
  rb_pomcp.label = "rb-pomcp smolyak(3)/mean, 50 it";
  rb_pomcp.options = base;
  rb_pomcp.options.algorithm = PlannerAlgorithm::kRbPomcp;
  rb_pomcp.options.simulate_quadrature = {QuadratureKind::kSmolyak, 3};
  rb_pomcp.iterations = 50;
  configs.push_back(rb_pomcp);
  SweepConfig pomcp;
  pomcp.label = "pomcp (SIRPF 1000), 1000 it";
  pomcp.options = base;
  pomcp.options.algorithm = PlannerAlgorithm::kPomcp;
  pomcp.iterations = 1000;
  configs.push_back(pomcp);
  return configs;
}

int Main(int argc, char** argv) {
  std::string sweep = "all";
  std::string only;
  int episodes = 100;
  uint64_t seed = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto value = [&](const std::string& prefix) { return arg.substr(prefix.size()); };
    if (absl::StartsWith(arg, "--sweep=")) {
      sweep = value("--sweep=");
    } else if (absl::StartsWith(arg, "--only=")) {
      only = value("--only=");
    } else if (absl::StartsWith(arg, "--episodes=") &&
               absl::SimpleAtoi(value("--episodes="), &episodes) && episodes > 0) {
    } else if (absl::StartsWith(arg, "--seed=") && absl::SimpleAtoi(value("--seed="), &seed)) {
    } else {
      std::fprintf(
          stderr,
          "usage: %s [--sweep=rb|rb-grid|rb-rollout|pomcpow|final|all] [--episodes=N] [--seed=S] "
          "[--only=SUBSTRING]\n",
          argv[0]);
      return 2;
    }
  }
  const PlannerOptions defaults;
  std::printf("rbplan_planner_sweep --sweep=%s --episodes=%d --seed=%llu%s\n", sweep.c_str(),
              episodes, static_cast<unsigned long long>(seed),
              only.empty() ? "" : absl::StrCat(" --only=", only).c_str());
  std::printf(
      "defaults: c=%g k_a=%g α_a=%g k_o=%g α_o=%g d_max=%d ε=%g rollout=%s "
      "max_rollout_depth=%d\n",
      defaults.exploration_constant, defaults.action_widening_k, defaults.action_widening_alpha,
      defaults.observation_widening_k, defaults.observation_widening_alpha, defaults.max_depth,
      defaults.discount_epsilon, RolloutPolicyName(defaults.rollout_policy).c_str(),
      defaults.max_rollout_depth);
  if (sweep == "rb" || sweep == "all") {
    RunSweep("RB-POMCPOW, Smolyak q = 3 / mean, 50 iterations, RBPF 100", RbSweep(defaults),
             episodes, seed, only);
  }
  if (sweep == "rb-grid" || sweep == "all") {
    RunSweep("RB-POMCPOW grid, Smolyak q = 3 / mean, 50 iterations, RBPF 100",
             RbGridSweep(defaults), episodes, seed, only);
  }
  if (sweep == "rb-rollout" || sweep == "all") {
    RunSweep("RB-POMCPOW Rollout rule, Smolyak q = 3 in Simulate, 50 iterations, RBPF 100",
             RbRolloutSweep(defaults), episodes, seed, only);
  }
  if (sweep == "pomcpow" || sweep == "all") {
    RunSweep("POMCPOW, 1000 iterations, SIRPF 1000", PomcpowSweep(defaults), episodes, seed, only);
  }
  if (sweep == "final" || sweep == "all") {
    RunSweep("Every algorithm at the defaults", FinalSweep(defaults), episodes, seed, only);
  }
  return 0;
}

}  // namespace
}  // namespace rbplan

int main(int argc, char** argv) { return rbplan::Main(argc, argv); }
