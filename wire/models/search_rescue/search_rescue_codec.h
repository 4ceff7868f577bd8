#ifndef RBPLAN_WIRE_MODELS_SEARCH_RESCUE_SEARCH_RESCUE_CODEC_H_
#define RBPLAN_WIRE_MODELS_SEARCH_RESCUE_SEARCH_RESCUE_CODEC_H_

// The search-and-rescue model on the wire: SessionConfig.search_rescue
// (rbplan.v1.SearchRescueScenario) both ways (wire/scenario_codec.h), and its
// structured observation, LandmarkObservation, into the agent's flat form.

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/models/search_rescue/search_rescue_scenario.h"
#include "rbplan/v1/planning_service.pb.h"
#include "rbplan/v1/scenario.pb.h"
#include "wire/scenario_codec.h"

namespace rbplan::server {

class SearchRescueCodec final : public ScenarioCodec {
 public:
  const std::string& model_name() const override;
  const std::string& description() const override;
  v1::SessionConfig::ScenarioCase scenario_case() const override {
    return v1::SessionConfig::kSearchRescue;
  }
  absl::StatusOr<std::shared_ptr<const Scenario>> FromProto(const v1::SessionConfig& config,
                                                            const FieldPath& path) const override;
  void ToProto(const Scenario& scenario, v1::SessionConfig* out) const override;
};

v1::SearchRescueScenario SearchRescueToProto(const SearchRescueScenario& scenario);

// The core's observation of `in`, in the client's order.
SearchRescueObservation LandmarkObservationFromProto(const v1::LandmarkObservation& in);

// `observation` checked against the scenario's model after `action` (a
// valid action index), in the client's order, so that a refusal names the
// client's field: INVALID_ARGUMENT naming `path`.readings[i].… (or
// .detections[j]); else the agent's flat form (FlattenObservation).
absl::StatusOr<std::vector<double>> FlattenCheckedObservation(
    const SearchRescueScenario& scenario, int action, const SearchRescueObservation& observation,
    const FieldPath& path);

}  // namespace rbplan::server

#endif  // RBPLAN_WIRE_MODELS_SEARCH_RESCUE_SEARCH_RESCUE_CODEC_H_
