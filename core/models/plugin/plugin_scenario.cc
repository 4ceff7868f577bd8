#include "core/models/plugin/plugin_scenario.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "core/agent/agent_caches.h"
#include "core/models/plugin/plugin_agents.h"
#include "core/models/plugin/plugin_rb_model.h"
#include "core/planners/planner_options.h"

namespace rbplan {

absl::Status PluginScenario::ValidateAgentConfig(const AgentConfig& config) const {
  const PluginModelFamily& family = model_->family();
  const PlannerOptions& planner = config.planner;
  // Without a leaf value, the heuristic leaf (the default) is worth 0, as
  // docs/MODELS.md says: the same as the zero leaf. A rollout policy cannot
  // be stood in for that way (the random one needs the search's stream), so
  // asking for one the plug-in lacks is refused.
  // The rollout policy matters only where rollouts value the leaves.
  if (planner.leaf_value == LeafValueKind::kRollout &&
      planner.rollout_policy != RolloutPolicyKind::kRandom && !family.has_rollout_policy()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "planner.rollout_policy: ", RolloutPolicyName(planner.rollout_policy),
        " needs the model's rollout policy, and plug-in \"", family.name(),
        "\" has none; use random"));
  }
  return absl::OkStatus();
}

namespace {

// A rung of the ladder, as a value to dispatch on.
template <int MaxPi, int MaxAlpha>
struct PluginRung {
  static constexpr int kMaxPi = MaxPi;
  static constexpr int kMaxAlpha = MaxAlpha;
};

// The first rung of RBPLAN_PLUGIN_CAPACITY_RUNGS that holds `shape` gets
// `f(rung's capacities)`; the last rung is the ABI's bounds, which
// PluginModelFamily::Create has checked, so one always does.
template <typename Function>
auto OnSmallestRung(const rbplan_model_shape& shape, Function&& f) {
#define RBPLAN_TRY_PLUGIN_RUNG(P, A) \
  if (BoundedPluginRbModel<P, A>::Fits(shape)) return f(PluginRung<P, A>{});
  RBPLAN_PLUGIN_CAPACITY_RUNGS(RBPLAN_TRY_PLUGIN_RUNG)
#undef RBPLAN_TRY_PLUGIN_RUNG
  return f(PluginRung<RBPLAN_MODEL_MAX_SAMPLED_DIM, RBPLAN_MODEL_MAX_ANALYTIC_DIM>{});
}

}  // namespace

int64_t PluginScenario::BytesPerParticle(FilterKind kind) const {
  return OnSmallestRung(model_->shape(), [kind](auto rung) {
    return BoundedPluginBytesPerParticle<decltype(rung)::kMaxPi, decltype(rung)::kMaxAlpha>(kind);
  });
}

absl::StatusOr<std::unique_ptr<PlanningAgent>> PluginScenario::CreateAgent(
    const AgentConfig& config, const AgentCaches& caches) const {
  if (absl::Status status = ValidateAgentConfig(config); !status.ok()) return status;
  return OnSmallestRung(model_->shape(), [&](auto rung) {
    return CreateBoundedPluginAgent<decltype(rung)::kMaxPi, decltype(rung)::kMaxAlpha>(
        model_, config, caches.rules);
  });
}

const PluginScenario* PluginScenarioOf(const Scenario& scenario) {
  return dynamic_cast<const PluginScenario*>(&scenario);
}

}  // namespace rbplan
