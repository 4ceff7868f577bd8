#ifndef RBPLAN_WIRE_SCENARIO_CODEC_H_
#define RBPLAN_WIRE_SCENARIO_CODEC_H_

// The wire layer's side of the model seam (docs/ARCHITECTURE.md, Adding a
// model): how one model's scenario travels in a SessionConfig. Each model's
// module in wire/models/<model>/ defines a ScenarioCodec; ScenarioCodecs is
// the registry the config conversion looks models up in.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/agent/scenario.h"
#include "rbplan/v1/config.pb.h"
#include "rbplan/v1/scenario.pb.h"
#include "wire/field_path.h"

namespace rbplan::server {

class ScenarioCodec {
 public:
  virtual ~ScenarioCodec() = default;

  // The model's name (Scenario::model_name of what FromProto makes).
  virtual const std::string& model_name() const = 0;
  // What the model is, in one line, for the clients that discover the
  // served models (ListModels).
  virtual const std::string& description() const = 0;
  // The NamedScenario.parameters a kNamed model reads, for the same clients.
  // None for a model with a message of its own: that message is its schema.
  virtual std::vector<v1::ModelParameter> parameters() const { return {}; }
  // Where the model comes from (ModelDescription.source): "built-in", or
  // "plug-in" for one loaded at start (docs/MODELS.md).
  virtual std::string source() const { return "built-in"; }
  // The model's own version; empty: the server's (a built-in model's).
  virtual std::string version() const { return {}; }
  // The SessionConfig.scenario case that carries this model: its own
  // message (kLocalization), or kNamed for a model that travels as a
  // NamedScenario under model_name().
  virtual v1::SessionConfig::ScenarioCase scenario_case() const = 0;
  // The scenario `config` carries (its case is scenario_case()), unset
  // fields at the model's defaults. `path` is the scenario field's path
  // ("session_config.localization"); a refusal is INVALID_ARGUMENT naming
  // the field under it. Range checks are the caller's (Scenario::Validate,
  // whose "scenario.<field>" messages it moves under `path`).
  virtual absl::StatusOr<std::shared_ptr<const Scenario>> FromProto(
      const v1::SessionConfig& config, const FieldPath& path) const = 0;
  // `scenario` (this model's) into `out` with every field set, so that
  // Session.config shows the values in force and replays the session.
  virtual void ToProto(const Scenario& scenario, v1::SessionConfig* out) const = 0;
};

// The models a server serves, by name and by SessionConfig case. Immutable
// once built; shared by every session.
class ScenarioCodecs {
 public:
  // The models of this repository: wire/scenario_codecs.cc lists them, one
  // line each.
  static const ScenarioCodecs& BuiltIn();

  ScenarioCodecs() = default;
  // ALREADY_EXISTS when the name, or a case other than kNamed, is taken.
  absl::Status Add(std::shared_ptr<const ScenarioCodec> codec);

  // The codec of what `config` carries: null for an unset scenario (the
  // canonical one) and for a named model not served here.
  const ScenarioCodec* ForConfig(const v1::SessionConfig& config) const;
  const ScenarioCodec* ForModel(const std::string& model_name) const;
  // The served models' names, sorted (for error messages and docs).
  std::vector<std::string> ModelNames() const;

 private:
  std::map<std::string, std::shared_ptr<const ScenarioCodec>> by_name_;
  std::map<int, const ScenarioCodec*> by_case_;
};

}  // namespace rbplan::server

#endif  // RBPLAN_WIRE_SCENARIO_CODEC_H_
