#ifndef RBPLAN_CLIENT_VIEWER_MODELS_LOCALIZATION_LOCALIZATION_SCENE_H_
#define RBPLAN_CLIENT_VIEWER_MODELS_LOCALIZATION_LOCALIZATION_SCENE_H_

// The localization model in the viewer (client/viewer/viewer_scene.h): the
// map the page draws under the belief — landmarks, the goal, the obstacles.

#include "client/viewer/viewer_document.h"
#include "rbplan/v1/scenario.pb.h"

namespace rbplan::viewer {

// `scenario` as the server reports it (every field in force set).
ViewerScenario LocalizationScene(const rbplan::v1::LocalizationScenario& scenario);

}  // namespace rbplan::viewer

#endif  // RBPLAN_CLIENT_VIEWER_MODELS_LOCALIZATION_LOCALIZATION_SCENE_H_
