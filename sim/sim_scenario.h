#ifndef RBPLAN_SIM_SIM_SCENARIO_H_
#define RBPLAN_SIM_SIM_SCENARIO_H_

// The true world's scenario from the wire's description of it. rbplan-sim
// builds its world from Session.config as the server returns it (every field
// set to the value in force), so the world plays exactly the problem the
// session plans in, defaults included, whatever the client asked for.

#include "absl/status/statusor.h"
#include "core/models/localization_model.h"
#include "rbplan/v1/config.pb.h"

namespace rbplan::sim {

// Fields left unset keep LocalizationOptions' defaults (the canonical
// scenario, DESIGN §3.2), as on the server. INVALID_ARGUMENT for a config
// whose scenario is not the localization one, a non-finite point, or any
// value LocalizationOptions::Validate refuses.
absl::StatusOr<LocalizationOptions> ScenarioFromSessionConfig(
    const rbplan::v1::SessionConfig& config);
absl::StatusOr<LocalizationOptions> ScenarioFromProto(const rbplan::v1::LocalizationScenario& in);

}  // namespace rbplan::sim

#endif  // RBPLAN_SIM_SIM_SCENARIO_H_
