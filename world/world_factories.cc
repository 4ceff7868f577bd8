#include <utility>

#include "absl/strings/str_cat.h"
#include "world/models/localization/localization_world.h"
#include "world/models/search_rescue/search_rescue_world.h"
#include "world/world.h"

namespace rbplan::sim {

std::string EpisodeOutcomeName(EpisodeOutcome outcome) {
  switch (outcome) {
    case EpisodeOutcome::kRunning:
      return "running";
    case EpisodeOutcome::kGoal:
      return "goal";
    case EpisodeOutcome::kObstacle:
      return "obstacle";
    case EpisodeOutcome::kStepLimit:
      return "step-limit";
    case EpisodeOutcome::kTerminal:
      return "terminal";
  }
  return "unknown";
}

const WorldFactories& WorldFactories::BuiltIn() {
  // Built once, never changed.
  static const WorldFactories* const built_in = [] {
    auto* factories = new WorldFactories();
    // One line per model of this repository.
    factories->Add("localization", MakeLocalizationWorld).IgnoreError();
    factories->Add("search_rescue", MakeSearchRescueWorld).IgnoreError();
    return factories;
  }();
  return *built_in;
}

absl::Status WorldFactories::Add(const std::string& model_name, WorldFactory factory) {
  if (!factories_.emplace(model_name, std::move(factory)).second) {
    return absl::AlreadyExistsError(absl::StrCat("model \"", model_name, "\" already has a world"));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<TrueWorld>> WorldFactories::Create(const Scenario& scenario,
                                                                  uint64_t seed) const {
  const auto it = factories_.find(scenario.model_name());
  if (it == factories_.end()) {
    return absl::UnimplementedError(
        absl::StrCat("no true world for model \"", scenario.model_name(), "\""));
  }
  return it->second(scenario, seed);
}

}  // namespace rbplan::sim
