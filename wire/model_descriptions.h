#ifndef RBPLAN_WIRE_MODEL_DESCRIPTIONS_H_
#define RBPLAN_WIRE_MODEL_DESCRIPTIONS_H_

// What ListModels answers: each served model described from its codec and
// from an agent of its default scenario.

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "rbplan/v1/planning_service.pb.h"
#include "wire/scenario_codec.h"

namespace rbplan::server {

// Every model of `models`, in name order, each of `server_version` and
// source "built-in" (every model a ScenarioCodecs holds is compiled in).
// The sizes and actions are those of the default scenario (an empty message
// in the model's SessionConfig field): an agent of it is built, so this
// takes milliseconds per model — a server calls it once, when it starts. A
// model whose default scenario does not build an agent is an error naming
// it (a bug in that model: an empty message must be its canonical problem).
absl::StatusOr<v1::ListModelsResponse> DescribeModels(const ScenarioCodecs& models,
                                                      absl::string_view server_version);

}  // namespace rbplan::server

#endif  // RBPLAN_WIRE_MODEL_DESCRIPTIONS_H_
