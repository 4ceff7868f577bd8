#include "sim/sim_options.h"

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"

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
  return absl::OkStatus();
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
