#include "world/models/localization/localization_world.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "core/models/localization/localization_scenario.h"

namespace rbplan::sim {

absl::StatusOr<LocalizationWorld> LocalizationWorld::Create(const LocalizationOptions& scenario,
                                                            uint64_t seed) {
  absl::StatusOr<LocalizationModel> model = LocalizationModel::Create(scenario);
  if (!model.ok()) return model.status();
  return LocalizationWorld(std::make_shared<const LocalizationModel>(*std::move(model)), seed);
}

LocalizationWorld::LocalizationWorld(std::shared_ptr<const LocalizationModel> model, uint64_t seed)
    : model_(std::move(model)), rng_(seed) {
  state_ = model_->SampleInitialState(rng_);
  upper_bound_ = model_->TheoreticalUpperBound(state_);
}

absl::StatusOr<WorldStep> LocalizationWorld::Step(int action) {
  if (done()) {
    return absl::FailedPreconditionError(
        absl::StrCat("the episode has ended (", EpisodeOutcomeName(outcome_), ")"));
  }
  if (action < 0 || action >= model_->num_actions()) {
    return absl::InvalidArgumentError(
        absl::StrCat("action: ", action, " is not in [0, ", model_->num_actions(), ")"));
  }
  state_ = model_->SampleTransition(state_, action, rng_);
  const ObservationVector observation = model_->SampleObservation(state_, rng_);
  const StepOutcome outcome = model_->EvaluateStep(LocalizationModel::PiPart(state_),
                                                   LocalizationModel::AlphaPart(state_), action);
  ++steps_;
  discounted_return_ += discount_weight_ * outcome.reward;
  undiscounted_return_ += outcome.reward;
  discount_weight_ *= model_->discount();

  WorldStep step;
  step.observation.assign(observation.data(), observation.data() + observation.size());
  step.reward = outcome.reward;
  if (outcome.terminal) {
    // Which disc ended it (EvaluateStep tests the obstacles first).
    step.outcome = model_->options().InObstacle(LocalizationModel::AlphaPart(state_))
                       ? EpisodeOutcome::kObstacle
                       : EpisodeOutcome::kGoal;
  } else if (steps_ >= model_->max_steps()) {
    step.outcome = EpisodeOutcome::kStepLimit;
  }
  outcome_ = step.outcome;
  return step;
}

absl::StatusOr<std::unique_ptr<TrueWorld>> MakeLocalizationWorld(const Scenario& scenario,
                                                                 uint64_t seed) {
  const LocalizationOptions* options = LocalizationOptionsOf(scenario);
  if (options == nullptr) {
    return absl::InvalidArgumentError(absl::StrCat("scenario: a localization world cannot run a \"",
                                                   scenario.model_name(), "\" scenario"));
  }
  absl::StatusOr<LocalizationWorld> world = LocalizationWorld::Create(*options, seed);
  if (!world.ok()) return world.status();
  return std::unique_ptr<TrueWorld>(std::make_unique<LocalizationWorld>(*std::move(world)));
}

}  // namespace rbplan::sim
