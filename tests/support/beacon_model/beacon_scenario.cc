#include "tests/support/beacon_model/beacon_scenario.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "core/agent/model_agent.h"
#include "wire/models/localization/localization_codec.h"
#include "world/models/localization/localization_world.h"

namespace rbplan::testing {
namespace {

// BeaconOptions' fields by their Struct names, for both directions.
struct NumberField {
  const char* name;
  double BeaconOptions::*member;
};
constexpr NumberField kNumberFields[] = {
    {"start", &BeaconOptions::start},
    {"start_stddev", &BeaconOptions::start_stddev},
    {"beacon_mean", &BeaconOptions::beacon_mean},
    {"beacon_variance", &BeaconOptions::beacon_variance},
    {"offset_noise_variance", &BeaconOptions::offset_noise_variance},
    {"step", &BeaconOptions::step},
    {"control_noise_stddev", &BeaconOptions::control_noise_stddev},
    {"radius", &BeaconOptions::radius},
    {"goal_reward", &BeaconOptions::goal_reward},
    {"step_cost", &BeaconOptions::step_cost},
    {"discount", &BeaconOptions::discount},
};

}  // namespace

const std::string& BeaconScenario::kModelName() {
  static const std::string* const name = new std::string("beacon");
  return *name;
}

int64_t BeaconScenario::BytesPerParticle(FilterKind kind) const {
  return ModelBytesPerParticle<BeaconModel>(kind);
}

absl::StatusOr<std::unique_ptr<PlanningAgent>> BeaconScenario::CreateAgent(
    const AgentConfig& config, const AgentCaches& caches) const {
  return CreateModelAgent(std::make_shared<const BeaconModel>(options_), config, caches.rules);
}

ActionInfo DescribeAction(const BeaconModel& model, int index) {
  static const char* const kNames[] = {"left", "stay", "right"};
  return ActionInfo{kNames[index], {model.Move(index)}};
}

const std::string& BeaconCodec::description() const {
  static const std::string* const description =
      new std::string("A test model: find a beacon on a line by noisy offsets to it");
  return *description;
}

absl::StatusOr<std::shared_ptr<const Scenario>> BeaconCodec::FromProto(
    const v1::SessionConfig& config, const server::FieldPath& path) const {
  BeaconOptions options;
  for (const auto& [key, value] : config.named().parameters().fields()) {
    const server::FieldPath field = path / key;
    if (value.kind_case() != google::protobuf::Value::kNumberValue) {
      return field.Invalid("must be a number");
    }
    if (key == "max_steps") {
      options.max_steps = static_cast<int>(value.number_value());
      continue;
    }
    bool known = false;
    for (const NumberField& number : kNumberFields) {
      if (key != number.name) continue;
      options.*number.member = value.number_value();
      known = true;
    }
    if (!known) return field.Invalid("not a parameter of the beacon model");
  }
  return std::shared_ptr<const Scenario>(std::make_shared<BeaconScenario>(options));
}

void BeaconCodec::ToProto(const Scenario& scenario, v1::SessionConfig* out) const {
  const auto& beacon = dynamic_cast<const BeaconScenario&>(scenario);
  v1::NamedScenario* named = out->mutable_named();
  named->set_model(model_name());
  auto& fields = *named->mutable_parameters()->mutable_fields();
  for (const NumberField& number : kNumberFields) {
    fields[number.name].set_number_value(beacon.options().*number.member);
  }
  fields["max_steps"].set_number_value(beacon.options().max_steps);
}

BeaconWorld::BeaconWorld(const BeaconOptions& options, uint64_t seed)
    : model_(options), rng_(seed) {
  state_ = model_.SampleInitialState(rng_);
  upper_bound_ = model_.HeuristicValue(BeaconModel::PiPart(state_), BeaconModel::AlphaPart(state_));
}

absl::StatusOr<sim::WorldStep> BeaconWorld::Step(int action) {
  if (done()) return absl::FailedPreconditionError("the episode has ended");
  if (action < 0 || action >= model_.num_actions()) {
    return absl::InvalidArgumentError(absl::StrCat("action: ", action, " is not in [0, 3)"));
  }
  state_ = model_.SampleTransition(state_, action, rng_);
  const ObservationVector z = model_.SampleObservation(state_, rng_);
  const StepOutcome outcome =
      model_.EvaluateStep(BeaconModel::PiPart(state_), BeaconModel::AlphaPart(state_), action);
  ++steps_;
  discounted_return_ += weight_ * outcome.reward;
  undiscounted_return_ += outcome.reward;
  weight_ *= model_.discount();
  sim::WorldStep step;
  step.observation = {z(0)};
  step.reward = outcome.reward;
  if (outcome.terminal) {
    step.outcome = sim::EpisodeOutcome::kGoal;
  } else if (steps_ >= model_.max_steps()) {
    step.outcome = sim::EpisodeOutcome::kStepLimit;
  }
  outcome_ = step.outcome;
  return step;
}

absl::StatusOr<std::unique_ptr<sim::TrueWorld>> MakeBeaconWorld(const Scenario& scenario,
                                                                uint64_t seed) {
  const auto* beacon = dynamic_cast<const BeaconScenario*>(&scenario);
  if (beacon == nullptr) return absl::InvalidArgumentError("scenario: not a beacon scenario");
  return std::unique_ptr<sim::TrueWorld>(std::make_unique<BeaconWorld>(beacon->options(), seed));
}

server::ScenarioCodecs CodecsWithBeacon() {
  server::ScenarioCodecs codecs;
  codecs.Add(std::make_shared<server::LocalizationCodec>()).IgnoreError();
  codecs.Add(std::make_shared<BeaconCodec>()).IgnoreError();
  return codecs;
}

sim::WorldFactories WorldsWithBeacon() {
  sim::WorldFactories worlds;
  worlds.Add("localization", sim::MakeLocalizationWorld).IgnoreError();
  worlds.Add(BeaconScenario::kModelName(), MakeBeaconWorld).IgnoreError();
  return worlds;
}

}  // namespace rbplan::testing
