#ifndef RBPLAN_CORE_MODELS_LOCALIZATION_LOCALIZATION_SCENARIO_H_
#define RBPLAN_CORE_MODELS_LOCALIZATION_LOCALIZATION_SCENARIO_H_

// The localization model's side of the model seam (core/agent/scenario.h):
// its options as a Scenario, its agents, its actions as the service shows
// them (docs/ARCHITECTURE.md, The canonical scenario).

#include <cstdint>
#include <memory>
#include <string>

#include "core/agent/planning_agent.h"
#include "core/agent/scenario.h"
#include "core/models/localization/localization_model.h"

namespace rbplan {

class LocalizationScenario final : public Scenario {
 public:
  static const std::string& kModelName();  // "localization"

  explicit LocalizationScenario(LocalizationOptions options) : options_(std::move(options)) {}

  const LocalizationOptions& options() const { return options_; }

  const std::string& model_name() const override { return kModelName(); }
  absl::Status Validate() const override { return options_.Validate(); }
  int analytic_dim() const override { return LocalizationModel::kAlphaDim; }
  int max_steps() const override { return options_.max_steps; }
  int64_t BytesPerParticle(FilterKind kind) const override;
  int64_t ModelBytes() const override { return LocalizationModel::CostToGoBytes(options_); }
  // The cost-to-go field's inputs (LocalizationModel::CostToGoKey).
  std::string ModelTableKey() const override;
  absl::StatusOr<std::unique_ptr<PlanningAgent>> CreateAgent(
      const AgentConfig& config, const AgentCaches& caches) const override;

 private:
  LocalizationOptions options_;
};

std::shared_ptr<const Scenario> MakeLocalizationScenario(LocalizationOptions options = {});

// The localization options of `scenario`, or null when it is another
// model's.
const LocalizationOptions* LocalizationOptionsOf(const Scenario& scenario);
inline const LocalizationOptions* LocalizationOptionsOf(const AgentConfig& config) {
  return config.scenario == nullptr ? nullptr : LocalizationOptionsOf(*config.scenario);
}

// An action as PlanningAgent::action shows it: its name and (speed, turn
// rate). Found by CreateModelAgent's agents through argument-dependent
// lookup.
ActionInfo DescribeAction(const LocalizationModel& model, int index);

}  // namespace rbplan

#endif  // RBPLAN_CORE_MODELS_LOCALIZATION_LOCALIZATION_SCENARIO_H_
