#include "client/viewer/viewer_scene.h"

#include <utility>

#include "client/viewer/models/localization/localization_scene.h"
#include "client/viewer/models/search_rescue/search_rescue_scene.h"

namespace rbplan::viewer {

ViewerScenario SceneFromConfig(const rbplan::v1::SessionConfig& config) {
  switch (config.scenario_case()) {
    // One line per model with a scene of its own.
    case rbplan::v1::SessionConfig::kLocalization:
      return LocalizationScene(config.localization());
    case rbplan::v1::SessionConfig::kSearchRescue:
      return SearchRescueScene(config.search_rescue());
    case rbplan::v1::SessionConfig::SCENARIO_NOT_SET:
      // A session's config always names its scenario; a config left unset
      // is the canonical (localization) one, shown without the numbers the
      // client does not carry.
      return LocalizationScene(config.localization());
    case rbplan::v1::SessionConfig::kNamed: {
      // A model served by name (a plug-in, docs/MODELS.md) has no scene:
      // the page's generic view, its state laid out from the episode
      // (the wire carries no component names).
      ViewerScenario out;
      ViewerStateLayout state;
      state.model = config.named().model();
      out.state = std::move(state);
      return out;
    }
    default:
      return ViewerScenario{};
  }
}

}  // namespace rbplan::viewer
