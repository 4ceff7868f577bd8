#include "client/load/observation_encoding.h"

#include "core/models/search_rescue/search_rescue_model.h"
#include "core/models/search_rescue/search_rescue_scenario.h"

namespace rbplan::load {

void EncodedObservation::WriteTo(rbplan::v1::UpdateBeliefRequest* request) const {
  if (landmarks) {
    *request->mutable_landmark_observation() = *landmarks;
  } else {
    request->mutable_observation()->Add(values.begin(), values.end());
  }
}

void EncodedObservation::WriteTo(rbplan::v1::RunStep* step) const {
  if (landmarks) {
    *step->mutable_landmark_observation() = *landmarks;
  } else {
    step->mutable_observation()->Add(values.begin(), values.end());
  }
}

absl::StatusOr<EncodedObservation> EncodeObservation(const Scenario& scenario,
                                                     absl::Span<const double> flat) {
  EncodedObservation encoded;
  if (const SearchRescueScenario* search_rescue = SearchRescueScenarioOf(scenario);
      search_rescue != nullptr) {
    // The world's flat form has NaN for what was not read; the structured
    // form lists what was, by landmark, as a robot's software would.
    absl::StatusOr<SearchRescueObservation> observation =
        UnflattenObservation(flat, static_cast<int>(search_rescue->options().landmarks.size()));
    if (!observation.ok()) return observation.status();
    rbplan::v1::LandmarkObservation& landmarks = encoded.landmarks.emplace();
    for (const LandmarkReading& reading : observation->readings) {
      rbplan::v1::LandmarkObservation::Reading* out = landmarks.add_readings();
      out->set_landmark(reading.landmark);
      out->set_range(reading.range);
      out->set_bearing(reading.bearing);
    }
    for (const ScanDetection& detection : observation->detections) {
      rbplan::v1::LandmarkObservation::Detection* out = landmarks.add_detections();
      out->set_landmark(detection.landmark);
      out->set_detected(detection.detected);
    }
    return encoded;
  }
  encoded.values.assign(flat.begin(), flat.end());
  return encoded;
}

}  // namespace rbplan::load
