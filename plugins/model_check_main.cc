// rbplan-model-check: loads a model plug-in the way rbplan-server does and
// checks its contract (docs/MODELS.md, "Testing a model"):
//
//   rbplan-model-check build/liblight_dark.so [--param=dimension=8] [--seed=3]
//
// Prints the family (name, version, parameters), then one line per check,
// PASS or FAIL with the reason. Exit 0 when every check passed, 1 when one
// failed or the plug-in does not load, 2 on a usage error.

#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_split.h"
#include "core/plugin/model_contract.h"
#include "core/util/command_line.h"
#include "plugins/model_plugin_library.h"

ABSL_FLAG(std::vector<std::string>, param, {},
          "Parameter values as name=value, comma-separated or repeated (the others take their "
          "defaults).");
ABSL_FLAG(uint64_t, seed, 1, "Seed of the random walks the checks play.");
ABSL_FLAG(int, walks, 8, "Random walks per check.");
ABSL_FLAG(int, steps, 50, "Steps per walk at most (a walk ends at a terminal event).");

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "rbplan-model-check PLUGIN.so [--param=name=value,...]: loads a model plug-in and checks "
      "its contract (docs/MODELS.md).");
  rbplan::ListOwnFlagsInHelp();
  rbplan::UnderscoreFlagArgv args(argc, argv);
  const std::vector<char*> positional = absl::ParseCommandLine(args.argc(), args.argv());
  if (positional.size() != 2 || absl::GetFlag(FLAGS_walks) < 1 || absl::GetFlag(FLAGS_steps) < 1) {
    std::fprintf(stderr, "rbplan-model-check: give one plug-in file (and --walks, --steps >= 1)\n");
    return 2;
  }
  std::map<std::string, double> given;
  for (const std::string& assignment : absl::GetFlag(FLAGS_param)) {
    const std::vector<std::string> parts = absl::StrSplit(assignment, absl::MaxSplits('=', 1));
    double value = 0;
    if (parts.size() != 2 || !absl::SimpleAtod(parts[1], &value)) {
      std::fprintf(stderr, "rbplan-model-check: --param %s: expected name=number\n",
                   assignment.c_str());
      return 2;
    }
    given[parts[0]] = value;
  }

  absl::StatusOr<std::shared_ptr<const rbplan::PluginModelFamily>> family =
      rbplan::plugins::LoadModelPlugin(positional[1]);
  if (!family.ok()) {
    std::fprintf(stderr, "rbplan-model-check: %s\n",
                 std::string(family.status().message()).c_str());
    return 1;
  }
  const rbplan::PluginModelFamily& f = **family;
  std::printf("model %s %s: %s\n", f.name().c_str(), f.version().c_str(), f.description().c_str());
  for (const rbplan::PluginParameter& p : f.parameters()) {
    std::printf("  parameter %s = %g in [%g, %g]%s: %s\n", p.name.c_str(), p.default_value,
                p.minimum, p.maximum, p.integer ? ", whole" : "", p.description.c_str());
  }
  absl::StatusOr<std::vector<double>> values = f.ResolveParameters(given, "--param");
  if (!values.ok()) {
    std::fprintf(stderr, "rbplan-model-check: %s\n",
                 std::string(values.status().message()).c_str());
    return 2;
  }
  rbplan::ContractOptions options;
  options.seed = absl::GetFlag(FLAGS_seed);
  options.walks = absl::GetFlag(FLAGS_walks);
  options.steps = absl::GetFlag(FLAGS_steps);
  const std::vector<rbplan::ContractCheck> checks = rbplan::CheckModelContract(f, *values, options);
  bool passed = true;
  for (const rbplan::ContractCheck& check : checks) {
    if (check.result.ok()) {
      std::printf("PASS %s\n", check.name.c_str());
    } else {
      passed = false;
      std::printf("FAIL %s: %s\n", check.name.c_str(), std::string(check.result.message()).c_str());
    }
  }
  if (passed) {
    absl::StatusOr<std::shared_ptr<const rbplan::PluginModel>> model = f.Create(*values, "--param");
    if (model.ok()) {
      const rbplan_model_shape& s = (*model)->shape();
      std::printf(
          "shape: sampled %d, analytic %d, observation %d, actions %d, terminal events %d, "
          "max steps %d, discount %g\n",
          s.sampled_dim, s.analytic_dim, s.observation_dim, s.num_actions, s.num_terminal_events,
          s.max_steps, s.discount);
    }
  }
  std::printf("%s\n", passed ? "all checks passed" : "some checks failed");
  return passed ? 0 : 1;
}
