#ifndef RBPLAN_CLIENT_VIEWER_MODELS_SEARCH_RESCUE_SEARCH_RESCUE_SCENE_H_
#define RBPLAN_CLIENT_VIEWER_MODELS_SEARCH_RESCUE_SEARCH_RESCUE_SCENE_H_

// The search-and-rescue model in the viewer (client/viewer/viewer_scene.h,
// docs/SEARCH_AND_RESCUE.md): what the page draws of the scenario — the
// sensing range and the scan radius around the robot, and the landmarks'
// priors. The landmarks' truth comes per frame (ViewerFrame::
// true_landmarks), their belief with the belief (ViewerBelief::landmarks),
// and the page reads the particles by this model's layout (scene.model
// "search_rescue").

#include "client/viewer/viewer_document.h"
#include "rbplan/v1/scenario.pb.h"

namespace rbplan::viewer {

// `scenario` as the server reports it (Session.config: every field in force
// set). A field left unset is drawn as unknown (a radius) or as the
// contract's documented default (a prior's covariance I, victim
// probability 0.5), never guessed otherwise.
ViewerScenario SearchRescueScene(const rbplan::v1::SearchRescueScenario& scenario);

}  // namespace rbplan::viewer

#endif  // RBPLAN_CLIENT_VIEWER_MODELS_SEARCH_RESCUE_SEARCH_RESCUE_SCENE_H_
