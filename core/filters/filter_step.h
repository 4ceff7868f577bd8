#ifndef RBPLAN_CORE_FILTERS_FILTER_STEP_H_
#define RBPLAN_CORE_FILTERS_FILTER_STEP_H_

#include <cmath>

#include <Eigen/Core>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "core/models/rb_model.h"

namespace rbplan {

// What one belief update did, for the caller and for the service's metrics.
struct FilterStepReport {
  // Normalized ESS (1/Σw²)/N after reweighting, before any resampling.
  double normalized_ess = 1.0;
  bool resampled = false;
  // Every weight underflowed (the observation had zero likelihood under the
  // whole belief): the documented recovery discarded the observation, kept the
  // predicted particles with uniform weights and inflated their spread.
  bool recovered = false;
  // Covariances that needed more than symmetrizing (UKF repairs).
  int covariance_repairs = 0;
  // RBPF: particles whose measurement update iterated (UkfOptions'
  // relinearization trigger fired).
  int relinearized_particles = 0;
  // log p(o_k | o_{1:k−1}, a_{1:k}) as estimated by the filter; -inf when
  // `recovered`.
  double log_marginal_likelihood = 0.0;
};

// Fewer than this many effective particles (normalized ESS × N) carried an
// update: its weights collapsed onto one or two particles.
inline constexpr double kCollapsedEffectiveParticles = 2.0;

// Whether an update's weights collapsed (or it had to recover): the
// observation was very unlikely under the belief — a sensor fault, a wrong
// observation order or model, or an overconfident belief — and the belief
// after it rests on at most two particles' histories.
inline bool EssCollapsed(const FilterStepReport& report, int num_particles) {
  return report.recovered ||
         report.normalized_ess * num_particles < kCollapsedEffectiveParticles;
}

// Weighted mean and covariance of a belief over the full state (or a part
// of it); MaxD bounds a run-time D.
template <int D, int MaxD = D>
struct BeliefMoments {
  VectorOf<D, MaxD> mean;
  SquareMatrixOf<D, MaxD> covariance;
};

// OK when a model's run-time sizes fit its bounds (rb_model.h): each
// dynamic part in [1, kMax...], and the state the two parts together. A
// fixed-size model always passes. INVALID_ARGUMENT naming the size otherwise.
template <typename Model>
absl::Status ValidateModelDimensions(const Model& model) {
  const auto check = [](const char* name, int value, int bound) -> absl::Status {
    if (value < 1 || value > bound) {
      return absl::InvalidArgumentError(
          absl::StrCat("model.", name, ": must be in [1, ", bound, "], got ", value));
    }
    return absl::OkStatus();
  };
  for (absl::Status status : {check("pi_dim", PiDim(model), kMaxPiDimOf<Model>),
                              check("alpha_dim", AlphaDim(model), kMaxAlphaDimOf<Model>),
                              check("state_dim", StateDim(model), kMaxStateDimOf<Model>)}) {
    if (!status.ok()) return status;
  }
  if (StateDim(model) != PiDim(model) + AlphaDim(model)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "model.state_dim: must be pi_dim + alpha_dim = ", PiDim(model) + AlphaDim(model),
        ", got ", StateDim(model)));
  }
  return absl::OkStatus();
}

// The checks every filter step makes before touching its belief: a known
// action and a finite observation of the model's length that the model's
// sensors could give (Model::CheckObservation). INVALID_ARGUMENT names the
// offending field.
template <typename Model>
absl::Status ValidateFilterStepInput(const Model& model, int action,
                                     const ObservationVector& observation) {
  if (action < 0 || action >= model.num_actions()) {
    return absl::InvalidArgumentError(absl::StrCat("action: ", action, " is not in [0, ",
                                                   model.num_actions(), ")"));
  }
  if (observation.size() != model.observation_dim()) {
    return absl::InvalidArgumentError(absl::StrCat("observation: expected ",
                                                   model.observation_dim(),
                                                   " values, got ", observation.size()));
  }
  for (int i = 0; i < observation.size(); ++i) {
    if (!std::isfinite(observation(i))) {
      return absl::InvalidArgumentError(
          absl::StrCat("observation[", i, "]: must be finite, got ", observation(i)));
    }
  }
  return model.CheckObservation(observation);
}

}  // namespace rbplan

#endif  // RBPLAN_CORE_FILTERS_FILTER_STEP_H_
