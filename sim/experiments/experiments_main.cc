// rbplan-experiments: the experiments of the paper's Section IV (Table I, the
// ESS figure, the cumulative-reward figure, the equal-time comparison and the
// filter consistency tests), in process for speed, with worker threads over
// episodes and deterministic seeds. One CSV per experiment into --out;
// docs/plot_results.py draws them, docs/RESULTS.md discusses them.
//
//   rbplan-experiments [--out=docs/results] [--threads=2] [--episodes=100]
//                      [--seed=1] [--quick] [--only=table1|ess|nees|
//                      reward_vs_iterations|reward_vs_time|speedup|equal_time|
//                      speedup_eq|root_q|presets|sar_belief|sar_planning|sar_conditioned|
//                      sar_node_beliefs|sar_dimensions|light_dark_sweep]
//                      [--heavy_episodes=N] [--model_plugin_dir=DIR]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <system_error>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/status/status.h"
#include "absl/strings/str_split.h"
#include "core/util/command_line.h"
#include "core/util/heap_retention.h"
#include "sim/experiments/experiment_common.h"
#include "sim/experiments/filter_experiments.h"
#include "sim/experiments/map_experiments.h"
#include "sim/experiments/planner_experiments.h"
#include "sim/experiments/plugin_experiments.h"
#include "sim/experiments/search_rescue_experiments.h"

ABSL_FLAG(std::string, out, "docs/results", "Directory the CSVs are written to (created).");
ABSL_FLAG(int, threads, 2, "Worker threads over episodes.");
ABSL_FLAG(int, episodes, 0, "Episodes per point (0: 100, or 4 with --quick).");
ABSL_FLAG(uint64_t, seed, 1, "World seed of episode 0; episode i plays seed + i.");
ABSL_FLAG(int, heavy_episodes, 0,
          "Episodes of the expensive points (sar_planning's largest budget, the arms beside "
          "the issue's comparison; 0: --episodes).");
ABSL_FLAG(bool, quick, false,
          "CI mode: few episodes and reduced grids; checks the outputs as always.");
ABSL_FLAG(std::string, only, "",
          "Run these experiments only (comma-separated): table1, ess, nees, reward_vs_iterations, "
          "reward_vs_time, speedup (which reads the two reward tables from --out), equal_time, "
          "speedup_eq, root_q, presets, sar_belief, sar_planning, sar_conditioned, sar_node_beliefs or "
          "sar_dimensions (search and "
          "rescue, issue 24), light_dark_sweep (a model plug-in, issue 27; needs "
          "--model_plugin_dir).");
ABSL_FLAG(std::string, model_plugin_dir, "",
          "The directory of model plug-ins light_dark_sweep loads (it needs the light-dark "
          "example, examples/light_dark_plugin).");

namespace rbplan::sim::experiments {
namespace {

struct Experiment {
  std::string name;
  std::function<absl::Status(const ExperimentSettings&)> run;
};

int Main() {
  ExperimentSettings settings;
  settings.out_dir = absl::GetFlag(FLAGS_out);
  settings.threads = absl::GetFlag(FLAGS_threads);
  settings.quick = absl::GetFlag(FLAGS_quick);
  settings.base_seed = absl::GetFlag(FLAGS_seed);
  settings.episodes = absl::GetFlag(FLAGS_episodes) > 0 ? absl::GetFlag(FLAGS_episodes)
                      : settings.quick                  ? 4
                                                        : 100;
  settings.heavy_episodes = absl::GetFlag(FLAGS_heavy_episodes);
  settings.model_plugin_dir = absl::GetFlag(FLAGS_model_plugin_dir);
  if (settings.threads < 1) {
    std::fprintf(stderr, "rbplan-experiments: --threads must be >= 1\n");
    return 2;
  }
  // Speedup last: it reads the two reward tables.
  const std::vector<Experiment> experiments = {
      {"table1", RunTable1},
      {"ess", RunEss},
      {"nees", RunNees},
      {"reward_vs_iterations", RunRewardVsIterations},
      {"reward_vs_time", RunRewardVsTime},
      {"speedup", RunSpeedup},
      // Issue 10: the paper's idea tested on the map family.
      {"equal_time", RunEqualTimeOnMaps},
      {"speedup_eq", RunSpeedupAtEqualReward},
      {"root_q", RunRootQuality},
      {"presets", RunPresetsOnMaps},
      // Issue 24: the search-and-rescue model's belief against particle count.
      {"sar_belief", RunSarBelief},
      // ... its planners closed-loop, and the advantage against N.
      {"sar_planning", RunSarPlanning},
      {"sar_conditioned", RunSarConditioned},
      {"sar_node_beliefs", RunSarNodeBeliefs},
      {"sar_dimensions", RunSarDimensions},
      // Issue 27: a plug-in model's advantage against its dimension. Not
      // run by default: it needs a plug-in directory.
      {"light_dark_sweep", RunLightDarkSweep},
  };
  const std::vector<std::string> only =
      absl::StrSplit(absl::GetFlag(FLAGS_only), ',', absl::SkipWhitespace());
  for (const std::string& name : only) {
    bool known = false;
    for (const Experiment& e : experiments) known = known || e.name == name;
    if (!known) {
      std::fprintf(stderr, "rbplan-experiments: --only: %s is not an experiment\n", name.c_str());
      return 2;
    }
  }
  const auto selected = [&](const std::string& name) {
    if (only.empty()) return name != "light_dark_sweep" || !settings.model_plugin_dir.empty();
    return std::find(only.begin(), only.end(), name) != only.end();
  };
  std::error_code error;
  std::filesystem::create_directories(settings.out_dir, error);
  if (error) {
    std::fprintf(stderr, "rbplan-experiments: cannot create %s: %s\n", settings.out_dir.c_str(),
                 error.message().c_str());
    return 1;
  }
  std::printf("rbplan-experiments: out=%s threads=%d episodes=%d seeds %llu..%llu%s\n",
              settings.out_dir.c_str(), settings.threads, settings.episodes,
              static_cast<unsigned long long>(settings.base_seed),
              static_cast<unsigned long long>(settings.base_seed + settings.episodes - 1),
              settings.quick ? " (quick)" : "");
  const auto all_start = std::chrono::steady_clock::now();
  for (const Experiment& e : experiments) {
    if (!selected(e.name)) continue;
    std::printf("== %s\n", e.name.c_str());
    std::fflush(stdout);
    const auto start = std::chrono::steady_clock::now();
    const absl::Status status = e.run(settings);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!status.ok()) {
      std::fprintf(stderr, "rbplan-experiments: %s failed: %s\n", e.name.c_str(),
                   status.ToString().c_str());
      return 1;
    }
    std::printf("== %s: ok, %.1f s (outputs checked)\n", e.name.c_str(), seconds);
    std::fflush(stdout);
  }
  std::printf("rbplan-experiments: all done in %.1f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - all_start).count());
  return 0;
}

}  // namespace
}  // namespace rbplan::sim::experiments

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "Reproduces the experiments of the paper's Section IV; writes one CSV per experiment.");
  rbplan::RetainFreedHeapMemory();
  rbplan::ListOwnFlagsInHelp();
  rbplan::UnderscoreFlagArgv args(argc, argv);
  absl::ParseCommandLine(args.argc(), args.argv());
  return rbplan::sim::experiments::Main();
}
