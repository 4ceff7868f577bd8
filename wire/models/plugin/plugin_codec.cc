#include "wire/models/plugin/plugin_codec.h"

#include <map>

#include "core/models/plugin/plugin_scenario.h"

namespace rbplan::server {

absl::StatusOr<std::shared_ptr<const Scenario>> PluginCodec::FromProto(
    const v1::SessionConfig& config, const FieldPath& path) const {
  const FieldPath parameters = path / "parameters";
  std::map<std::string, double> given;
  for (const auto& [key, value] : config.named().parameters().fields()) {
    if (value.kind_case() != google::protobuf::Value::kNumberValue) {
      return (parameters / key).Invalid("must be a number");
    }
    given[key] = value.number_value();
  }
  absl::StatusOr<std::vector<double>> values = family_->ResolveParameters(given, parameters.str());
  if (!values.ok()) return values.status();
  absl::StatusOr<std::shared_ptr<const PluginModel>> model =
      family_->Create(*values, parameters.str());
  if (!model.ok()) return model.status();
  return std::shared_ptr<const Scenario>(std::make_shared<PluginScenario>(*std::move(model)));
}

void PluginCodec::ToProto(const Scenario& scenario, v1::SessionConfig* out) const {
  const PluginScenario* plugin = PluginScenarioOf(scenario);
  v1::NamedScenario* named = out->mutable_named();
  named->set_model(model_name());
  auto& fields = *named->mutable_parameters()->mutable_fields();
  const std::vector<PluginParameter>& schema = family_->parameters();
  const std::vector<double>& values = plugin->model().parameter_values();
  for (size_t i = 0; i < schema.size(); ++i) fields[schema[i].name].set_number_value(values[i]);
}

}  // namespace rbplan::server
