#ifndef RBPLAN_WORLD_MODELS_LOCALIZATION_LOCALIZATION_WORLD_H_
#define RBPLAN_WORLD_MODELS_LOCALIZATION_LOCALIZATION_WORLD_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "core/math/angles.h"
#include "core/math/rng.h"
#include "core/models/localization/localization_model.h"
#include "world/world.h"

namespace rbplan::sim {

// The true world of a scenario: it holds the true state, steps it with the
// model's own noise and produces observations (docs/ARCHITECTURE.md, Layers). The same seed
// gives the same trajectory as the core model stepped by hand with
// Rng(seed): the start state is drawn first, then per step the transition and
// the observation, in that order.
class LocalizationWorld final : public TrueWorld {
 public:
  static absl::StatusOr<LocalizationWorld> Create(const LocalizationOptions& scenario,
                                                  uint64_t seed);

  // INVALID_ARGUMENT for an unknown action or an episode that has ended.
  absl::StatusOr<WorldStep> Step(int action) override;

  const LocalizationModel& model() const { return *model_; }
  const LocalizationModel::State& state() const { return state_; }
  int num_actions() const override { return model_->num_actions(); }
  // (ξ, η, θ), θ wrapped.
  std::vector<double> true_state() const override {
    return {state_(0), state_(1), WrapAngle(state_(2))};
  }
  int max_steps() const override { return model_->max_steps(); }
  int steps() const override { return steps_; }
  EpisodeOutcome outcome() const override { return outcome_; }
  double discounted_return() const override { return discounted_return_; }
  double undiscounted_return() const override { return undiscounted_return_; }
  // The paper's theoretical upper bound from this episode's start state.
  double upper_bound() const override { return upper_bound_; }

 private:
  LocalizationWorld(std::shared_ptr<const LocalizationModel> model, uint64_t seed);

  std::shared_ptr<const LocalizationModel> model_;
  Rng rng_;
  LocalizationModel::State state_;
  int steps_ = 0;
  EpisodeOutcome outcome_ = EpisodeOutcome::kRunning;
  double discount_weight_ = 1.0;
  double discounted_return_ = 0.0;
  double undiscounted_return_ = 0.0;
  double upper_bound_ = 0.0;
};

// The world of a localization scenario, for WorldFactories.
absl::StatusOr<std::unique_ptr<TrueWorld>> MakeLocalizationWorld(const Scenario& scenario,
                                                                 uint64_t seed);

}  // namespace rbplan::sim

#endif  // RBPLAN_WORLD_MODELS_LOCALIZATION_LOCALIZATION_WORLD_H_
