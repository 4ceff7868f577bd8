#include "wire/models/plugin/plugin_codec.h"

#include <map>
#include <utility>

#include "absl/strings/str_cat.h"
#include "core/models/plugin/plugin_scenario.h"

namespace rbplan::server {

std::vector<v1::ModelParameter> PluginCodec::parameters() const {
  std::vector<v1::ModelParameter> out;
  for (const PluginParameter& parameter : family_->parameters()) {
    v1::ModelParameter& described = out.emplace_back();
    described.set_name(parameter.name);
    described.set_description(parameter.description);
    described.set_default_value(parameter.default_value);
    described.set_minimum(parameter.minimum);
    described.set_maximum(parameter.maximum);
    described.set_integer(parameter.integer);
  }
  return out;
}

absl::StatusOr<std::shared_ptr<const Scenario>> PluginCodec::FromProto(
    const v1::SessionConfig& config, const FieldPath& path) const {
  // `path` is the Struct's own ("session_config.named.parameters"): the
  // config conversion names a named model's fields under it.
  const FieldPath& parameters = path;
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

absl::StatusOr<ScenarioCodecs> WithPluginModels(
    const ScenarioCodecs& base,
    const std::vector<std::shared_ptr<const PluginModelFamily>>& families) {
  ScenarioCodecs codecs = base;
  for (const std::shared_ptr<const PluginModelFamily>& family : families) {
    if (absl::Status status = codecs.Add(std::make_shared<PluginCodec>(family)); !status.ok()) {
      return absl::AlreadyExistsError(absl::StrCat("plug-in ", family->origin(), ": model \"",
                                                   family->name(), "\" is served already"));
    }
  }
  return codecs;
}

}  // namespace rbplan::server
