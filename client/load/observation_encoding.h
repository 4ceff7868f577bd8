#ifndef RBPLAN_CLIENT_LOAD_OBSERVATION_ENCODING_H_
#define RBPLAN_CLIENT_LOAD_OBSERVATION_ENCODING_H_

// How the load tester sends a simulated world's observation (world/world.h:
// the model's flat form, in its documented order) to the server: in the form
// that model's clients send. A model with a structured observation on the
// wire (search_rescue: UpdateBeliefRequest.landmark_observation, readings
// and detections by landmark) gets that; every other model its numbers in
// `observation`. So a load of search-and-rescue sessions measures the path
// its clients take through the service (the structured message parsed and
// checked), not the flat form that only scripts use.
//
// This is the one place the load tester knows a model by name, as the
// wire's request checks do (docs/ARCHITECTURE.md, Adding a model): one
// branch per model with a structured form.

#include <optional>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "core/agent/scenario.h"
#include "rbplan/v1/planning_service.pb.h"

namespace rbplan::load {

// One observation as a request carries it: `landmarks` when the model takes
// the structured form (then `values` is empty), else `values`.
struct EncodedObservation {
  std::vector<double> values;
  std::optional<rbplan::v1::LandmarkObservation> landmarks;

  void WriteTo(rbplan::v1::UpdateBeliefRequest* request) const;
  void WriteTo(rbplan::v1::RunStep* step) const;
};

// `flat`, a world's observation of `scenario`'s model, in that model's wire
// form; INVALID_ARGUMENT when `flat` is no observation of it (a world and a
// scenario that disagree: a programming error).
absl::StatusOr<EncodedObservation> EncodeObservation(const Scenario& scenario,
                                                     absl::Span<const double> flat);

}  // namespace rbplan::load

#endif  // RBPLAN_CLIENT_LOAD_OBSERVATION_ENCODING_H_
