#ifndef RBPLAN_TESTS_INTEGRATION_TEST_WORLD_H_
#define RBPLAN_TESTS_INTEGRATION_TEST_WORLD_H_

#include <cstdint>
#include <vector>

#include "core/math/rng.h"
#include "core/models/localization/localization_model.h"

namespace rbplan::testing {

// A true trajectory of the canonical scenario and the observations it gives,
// for feeding a session real data (the simulator's job, in miniature).
class TestWorld {
 public:
  explicit TestWorld(uint64_t seed, const LocalizationOptions& options = LocalizationOptions())
      : model_(*LocalizationModel::Create(options)),
        rng_(seed),
        state_(model_.SampleInitialState(rng_)) {}

  // Applies `action` to the true state and returns the observation after it.
  std::vector<double> Step(int action) {
    state_ = model_.SampleTransition(state_, action, rng_);
    const ObservationVector o = model_.SampleObservation(state_, rng_);
    return std::vector<double>(o.data(), o.data() + o.size());
  }

  int observation_dim() const { return model_.observation_dim(); }
  // The true state (ξ, η, θ), θ unwrapped as the model carries it.
  const LocalizationModel::State& state() const { return state_; }

 private:
  LocalizationModel model_;
  Rng rng_;
  LocalizationModel::State state_;
};

}  // namespace rbplan::testing

#endif  // RBPLAN_TESTS_INTEGRATION_TEST_WORLD_H_
