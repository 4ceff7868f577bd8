#ifndef RBPLAN_SIM_WORLD_H_
#define RBPLAN_SIM_WORLD_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/math/rng.h"
#include "core/models/localization_model.h"

namespace rbplan::sim {

enum class EpisodeOutcome { kRunning, kGoal, kObstacle, kStepLimit };
std::string EpisodeOutcomeName(EpisodeOutcome outcome);  // "running", "goal", ...

// What the world returns for one action.
struct WorldStep {
  std::vector<double> observation;  // the model's documented order
  double reward = 0.0;
  EpisodeOutcome outcome = EpisodeOutcome::kRunning;
};

// The true world of a scenario: it holds the true state, steps it with the
// model's own noise and produces observations (DESIGN §4.3). The same seed
// gives the same trajectory as the core model stepped by hand with
// Rng(seed): the start state is drawn first, then per step the transition and
// the observation, in that order.
class LocalizationWorld {
 public:
  static absl::StatusOr<LocalizationWorld> Create(const LocalizationOptions& scenario,
                                                  uint64_t seed);

  // INVALID_ARGUMENT for an unknown action or an episode that has ended.
  absl::StatusOr<WorldStep> Step(int action);

  const LocalizationModel& model() const { return *model_; }
  const LocalizationModel::State& state() const { return state_; }
  int steps() const { return steps_; }
  EpisodeOutcome outcome() const { return outcome_; }
  bool done() const { return outcome_ != EpisodeOutcome::kRunning; }
  double discounted_return() const { return discounted_return_; }
  double undiscounted_return() const { return undiscounted_return_; }
  // The paper's theoretical upper bound from this episode's start state.
  double upper_bound() const { return upper_bound_; }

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

}  // namespace rbplan::sim

#endif  // RBPLAN_SIM_WORLD_H_
