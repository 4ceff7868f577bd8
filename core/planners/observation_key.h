#ifndef RBPLAN_CORE_PLANNERS_OBSERVATION_KEY_H_
#define RBPLAN_CORE_PLANNERS_OBSERVATION_KEY_H_

// POMCP and RB-POMCP branch on observations, which here are continuous: a
// history's child is keyed by the observation rounded component by
// component to a grid of `resolution` (in the observation's units),
// key_i = round(o_i / resolution). Angles are rounded like any other
// component: a bearing near ±π can fall in either of two keys, which only
// splits a branch that could have been shared.

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/models/rb_model.h"

namespace rbplan {
namespace planner_internal {

class ObservationKeyer {
 public:
  ObservationKeyer(int observation_dim, double resolution)
      : inverse_resolution_(1.0 / resolution), key_(static_cast<size_t>(observation_dim)) {}

  // Computes the key of `observation` into key() and hash().
  void Compute(const ObservationVector& observation) {
    // Rounded values beyond ±2^62 are clamped (only absurd observations get
    // there), and NaN maps to one key of its own.
    constexpr double kLimit = 4611686018427387904.0;  // 2^62
    uint64_t hash = 0x9E3779B97F4A7C15ULL;
    for (size_t i = 0; i < key_.size(); ++i) {
      const double scaled = std::nearbyint(observation(static_cast<int>(i)) * inverse_resolution_);
      int64_t value;
      if (std::isnan(scaled)) {
        value = std::numeric_limits<int64_t>::min();
      } else if (scaled >= kLimit) {
        value = static_cast<int64_t>(kLimit);
      } else if (scaled <= -kLimit) {
        value = -static_cast<int64_t>(kLimit);
      } else {
        value = static_cast<int64_t>(scaled);
      }
      key_[i] = value;
      hash = Mix(hash ^ static_cast<uint64_t>(value));
    }
    hash_ = hash;
  }

  const int64_t* key() const { return key_.data(); }
  uint64_t hash() const { return hash_; }

 private:
  static uint64_t Mix(uint64_t z) {  // splitmix64's finalizer
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }

  double inverse_resolution_;
  std::vector<int64_t> key_;
  uint64_t hash_ = 0;
};

}  // namespace planner_internal
}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_OBSERVATION_KEY_H_
