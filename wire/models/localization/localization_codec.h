#ifndef RBPLAN_WIRE_MODELS_LOCALIZATION_LOCALIZATION_CODEC_H_
#define RBPLAN_WIRE_MODELS_LOCALIZATION_LOCALIZATION_CODEC_H_

// The localization model on the wire: SessionConfig.localization
// (rbplan.v1.LocalizationScenario) both ways (wire/scenario_codec.h).

#include <memory>
#include <string>

#include "core/models/localization/localization_model.h"
#include "rbplan/v1/scenario.pb.h"
#include "wire/scenario_codec.h"

namespace rbplan::server {

class LocalizationCodec final : public ScenarioCodec {
 public:
  const std::string& model_name() const override;
  const std::string& description() const override;
  v1::SessionConfig::ScenarioCase scenario_case() const override {
    return v1::SessionConfig::kLocalization;
  }
  absl::StatusOr<std::shared_ptr<const Scenario>> FromProto(const v1::SessionConfig& config,
                                                            const FieldPath& path) const override;
  void ToProto(const Scenario& scenario, v1::SessionConfig* out) const override;
};

// The message for `options`, every field set.
v1::LocalizationScenario LocalizationToProto(const LocalizationOptions& options);
// `in` on top of *out (unset fields keep its values). INVALID_ARGUMENT naming
// the field under `path`; range checks are LocalizationOptions::Validate's.
absl::Status ReadLocalization(const v1::LocalizationScenario& in, const FieldPath& path,
                              LocalizationOptions* out);

}  // namespace rbplan::server

#endif  // RBPLAN_WIRE_MODELS_LOCALIZATION_LOCALIZATION_CODEC_H_
