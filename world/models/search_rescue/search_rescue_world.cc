#include "world/models/search_rescue/search_rescue_world.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "core/math/angles.h"
#include "core/models/search_rescue/search_rescue_particles.h"
#include "core/models/search_rescue/search_rescue_scenario.h"

namespace rbplan::sim {

absl::StatusOr<SearchRescueWorld> SearchRescueWorld::Create(const SearchRescueOptions& options,
                                                            uint64_t seed) {
  absl::StatusOr<SearchRescueModel> model = SearchRescueModel::Create(options);
  if (!model.ok()) return model.status();
  return SearchRescueWorld(std::make_shared<const SearchRescueModel>(*std::move(model)), seed);
}

SearchRescueWorld::SearchRescueWorld(std::shared_ptr<const SearchRescueModel> model,
                                     uint64_t seed)
    : model_(std::move(model)), rng_(seed) {
  state_ = model_->SampleInitialState(rng_);
  SarStateParticle known;
  known.pose = state_.pose;
  known.num_landmarks = model_->num_landmarks();
  for (int n = 0; n < known.num_landmarks; ++n) {
    known.landmarks[n] = state_.landmarks[n];
    known.victims[n] = state_.victims[n];
  }
  upper_bound_ = SarHeuristicValue(*model_, known, /*epsilon=*/0.0);
}

std::vector<double> SearchRescueWorld::true_state() const {
  std::vector<double> out = {state_.pose(0), state_.pose(1), WrapAngle(state_.pose(2))};
  for (const Eigen::Vector2d& landmark : state_.landmarks) {
    out.push_back(landmark(0));
    out.push_back(landmark(1));
  }
  for (char victim : state_.victims) out.push_back(victim ? 1.0 : 0.0);
  return out;
}

std::vector<TrueLandmark> SearchRescueWorld::true_landmarks() const {
  std::vector<TrueLandmark> out;
  out.reserve(state_.landmarks.size());
  for (size_t n = 0; n < state_.landmarks.size(); ++n) {
    out.push_back({state_.landmarks[n](0), state_.landmarks[n](1), state_.victims[n] != 0,
                   state_.visited[n] != 0});
  }
  return out;
}

int SearchRescueWorld::victims_found() const {
  int found = 0;
  for (size_t n = 0; n < state_.victims.size(); ++n) found += state_.victims[n] && state_.visited[n];
  return found;
}

int SearchRescueWorld::victims() const {
  int all = 0;
  for (char victim : state_.victims) all += victim ? 1 : 0;
  return all;
}

absl::StatusOr<WorldStep> SearchRescueWorld::Step(int action) {
  if (done()) {
    return absl::FailedPreconditionError(
        absl::StrCat("the episode has ended (", EpisodeOutcomeName(outcome_), ")"));
  }
  if (action < 0 || action >= model_->num_actions()) {
    return absl::InvalidArgumentError(
        absl::StrCat("action: ", action, " is not in [0, ", model_->num_actions(), ")"));
  }
  const SearchRescueState next = model_->SampleTransition(state_, action, rng_);
  const SearchRescueObservation observation = model_->SampleObservation(next, action, rng_);
  const SearchRescueModel::Outcome outcome = model_->EvaluateStep(state_, action, next);
  state_ = next;
  ++steps_;
  discounted_return_ += discount_weight_ * outcome.reward;
  undiscounted_return_ += outcome.reward;
  discount_weight_ *= model_->discount();
  WorldStep step;
  step.observation = FlattenObservation(observation, model_->num_landmarks());
  step.reward = outcome.reward;
  if (outcome.terminal) {
    step.outcome = EpisodeOutcome::kGoal;
  } else if (steps_ >= model_->max_steps()) {
    step.outcome = EpisodeOutcome::kStepLimit;
  }
  outcome_ = step.outcome;
  return step;
}

absl::StatusOr<std::unique_ptr<TrueWorld>> MakeSearchRescueWorld(const Scenario& scenario,
                                                                 uint64_t seed) {
  const SearchRescueScenario* search_rescue = SearchRescueScenarioOf(scenario);
  if (search_rescue == nullptr) {
    return absl::InvalidArgumentError(absl::StrCat(
        "scenario: a search_rescue world cannot run a \"", scenario.model_name(), "\" scenario"));
  }
  absl::StatusOr<SearchRescueWorld> world = SearchRescueWorld::Create(search_rescue->options(), seed);
  if (!world.ok()) return world.status();
  return std::unique_ptr<TrueWorld>(std::make_unique<SearchRescueWorld>(*std::move(world)));
}

}  // namespace rbplan::sim
