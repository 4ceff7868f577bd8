#include "client/viewer/models/search_rescue/search_rescue_scene.h"

#include <limits>
#include <utility>

namespace rbplan::viewer {

ViewerScenario SearchRescueScene(const rbplan::v1::SearchRescueScenario& scenario) {
  constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
  ViewerScenario out;
  out.model = "search_rescue";
  ViewerSearchRescue sar;
  sar.sensing_range = scenario.has_sensing_range() ? scenario.sensing_range() : kUnknown;
  sar.scan_radius = scenario.has_scan_radius() ? scenario.scan_radius() : kUnknown;
  for (const rbplan::v1::SearchRescueLandmark& landmark : scenario.landmarks()) {
    ViewerLandmarkPrior prior;
    prior.x = landmark.mean().x();
    prior.y = landmark.mean().y();
    // SearchRescueLandmark's documented defaults when unset (scenario.proto).
    if (landmark.has_covariance()) {
      const rbplan::v1::SymmetricMatrix2& c = landmark.covariance();
      prior.covariance = {c.xx(), c.xy(), c.xy(), c.yy()};
    }
    if (landmark.has_victim_probability()) prior.victim_probability = landmark.victim_probability();
    sar.landmarks.push_back(prior);
  }
  out.search_rescue = std::move(sar);
  out.max_steps = scenario.has_max_steps() ? scenario.max_steps() : 0;
  return out;
}

}  // namespace rbplan::viewer
