#include <memory>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/models/plugin/plugin_scenario.h"
#include "world/models/plugin/plugin_world.h"

// MakePluginWorld apart from PluginWorld: it is what ties the world to the
// core's PluginScenario, and a program that makes plug-in worlds from models
// of its own (the tests) need not link that.
namespace rbplan::sim {

absl::StatusOr<std::unique_ptr<TrueWorld>> MakePluginWorld(const Scenario& scenario,
                                                           uint64_t seed) {
  const PluginScenario* plugin = PluginScenarioOf(scenario);
  if (plugin == nullptr) {
    return absl::InvalidArgumentError(absl::StrCat("scenario: a plug-in world cannot run a \"",
                                                   scenario.model_name(), "\" scenario"));
  }
  absl::StatusOr<std::unique_ptr<PluginWorld>> world =
      PluginWorld::Create(plugin->shared_model(), seed);
  if (!world.ok()) return world.status();
  return std::unique_ptr<TrueWorld>(*std::move(world));
}

}  // namespace rbplan::sim
