#ifndef RBPLAN_CLIENT_CLI_OUTPUT_H_
#define RBPLAN_CLIENT_CLI_OUTPUT_H_

// How the rbplan CLI prints what the server returned: proto3 JSON for scripts
// (--output=json), short aligned text for people (--output=text).

#include <google/protobuf/message.h>

#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "rbplan/v1/planning_service.pb.h"

namespace rbplan::client::cli {

enum class OutputFormat { kText, kJson };
absl::StatusOr<OutputFormat> ParseOutputFormat(absl::string_view text);

// Canonical proto3 JSON (lowerCamelCase names, enums by name, 64-bit integers
// as strings) with every field printed, zeros included: a script reading
// "step" must find it on a fresh session too.
absl::StatusOr<std::string> ToJson(const google::protobuf::Message& message);

std::string SessionText(const rbplan::v1::Session& session);
std::string SessionListText(const rbplan::v1::ListSessionsResponse& list);
// One row per model (name, SessionConfig field, state and observation sizes,
// source, version, actions) with its description under it.
std::string ModelListText(const rbplan::v1::ListModelsResponse& list);
std::string UpdateText(const rbplan::v1::UpdateBeliefResponse& update);
std::string PlanText(const rbplan::v1::PlanResponse& plan);
std::string BeliefText(const rbplan::v1::Belief& belief);

}  // namespace rbplan::client::cli

#endif  // RBPLAN_CLIENT_CLI_OUTPUT_H_
