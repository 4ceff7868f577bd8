#ifndef RBPLAN_CORE_PLANNERS_ROOT_BELIEF_H_
#define RBPLAN_CORE_PLANNERS_ROOT_BELIEF_H_

// The belief a plan starts from: validation of what the caller hands in, and
// p ~ b(h) (Algorithm 2, line 3), drawing a particle by its weight.

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/filters/rb_particle.h"
#include "core/math/gaussian.h"
#include "core/math/rng.h"

namespace rbplan {
namespace planner_internal {

// Weights must match the particles, be finite and non-negative, and not all
// be zero; they need not be normalized.
inline absl::Status ValidateBeliefWeights(const std::vector<double>& weights, size_t particles) {
  if (particles == 0) return absl::InvalidArgumentError("belief.particles: must not be empty");
  if (weights.size() != particles) {
    return absl::InvalidArgumentError(absl::StrCat("belief.weights: expected ", particles,
                                                   " weights (one per particle), got ",
                                                   weights.size()));
  }
  double total = 0.0;
  for (size_t i = 0; i < weights.size(); ++i) {
    if (!std::isfinite(weights[i]) || weights[i] < 0.0) {
      return absl::InvalidArgumentError(
          absl::StrCat("belief.weights[", i, "]: must be a finite number >= 0, got ", weights[i]));
    }
    total += weights[i];
  }
  if (!(total > 0.0) || !std::isfinite(total)) {
    return absl::InvalidArgumentError(
        "belief.weights: must have a finite, positive sum (not every weight may be zero)");
  }
  return absl::OkStatus();
}

template <typename Model>
absl::Status ValidateRbParticles(const std::vector<RbParticle<Model>>& particles) {
  for (size_t i = 0; i < particles.size(); ++i) {
    const RbParticle<Model>& p = particles[i];
    if (!p.pi.allFinite() || !p.mean.allFinite() || !p.covariance.allFinite()) {
      return absl::InvalidArgumentError(
          absl::StrCat("belief.particles[", i, "]: s^π, mean and covariance must be finite"));
    }
  }
  return absl::OkStatus();
}

template <typename Model>
absl::Status ValidateStates(const std::vector<typename Model::State>& states) {
  for (size_t i = 0; i < states.size(); ++i) {
    if (!states[i].allFinite()) {
      return absl::InvalidArgumentError(
          absl::StrCat("belief.particles[", i, "]: the state must be finite"));
    }
  }
  return absl::OkStatus();
}

// The sizes of a run-time-sized model's particles (rb_model.h): s^π, the
// mean and the covariance of each of the model's sizes. Always OK for a
// fixed-size model, whose types carry their sizes.
template <typename Model>
absl::Status ValidateRbParticleSizes(const Model& model,
                                     const std::vector<RbParticle<Model>>& particles) {
  const int pi_dim = PiDim(model);
  const int alpha_dim = AlphaDim(model);
  for (size_t i = 0; i < particles.size(); ++i) {
    const RbParticle<Model>& p = particles[i];
    if (p.pi.size() != pi_dim || p.mean.size() != alpha_dim ||
        p.covariance.rows() != alpha_dim || p.covariance.cols() != alpha_dim) {
      return absl::InvalidArgumentError(absl::StrCat(
          "belief.particles[", i, "]: expected s^π of ", pi_dim, " values and a Gaussian over ",
          alpha_dim, ", got ", p.pi.size(), " and ", p.mean.size(), " (", p.covariance.rows(),
          " x ", p.covariance.cols(), ")"));
    }
  }
  return absl::OkStatus();
}

template <typename Model>
absl::Status ValidateStateSizes(const Model& model,
                                const std::vector<typename Model::State>& states) {
  const int state_dim = StateDim(model);
  for (size_t i = 0; i < states.size(); ++i) {
    if (states[i].size() != state_dim) {
      return absl::InvalidArgumentError(absl::StrCat("belief.particles[", i, "]: expected ",
                                                     state_dim, " values, got ",
                                                     states[i].size()));
    }
  }
  return absl::OkStatus();
}

// Draws an index with probability weights[i] / Σ weights: one uniform and a
// binary search in the cumulative sums, built once per plan and shared
// read-only by the trees.
class WeightedIndexSampler {
 public:
  explicit WeightedIndexSampler(const std::vector<double>& weights) {
    cumulative_.resize(weights.size());
    double total = 0.0;
    for (size_t i = 0; i < weights.size(); ++i) {
      total += weights[i];
      cumulative_[i] = total;
    }
  }

  int Sample(Rng& rng) const {
    const double u = rng.Uniform() * cumulative_.back();
    const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), u);
    // u < total, so `it` is in range unless rounding put u on the last sum;
    // a zero-weight particle is never returned (its sum equals its
    // predecessor's, so upper_bound skips it).
    const size_t index = it == cumulative_.end() ? cumulative_.size() - 1
                                                 : static_cast<size_t>(it - cumulative_.begin());
    return static_cast<int>(index);
  }

 private:
  std::vector<double> cumulative_;
};

// A full state from an RB particle: s^π as it is, s^α ~ N(μ, Σ) (the
// paper's third arm, POMCPOW fed from the RBPF). Composed through the model
// instance (a dynamic model's Compose is a member, rb_model.h).
template <typename Model>
typename Model::State SampleFullState(const Model& model, const RbParticle<Model>& particle,
                                      Rng& rng) {
  using AlphaCovariance = typename Model::AlphaCovariance;
  Eigen::LLT<AlphaCovariance> llt(particle.covariance);
  if (llt.info() != Eigen::Success) {
    AlphaCovariance repaired = particle.covariance;
    RepairCovariance(repaired, 1e-12);
    llt.compute(repaired);
  }
  const int alpha_dim = AlphaDim(model);
  typename Model::AlphaState z;
  z.resize(alpha_dim);
  for (int j = 0; j < alpha_dim; ++j) z(j) = rng.Normal();
  return model.Compose(particle.pi, particle.mean + llt.matrixL() * z);
}

}  // namespace planner_internal
}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_ROOT_BELIEF_H_
