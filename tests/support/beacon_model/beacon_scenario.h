#ifndef RBPLAN_TESTS_SUPPORT_BEACON_MODEL_BEACON_SCENARIO_H_
#define RBPLAN_TESTS_SUPPORT_BEACON_MODEL_BEACON_SCENARIO_H_

// The beacon model's module of each layer (docs/ARCHITECTURE.md, Adding a
// model): its Scenario (core), its ScenarioCodec (wire: a NamedScenario
// "beacon" whose Struct carries BeaconOptions' fields by name) and its
// TrueWorld (world). A test registers them beside the built-in models.

#include <memory>
#include <string>
#include <vector>

#include "core/agent/planning_agent.h"
#include "core/agent/scenario.h"
#include "tests/support/beacon_model/beacon_model.h"
#include "wire/scenario_codec.h"
#include "world/world.h"

namespace rbplan::testing {

class BeaconScenario final : public Scenario {
 public:
  static const std::string& kModelName();  // "beacon"
  explicit BeaconScenario(BeaconOptions options) : options_(options) {}
  const BeaconOptions& options() const { return options_; }

  const std::string& model_name() const override { return kModelName(); }
  absl::Status Validate() const override { return options_.Validate(); }
  int analytic_dim() const override { return BeaconModel::kAlphaDim; }
  int max_steps() const override { return options_.max_steps; }
  int64_t BytesPerParticle(FilterKind kind) const override;
  absl::StatusOr<std::unique_ptr<PlanningAgent>> CreateAgent(
      const AgentConfig& config, const AgentCaches& caches) const override;

 private:
  BeaconOptions options_;
};

ActionInfo DescribeAction(const BeaconModel& model, int index);

class BeaconCodec final : public server::ScenarioCodec {
 public:
  const std::string& model_name() const override { return BeaconScenario::kModelName(); }
  const std::string& description() const override;
  v1::SessionConfig::ScenarioCase scenario_case() const override {
    return v1::SessionConfig::kNamed;
  }
  absl::StatusOr<std::shared_ptr<const Scenario>> FromProto(
      const v1::SessionConfig& config, const server::FieldPath& path) const override;
  void ToProto(const Scenario& scenario, v1::SessionConfig* out) const override;
};

// The true beacon world: the start state drawn from the seed, then per step
// the transition and the observation.
class BeaconWorld final : public sim::TrueWorld {
 public:
  BeaconWorld(const BeaconOptions& options, uint64_t seed);
  absl::StatusOr<sim::WorldStep> Step(int action) override;
  int num_actions() const override { return model_.num_actions(); }
  std::vector<double> true_state() const override { return {state_(0), state_(1)}; }
  int max_steps() const override { return model_.max_steps(); }
  int steps() const override { return steps_; }
  sim::EpisodeOutcome outcome() const override { return outcome_; }
  double discounted_return() const override { return discounted_return_; }
  double undiscounted_return() const override { return undiscounted_return_; }
  double upper_bound() const override { return upper_bound_; }

 private:
  BeaconModel model_;
  Rng rng_;
  BeaconModel::State state_;
  int steps_ = 0;
  sim::EpisodeOutcome outcome_ = sim::EpisodeOutcome::kRunning;
  double weight_ = 1.0;
  double discounted_return_ = 0.0;
  double undiscounted_return_ = 0.0;
  double upper_bound_ = 0.0;
};

absl::StatusOr<std::unique_ptr<sim::TrueWorld>> MakeBeaconWorld(const Scenario& scenario,
                                                                uint64_t seed);

// The built-in models plus the beacon: what a test's server serves.
server::ScenarioCodecs CodecsWithBeacon();
sim::WorldFactories WorldsWithBeacon();

}  // namespace rbplan::testing

#endif  // RBPLAN_TESTS_SUPPORT_BEACON_MODEL_BEACON_SCENARIO_H_
