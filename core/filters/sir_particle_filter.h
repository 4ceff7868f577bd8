#ifndef RBPLAN_CORE_FILTERS_SIR_PARTICLE_FILTER_H_
#define RBPLAN_CORE_FILTERS_SIR_PARTICLE_FILTER_H_

#include <cmath>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "core/filters/diagnostics.h"
#include "core/filters/filter_snapshot.h"
#include "core/filters/filter_step.h"
#include "core/math/gaussian.h"
#include "core/filters/resampling.h"
#include "core/math/rng.h"

namespace rbplan {

struct SirpfOptions {
  int num_particles = 1000;
  double resample_threshold = 0.5;
  ResamplingScheme resampling = ResamplingScheme::kSystematic;
  // Regularization after resampling (the paper's "small amount of noise"):
  // each particle is jittered by N(0, h² Ĉ), Ĉ the weighted covariance of the
  // belief before resampling and h this bandwidth. 0 turns it off.
  double regularization_bandwidth = 0.1;
  // Spread added on total degeneracy, as the same kernel with this bandwidth.
  double recovery_bandwidth = 0.5;
  static constexpr int kMaxParticles = 10000000;

  absl::Status Validate() const {
    if (num_particles < 1 || num_particles > kMaxParticles) {
      return absl::InvalidArgumentError(absl::StrCat(
          "filter.num_particles: must be in [1, ", kMaxParticles, "], got ", num_particles));
    }
    if (!(resample_threshold >= 0.0 && resample_threshold <= 1.0)) {
      return absl::InvalidArgumentError("filter.resample_threshold: must be in [0, 1]");
    }
    if (!(regularization_bandwidth >= 0.0) || !std::isfinite(regularization_bandwidth)) {
      return absl::InvalidArgumentError(
          "filter.regularization_bandwidth: must be a finite number >= 0");
    }
    if (!(recovery_bandwidth >= 0.0) || !std::isfinite(recovery_bandwidth)) {
      return absl::InvalidArgumentError("filter.recovery_bandwidth: must be a finite number >= 0");
    }
    return absl::OkStatus();
  }
};

// The bootstrap (SIR) particle filter over the full state: the paper's
// baseline. Proposal = transition, weight = observation likelihood, adaptive
// resampling on normalized ESS, then regularization.
template <typename Model>
class SirParticleFilter {
 public:
  using State = typename Model::State;
  static constexpr int kStateDim = Model::kStateDim;
  static constexpr int kMaxStateDim = kMaxStateDimOf<Model>;
  using StateMoments = BeliefMoments<kStateDim, kMaxStateDim>;
  using StateCovariance = StateCovarianceOf<Model>;

  static absl::StatusOr<SirParticleFilter> Create(std::shared_ptr<const Model> model,
                                                  const SirpfOptions& options, uint64_t seed) {
    if (model == nullptr) return absl::InvalidArgumentError("model: must not be null");
    if (absl::Status status = ValidateModelDimensions(*model); !status.ok()) return status;
    if (absl::Status status = options.Validate(); !status.ok()) return status;
    return SirParticleFilter(std::move(model), options, seed);
  }

  absl::StatusOr<FilterStepReport> Update(int action, const ObservationVector& observation) {
    if (absl::Status status = ValidateFilterStepInput(*model_, action, observation);
        !status.ok()) {
      return status;
    }
    FilterStepReport report;
    const int n = num_particles();
    next_particles_.resize(n);
    next_log_weights_.resize(n);
    // Algorithm 1's proposal and weight, as two passes: the transition
    // draws from the one generator in particle order, then the likelihood
    // of every particle at once, which the model vectorizes.
    for (int i = 0; i < n; ++i) {
      next_particles_[i] = model_->SampleTransition(particles_[i], action, rng_);
    }
    model_->ObservationLogLikelihoods(observation, next_particles_.data(), n,
                                      next_log_weights_.data());
    for (int i = 0; i < n; ++i) next_log_weights_[i] += log_weights_[i];
    particles_.swap(next_particles_);
    report.log_marginal_likelihood = NormalizeLogWeights(next_log_weights_, &weights_);
    if (!std::isfinite(report.log_marginal_likelihood)) {
      // Documented recovery: drop the observation, keep the predicted
      // particles with uniform weights and spread them with a wide kernel.
      const StateMoments moments = MomentsWith(UniformWeights());
      weights_.assign(n, 1.0 / n);
      log_weights_.assign(n, -std::log(static_cast<double>(n)));
      Jitter(moments.covariance, options_.recovery_bandwidth);
      report.recovered = true;
      report.normalized_ess = 1.0;
      ++step_;
      return report;
    }
    // log w_i = log w̃_i − log Σ w̃: no logarithm per particle.
    for (int i = 0; i < n; ++i) {
      log_weights_[i] = next_log_weights_[i] - report.log_marginal_likelihood;
    }
    report.normalized_ess = NormalizedEss(weights_);
    if (report.normalized_ess < options_.resample_threshold) {
      const StateMoments moments = Moments();
      Resample(options_.resampling, weights_, n, rng_, &ancestors_, &resampling_scratch_);
      next_particles_.resize(n);
      for (int i = 0; i < n; ++i) next_particles_[i] = particles_[ancestors_[i]];
      particles_.swap(next_particles_);
      weights_.assign(n, 1.0 / n);
      log_weights_.assign(n, -std::log(static_cast<double>(n)));
      Jitter(moments.covariance, options_.regularization_bandwidth);
      report.resampled = true;
    }
    ++step_;
    return report;
  }

  const Model& model() const { return *model_; }
  const std::shared_ptr<const Model>& shared_model() const { return model_; }
  const SirpfOptions& options() const { return options_; }
  int num_particles() const { return static_cast<int>(particles_.size()); }
  const std::vector<State>& particles() const { return particles_; }
  const std::vector<double>& weights() const { return weights_; }
  int64_t step() const { return step_; }
  double normalized_ess() const { return NormalizedEss(weights_); }

  // The belief, the generator and the step as plain numbers (no Gaussian
  // part: a particle is a full state).
  FilterSnapshot Snapshot() const {
    FilterSnapshot snapshot;
    snapshot.step = step_;
    snapshot.rng = rng_.state();
    const int state_dim = StateDim(*model_);
    for (const State& particle : particles_) {
      snapshot.sampled.insert(snapshot.sampled.end(), particle.data(),
                              particle.data() + state_dim);
    }
    snapshot.weights = weights_;
    snapshot.log_weights = log_weights_;
    return snapshot;
  }

  // As RbParticleFilter::Restore.
  absl::Status Restore(const FilterSnapshot& snapshot) {
    const int state_dim = StateDim(*model_);
    if (absl::Status status =
            CheckFilterSnapshot(snapshot, options_.num_particles, state_dim, /*alpha_dim=*/0);
        !status.ok()) {
      return status;
    }
    std::vector<State> particles(options_.num_particles);
    for (size_t i = 0; i < particles.size(); ++i) {
      particles[i] = Eigen::Map<const State>(&snapshot.sampled[i * state_dim], state_dim);
    }
    rng_.Restore(snapshot.rng);  // checked: never the all-zero state
    particles_ = std::move(particles);
    weights_ = snapshot.weights;
    log_weights_ = snapshot.log_weights;
    step_ = snapshot.step;
    return absl::OkStatus();
  }

  StateMoments Moments() const { return MomentsWith(weights_); }

 private:
  SirParticleFilter(std::shared_ptr<const Model> model, const SirpfOptions& options,
                    uint64_t seed)
      : model_(std::move(model)), options_(options), rng_(seed) {
    const int n = options.num_particles;
    particles_.resize(n);
    // Same prior as the RBPF: s^π from its prior, s^α ~ N(μ₀, Σ₀).
    const typename Model::AlphaCovariance l = model_->initial_alpha_covariance().llt().matrixL();
    const int alpha_dim = AlphaDim(*model_);
    for (int i = 0; i < n; ++i) {
      const typename Model::PiState pi = model_->SampleInitialPi(rng_);
      typename Model::AlphaState z;
      z.resize(alpha_dim);
      for (int j = 0; j < alpha_dim; ++j) z(j) = rng_.Normal();
      particles_[i] = model_->Compose(pi, model_->initial_alpha_mean() + l * z);
    }
    weights_.assign(n, 1.0 / n);
    log_weights_.assign(n, -std::log(static_cast<double>(n)));
  }

  std::vector<double> UniformWeights() const {
    return std::vector<double>(particles_.size(), 1.0 / particles_.size());
  }

  StateMoments MomentsWith(const std::vector<double>& weights) const {
    StateMoments moments;
    const int state_dim = StateDim(*model_);
    moments.mean.setZero(state_dim);
    for (int i = 0; i < num_particles(); ++i) moments.mean += weights[i] * particles_[i];
    moments.covariance.setZero(state_dim, state_dim);
    for (int i = 0; i < num_particles(); ++i) {
      const State deviation = particles_[i] - moments.mean;
      AddWeightedOuterProduct(moments.covariance, weights[i], deviation);
    }
    return moments;
  }

  // x_i += h L z_i, L L ᵀ = Ĉ (regularized particle filter kernel).
  void Jitter(const StateCovariance& covariance, double bandwidth) {
    if (bandwidth <= 0.0) return;
    StateCovariance c = covariance;
    RepairCovariance(c, 1e-12);
    const StateCovariance l = c.llt().matrixL();
    const int state_dim = StateDim(*model_);
    // At a fixed size Eigen evaluates h (L z) as (L h) z, coefficient-wise;
    // at a run-time size its matrix-vector kernel scales otherwise, so that
    // size is written as (L h) z itself (the same numbers as a fixed size).
    [[maybe_unused]] const StateCovariance scaled = l * bandwidth;
    for (State& particle : particles_) {
      State z;
      z.resize(state_dim);
      for (int j = 0; j < state_dim; ++j) z(j) = rng_.Normal();
      if constexpr (kStateDim == Eigen::Dynamic) {
        particle += scaled.lazyProduct(z);
      } else {
        particle += bandwidth * (l * z);
      }
    }
  }

  // The buffers below, per particle, once the first update has sized the
  // scratch ones (memory admission counts with this).
 public:
  static constexpr int64_t kBytesPerParticle =
      2 * sizeof(State) + 4 * sizeof(double) + sizeof(int);

 private:
  std::shared_ptr<const Model> model_;
  SirpfOptions options_;
  Rng rng_;
  std::vector<State> particles_;
  std::vector<double> weights_;
  std::vector<double> log_weights_;
  int64_t step_ = 0;
  std::vector<State> next_particles_;
  std::vector<double> next_log_weights_;
  std::vector<int> ancestors_;
  ResamplingScratch resampling_scratch_;
};

}  // namespace rbplan

#endif  // RBPLAN_CORE_FILTERS_SIR_PARTICLE_FILTER_H_
