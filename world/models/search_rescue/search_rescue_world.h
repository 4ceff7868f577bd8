#ifndef RBPLAN_WORLD_MODELS_SEARCH_RESCUE_SEARCH_RESCUE_WORLD_H_
#define RBPLAN_WORLD_MODELS_SEARCH_RESCUE_SEARCH_RESCUE_WORLD_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "core/math/rng.h"
#include "core/models/search_rescue/search_rescue_model.h"
#include "world/world.h"

namespace rbplan::sim {

// The true world of a search-and-rescue scenario (docs/SEARCH_AND_RESCUE.md):
// the start state drawn from the priors (pose, landmark positions, victims),
// then per step the transition and the observation, in that order, from one
// generator seeded with `seed`. An observation is the agent's flat form
// (FlattenObservation); the episode ends with kGoal on the scan that finds
// the last victim, or at the step limit.
class SearchRescueWorld final : public TrueWorld {
 public:
  static absl::StatusOr<SearchRescueWorld> Create(const SearchRescueOptions& options,
                                                  uint64_t seed);

  absl::StatusOr<WorldStep> Step(int action) override;

  const SearchRescueModel& model() const { return *model_; }
  const SearchRescueState& state() const { return state_; }
  int num_actions() const override { return model_->num_actions(); }
  // (x, y, θ wrapped, l_1x, l_1y, …, e_1, …, e_N): the belief's order.
  std::vector<double> true_state() const override;
  int max_steps() const override { return model_->max_steps(); }
  int steps() const override { return steps_; }
  EpisodeOutcome outcome() const override { return outcome_; }
  double discounted_return() const override { return discounted_return_; }
  double undiscounted_return() const override { return undiscounted_return_; }
  // An optimistic bound from the start state, knowing it: the greedy tour of
  // the rooms with the noise at its mean, each victim found at its first scan
  // (SarHeuristicValue of the true state).
  double upper_bound() const override { return upper_bound_; }
  // The landmarks' true positions, victims and visited flags.
  std::vector<TrueLandmark> true_landmarks() const override;
  // Victims found so far, and in all.
  int victims_found() const;
  int victims() const;

 private:
  SearchRescueWorld(std::shared_ptr<const SearchRescueModel> model, uint64_t seed);

  std::shared_ptr<const SearchRescueModel> model_;
  Rng rng_;
  SearchRescueState state_;
  int steps_ = 0;
  EpisodeOutcome outcome_ = EpisodeOutcome::kRunning;
  double discount_weight_ = 1.0;
  double discounted_return_ = 0.0;
  double undiscounted_return_ = 0.0;
  double upper_bound_ = 0.0;
};

// The world of a search-and-rescue scenario, for WorldFactories.
absl::StatusOr<std::unique_ptr<TrueWorld>> MakeSearchRescueWorld(const Scenario& scenario,
                                                                 uint64_t seed);

}  // namespace rbplan::sim

#endif  // RBPLAN_WORLD_MODELS_SEARCH_RESCUE_SEARCH_RESCUE_WORLD_H_
