#ifndef RBPLAN_TESTS_CORE_TRAJECTORY_FIXTURE_H_
#define RBPLAN_TESTS_CORE_TRAJECTORY_FIXTURE_H_

#include <vector>

#include "core/math/rng.h"
#include "core/models/rb_model.h"

namespace rbplan::testing {

// A true trajectory of a model under a fixed action sequence: states[k + 1]
// follows actions[k] from states[k], and observations[k] is seen in
// states[k + 1].
template <typename Model>
struct Trajectory {
  std::vector<typename Model::State> states;
  std::vector<int> actions;
  std::vector<ObservationVector> observations;
};

template <typename Model>
Trajectory<Model> SimulateTrajectory(const Model& model, const std::vector<int>& actions,
                                     uint64_t seed) {
  Rng rng(seed);
  Trajectory<Model> trajectory;
  trajectory.actions = actions;
  trajectory.states.push_back(model.SampleInitialState(rng));
  for (int action : actions) {
    trajectory.states.push_back(model.SampleTransition(trajectory.states.back(), action, rng));
    trajectory.observations.push_back(model.SampleObservation(trajectory.states.back(), rng));
  }
  return trajectory;
}

// A plausible drive of the canonical scenario: turn a little, go forward.
inline std::vector<int> CanonicalActionSequence(int steps) {
  const int pattern[] = {0, 4, 0, 0, 5, 0, 2, 0, 0, 3, 0, 1};
  std::vector<int> actions;
  for (int k = 0; k < steps; ++k) actions.push_back(pattern[k % 12]);
  return actions;
}

}  // namespace rbplan::testing

#endif  // RBPLAN_TESTS_CORE_TRAJECTORY_FIXTURE_H_
