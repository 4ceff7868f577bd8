#include "sim/sim_options.h"

#include <algorithm>
#include <memory>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "wire/config_conversion.h"
#include "world/world.h"

namespace rbplan::sim {

std::string SimModeName(SimMode mode) {
  switch (mode) {
    case SimMode::kRun:
      return "run";
    case SimMode::kUnary:
      return "unary";
  }
  return "unknown";
}

absl::StatusOr<SimMode> ParseSimMode(const std::string& text) {
  const std::string lower = absl::AsciiStrToLower(text);
  // "stream" too: the Python and Node examples call the Run mode --stream.
  if (lower == "run" || lower == "stream") return SimMode::kRun;
  if (lower == "unary") return SimMode::kUnary;
  return absl::InvalidArgumentError(
      absl::StrCat("mode: expected run or unary, got \"", text, "\""));
}

absl::Status SimOptions::Validate() const {
  if (server.empty()) return absl::InvalidArgumentError("server: must not be empty");
  if (episodes < 1) {
    return absl::InvalidArgumentError(absl::StrCat("episodes: must be >= 1, got ", episodes));
  }
  // A bound keeps a typo from opening thousands of sessions and threads.
  if (concurrency < 1 || concurrency > 256) {
    return absl::InvalidArgumentError(
        absl::StrCat("concurrency: must be in [1, 256], got ", concurrency));
  }
  if (budget.has_value() && *budget <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError(
        absl::StrCat("budget_ms: must be > 0, got ", absl::FormatDuration(*budget)));
  }
  if (iterations.has_value() && *iterations < 1) {
    return absl::InvalidArgumentError(absl::StrCat("iterations: must be >= 1, got ", *iterations));
  }
  if (call_deadline <= absl::ZeroDuration() || call_deadline == absl::InfiniteDuration()) {
    return absl::InvalidArgumentError("deadline: must be finite and > 0");
  }
  if (absl::Status s = retry.Validate(); !s.ok()) return s;
  if (html_episodes < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("html_episodes: must be >= 1, got ", html_episodes));
  }
  // Beyond a few thousand SVG ellipses per frame a browser stutters while
  // stepping; the summary covers every particle anyway.
  if (html_particles < 0 || html_particles > 5000) {
    return absl::InvalidArgumentError(
        absl::StrCat("html_particles: must be in [0, 5000], got ", html_particles));
  }
  if (tree_depth.has_value()) {
    if (html.empty()) {
      return absl::InvalidArgumentError("tree_depth: only the --html viewer shows trees; set --html");
    }
    if (mode != SimMode::kUnary) {
      return absl::InvalidArgumentError(
          "tree_depth: a Run stream's steps cannot ask for a tree (RunStep has no tree_depth); "
          "use --mode=unary");
    }
    if (*tree_depth < 0) {
      return absl::InvalidArgumentError(absl::StrCat("tree_depth: must be >= 0, got ", *tree_depth));
    }
  } else if (!tree_steps.empty()) {
    return absl::InvalidArgumentError("tree_steps: needs --tree_depth");
  }
  for (int step : tree_steps) {
    if (step < 1) {
      return absl::InvalidArgumentError(absl::StrCat("tree_steps: steps are >= 1, got ", step));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<bool> RunMapsLandmarks(const rbplan::v1::SessionConfig& config,
                                      const client::ModelCatalog& models) {
  absl::StatusOr<std::shared_ptr<const Scenario>> scenario =
      server::ScenarioFromProto(config, &models.codecs(), "config");
  if (!scenario.ok()) return scenario.status();
  // Any seed: whether a world has landmarks is its model's, not its draw's.
  absl::StatusOr<std::unique_ptr<TrueWorld>> world = models.worlds().Create(**scenario, /*seed=*/1);
  if (!world.ok()) return world.status();
  return !(*world)->true_landmarks().empty();
}

absl::Status CheckModelKnown(const rbplan::v1::SessionConfig& config,
                             const client::ModelCatalog& models) {
  if (config.scenario_case() != rbplan::v1::SessionConfig::kNamed) return absl::OkStatus();
  if (models.codecs().ForConfig(config) != nullptr) return absl::OkStatus();
  return absl::InvalidArgumentError(absl::StrCat(
      "config_json: model \"", config.named().model(), "\" is not known here (known: ",
      absl::StrJoin(models.codecs().ModelNames(), ", "),
      "); a plug-in model needs --model-plugin-dir with the server's plug-ins"));
}

absl::Status ValidateForModel(const SimOptions& options, bool maps_landmarks) {
  if (!options.landmark_csv.empty() && !maps_landmarks) {
    return absl::InvalidArgumentError(
        "landmark_csv: the session's model maps no landmarks (search_rescue does: "
        "--config_json with {\"searchRescue\": {...}})");
  }
  return absl::OkStatus();
}

bool WantsTree(const SimOptions& options, int64_t step) {
  if (!options.tree_depth.has_value()) return false;
  if (options.tree_steps.empty()) return true;
  return std::find(options.tree_steps.begin(), options.tree_steps.end(), step) !=
         options.tree_steps.end();
}

uint64_t WorldSeedForEpisode(uint64_t base_seed, int episode) {
  return base_seed + static_cast<uint64_t>(episode);
}

uint64_t SessionSeedForWorld(uint64_t world_seed) { return world_seed + 1000; }

rbplan::v1::SessionConfig EpisodeSessionConfig(const SimOptions& options, int episode) {
  rbplan::v1::SessionConfig config = options.session_config;
  config.set_seed(SessionSeedForWorld(WorldSeedForEpisode(options.seed, episode)));
  return config;
}

}  // namespace rbplan::sim
