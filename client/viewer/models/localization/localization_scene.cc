#include "client/viewer/models/localization/localization_scene.h"

namespace rbplan::viewer {
namespace {

ViewerDisc DiscFromProto(const rbplan::v1::Disc& disc) {
  return ViewerDisc{disc.center().x(), disc.center().y(), disc.radius()};
}

}  // namespace

ViewerScenario LocalizationScene(const rbplan::v1::LocalizationScenario& scenario) {
  ViewerScenario out;
  out.model = "localization";
  for (const rbplan::v1::Point& landmark : scenario.landmarks()) {
    out.landmarks.push_back({landmark.x(), landmark.y()});
  }
  out.goal = DiscFromProto(scenario.goal());
  for (const rbplan::v1::Disc& obstacle : scenario.obstacles()) {
    out.obstacles.push_back(DiscFromProto(obstacle));
  }
  out.max_steps = scenario.max_steps();
  return out;
}

}  // namespace rbplan::viewer
