#include "core/models/localization/localization_scenario.h"

#include <utility>

#include "core/agent/model_agent.h"

namespace rbplan {

const std::string& LocalizationScenario::kModelName() {
  static const std::string* const name = new std::string("localization");
  return *name;
}

int64_t LocalizationScenario::BytesPerParticle(FilterKind kind) const {
  return ModelBytesPerParticle<LocalizationModel>(kind);
}

std::string LocalizationScenario::ModelTableKey() const {
  return LocalizationModel::CostToGoKey(options_);
}

absl::StatusOr<std::unique_ptr<PlanningAgent>> LocalizationScenario::CreateAgent(
    const AgentConfig& config, const AgentCaches& caches) const {
  // The map's cost-to-go field, solved once for all the sessions on it.
  std::shared_ptr<const CostToGoField> field;
  if (caches.tables != nullptr) {
    field = caches.tables->GetOrBuild<CostToGoField>(
        ModelTableKey(), [this] { return LocalizationModel::SolveCostToGo(options_); });
  }
  absl::StatusOr<LocalizationModel> model = LocalizationModel::Create(options_, std::move(field));
  if (!model.ok()) return model.status();
  return CreateModelAgent(std::make_shared<const LocalizationModel>(*std::move(model)), config,
                          caches.rules);
}

std::shared_ptr<const Scenario> MakeLocalizationScenario(LocalizationOptions options) {
  return std::make_shared<const LocalizationScenario>(std::move(options));
}

const LocalizationOptions* LocalizationOptionsOf(const Scenario& scenario) {
  const auto* localization = dynamic_cast<const LocalizationScenario*>(&scenario);
  return localization == nullptr ? nullptr : &localization->options();
}

ActionInfo DescribeAction(const LocalizationModel& model, int index) {
  const LocalizationAction& a = model.action(index);
  return ActionInfo{a.name, {a.speed, a.turn_rate}};
}

std::shared_ptr<const Scenario> CanonicalScenario() {
  // One immutable instance shared by every default AgentConfig.
  static const std::shared_ptr<const Scenario>* const canonical =
      new std::shared_ptr<const Scenario>(MakeLocalizationScenario());
  return *canonical;
}

}  // namespace rbplan
