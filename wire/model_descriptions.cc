#include "wire/model_descriptions.h"

#include <memory>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/agent/scenario_shape.h"
#include "wire/field_path.h"

namespace rbplan::server {
namespace {

// The SessionConfig that selects `codec`'s model with nothing else set: its
// default scenario.
v1::SessionConfig DefaultScenarioConfig(const ScenarioCodec& codec) {
  v1::SessionConfig config;
  if (codec.scenario_case() == v1::SessionConfig::kNamed) {
    config.mutable_named()->set_model(codec.model_name());
    return config;
  }
  // The case's message, empty: by reflection, so that a model added with a
  // message of its own needs no line here.
  const google::protobuf::FieldDescriptor* field =
      v1::SessionConfig::descriptor()->FindFieldByNumber(codec.scenario_case());
  config.GetReflection()->MutableMessage(&config, field);
  return config;
}

}  // namespace

absl::StatusOr<v1::ListModelsResponse> DescribeModels(const ScenarioCodecs& models,
                                                      absl::string_view server_version) {
  v1::ListModelsResponse response;
  for (const std::string& name : models.ModelNames()) {
    const ScenarioCodec& codec = *models.ForModel(name);
    const std::string scenario_field =
        v1::SessionConfig::descriptor()->FindFieldByNumber(codec.scenario_case())->name();
    const v1::SessionConfig config = DefaultScenarioConfig(codec);
    absl::StatusOr<std::shared_ptr<const Scenario>> scenario =
        codec.FromProto(config, FieldPath("session_config") / scenario_field);
    absl::StatusOr<ScenarioShape> shape =
        scenario.ok() ? DescribeScenarioShape(*std::move(scenario)) : scenario.status();
    if (!shape.ok()) {
      return absl::Status(
          shape.status().code(),
          absl::StrCat("model \"", name, "\": its default scenario: ", shape.status().message()));
    }
    v1::ModelDescription* model = response.add_models();
    model->set_name(name);
    const std::string version = codec.version();
    model->set_version(version.empty() ? std::string(server_version) : version);
    model->set_source(codec.source());
    model->set_scenario_field(scenario_field);
    model->set_description(codec.description());
    model->set_sampled_state_dim(shape->sampled_state_dim);
    model->set_analytic_state_dim(shape->analytic_state_dim);
    model->set_observation_dim(shape->observation_dim);
    for (std::string& action : shape->action_names) model->add_action_names(std::move(action));
    for (v1::ModelParameter& parameter : codec.parameters()) {
      *model->add_parameters() = std::move(parameter);
    }
  }
  return response;
}

}  // namespace rbplan::server
