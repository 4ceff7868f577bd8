#ifndef RBPLAN_WIRE_MODELS_PLUGIN_PLUGIN_CODEC_H_
#define RBPLAN_WIRE_MODELS_PLUGIN_PLUGIN_CODEC_H_

// A plug-in model on the wire (docs/MODELS.md): a NamedScenario whose
// `model` is the family's name and whose `parameters` Struct carries numbers
// by parameter name. The family checks them (names, bounds, whole numbers),
// then the plug-in (what only the values together can violate).

#include <memory>
#include <string>
#include <vector>

#include "core/plugin/plugin_model.h"
#include "wire/scenario_codec.h"

namespace rbplan::server {

class PluginCodec final : public ScenarioCodec {
 public:
  explicit PluginCodec(std::shared_ptr<const PluginModelFamily> family)
      : family_(std::move(family)) {}
  const std::string& model_name() const override { return family_->name(); }
  const std::string& description() const override { return family_->description(); }
  // The family's schema, as the plug-in declares it.
  std::vector<v1::ModelParameter> parameters() const override;
  std::string source() const override { return "plug-in"; }
  std::string version() const override { return family_->version(); }
  v1::SessionConfig::ScenarioCase scenario_case() const override {
    return v1::SessionConfig::kNamed;
  }
  absl::StatusOr<std::shared_ptr<const Scenario>> FromProto(
      const v1::SessionConfig& config, const FieldPath& path) const override;
  // Every parameter's value in force, so that Session.config replays it.
  void ToProto(const Scenario& scenario, v1::SessionConfig* out) const override;

 private:
  std::shared_ptr<const PluginModelFamily> family_;
};

// `base` (e.g. ScenarioCodecs::BuiltIn()) and a PluginCodec for each of
// `families`. ALREADY_EXISTS naming the model when a plug-in takes a name
// `base` serves.
absl::StatusOr<ScenarioCodecs> WithPluginModels(
    const ScenarioCodecs& base,
    const std::vector<std::shared_ptr<const PluginModelFamily>>& families);

}  // namespace rbplan::server

#endif  // RBPLAN_WIRE_MODELS_PLUGIN_PLUGIN_CODEC_H_
