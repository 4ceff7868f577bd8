#ifndef RBPLAN_CLIENT_VIEWER_VIEWER_SCENE_H_
#define RBPLAN_CLIENT_VIEWER_VIEWER_SCENE_H_

// The viewer's side of the model seam (docs/ARCHITECTURE.md, Adding a
// model): what the page draws of a session's world under its belief, by the
// model of the session's scenario. One module per model in
// client/viewer/models/<model>/, one line per model in viewer_scene.cc. A
// model without one (a plug-in model) is shown in the page's generic view
// (docs/VIEWER.md, Models without a scene): per state component its truth
// and the belief's mean ± 2σ over the episode, and the particles' sampled
// part against their analytic means.

#include "client/viewer/viewer_document.h"
#include "rbplan/v1/config.pb.h"

namespace rbplan::viewer {

ViewerScenario SceneFromConfig(const rbplan::v1::SessionConfig& config);

}  // namespace rbplan::viewer

#endif  // RBPLAN_CLIENT_VIEWER_VIEWER_SCENE_H_
