#ifndef RBPLAN_CORE_FILTERS_RB_PARTICLE_FILTER_H_
#define RBPLAN_CORE_FILTERS_RB_PARTICLE_FILTER_H_

#include <cmath>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "core/filters/diagnostics.h"
#include "core/filters/filter_snapshot.h"
#include "core/filters/filter_step.h"
#include "core/filters/rb_particle.h"
#include "core/filters/resampling.h"
#include "core/filters/ukf.h"
#include "core/math/rng.h"

namespace rbplan {

struct RbpfOptions {
  int num_particles = 100;
  // Resample when the normalized ESS falls below this (Algorithm 1, line 8).
  double resample_threshold = 0.5;
  ResamplingScheme resampling = ResamplingScheme::kSystematic;
  UkfOptions ukf;
  // On total degeneracy each particle's covariance is multiplied by this.
  double recovery_covariance_inflation = 4.0;
  // A cap that keeps one belief's memory bounded; the service has its own.
  static constexpr int kMaxParticles = 1000000;

  absl::Status Validate(int alpha_dim) const {
    if (num_particles < 1 || num_particles > kMaxParticles) {
      return absl::InvalidArgumentError(absl::StrCat(
          "filter.num_particles: must be in [1, ", kMaxParticles, "], got ", num_particles));
    }
    if (!(resample_threshold >= 0.0 && resample_threshold <= 1.0)) {
      return absl::InvalidArgumentError("filter.resample_threshold: must be in [0, 1]");
    }
    if (!(recovery_covariance_inflation >= 1.0) ||
        !std::isfinite(recovery_covariance_inflation)) {
      return absl::InvalidArgumentError(
          "filter.recovery_covariance_inflation: must be a finite number >= 1");
    }
    return ukf.Validate(alpha_dim);
  }
};

// The Rao-Blackwellized particle filter of Algorithm 1: particles carry s^π
// and a Gaussian over s^α | s^π; weights are kept as normalized log-weights.
template <typename Model>
class RbParticleFilter {
 public:
  using Particle = RbParticle<Model>;
  using PiState = typename Model::PiState;
  using State = typename Model::State;
  using AlphaCovariance = typename Model::AlphaCovariance;
  static constexpr int kStateDim = Model::kStateDim;
  static constexpr int kMaxStateDim = kMaxStateDimOf<Model>;
  static constexpr int kMaxAlphaDim = kMaxAlphaDimOf<Model>;

  // Draws the initial belief from the model: s^π from its prior, each
  // particle's Gaussian the model's initial N(μ₀, Σ₀) (s^α independent of s^π
  // at the start).
  static absl::StatusOr<RbParticleFilter> Create(std::shared_ptr<const Model> model,
                                                 const RbpfOptions& options, uint64_t seed) {
    if (model == nullptr) return absl::InvalidArgumentError("model: must not be null");
    if (absl::Status status = ValidateModelDimensions(*model); !status.ok()) return status;
    if (absl::Status status = options.Validate(AlphaDim(*model)); !status.ok()) return status;
    return RbParticleFilter(std::move(model), options, seed);
  }

  // One step of Algorithm 1 with the action taken and the observation that
  // followed. Bad input returns INVALID_ARGUMENT and leaves the belief as it was.
  absl::StatusOr<FilterStepReport> Update(int action, const ObservationVector& observation) {
    if (absl::Status status = ValidateFilterStepInput(*model_, action, observation);
        !status.ok()) {
      return status;
    }
    FilterStepReport report;
    // The per-particle algebra runs at a compile-time observation length for
    // the common ones (fixed-size Eigen types, SmallCholesky: see
    // UnscentedKalmanFilter), chosen once per step; any other length takes
    // the run-time-sized path.
    switch (observation.size()) {
      case 6:
        PredictAndCorrectParticles<6>(action, observation, report);
        break;
      case 8:
        PredictAndCorrectParticles<8>(action, observation, report);
        break;
      case 16:
        PredictAndCorrectParticles<16>(action, observation, report);
        break;
      default:
        PredictAndCorrectParticles<Eigen::Dynamic>(action, observation, report);
        break;
    }
    const int n = num_particles();
    // Line 6: normalize. Since the previous weights were normalized, the log
    // of the sum is the log marginal likelihood of the observation.
    report.log_marginal_likelihood = NormalizeLogWeights(next_log_weights_, &weights_);
    if (!std::isfinite(report.log_marginal_likelihood)) {
      Recover(action);
      report.recovered = true;
      report.normalized_ess = 1.0;
      ++step_;
      return report;
    }
    particles_.swap(next_particles_);
    // log w_i = log w̃_i − log Σ w̃: no logarithm per particle.
    for (int i = 0; i < n; ++i) {
      log_weights_[i] = next_log_weights_[i] - report.log_marginal_likelihood;
    }
    // Line 7: normalized ESS; lines 8–10: resample below the threshold.
    report.normalized_ess = NormalizedEss(weights_);
    if (report.normalized_ess < options_.resample_threshold) {
      ResampleParticles();
      report.resampled = true;
    }
    ++step_;
    return report;
  }

  const Model& model() const { return *model_; }
  const std::shared_ptr<const Model>& shared_model() const { return model_; }
  const RbpfOptions& options() const { return options_; }
  const AlphaUkf<Model>& ukf() const { return ukf_; }
  int num_particles() const { return static_cast<int>(particles_.size()); }
  const std::vector<Particle>& particles() const { return particles_; }
  // Normalized weights (sum to one).
  const std::vector<double>& weights() const { return weights_; }
  int64_t step() const { return step_; }

  // Normalized ESS of the current weights.
  double normalized_ess() const { return NormalizedEss(weights_); }

  // The belief, the generator and the step as plain numbers.
  FilterSnapshot Snapshot() const {
    FilterSnapshot snapshot;
    snapshot.step = step_;
    snapshot.rng = rng_.state();
    const int pi_dim = PiDim(*model_);
    const int alpha_dim = AlphaDim(*model_);
    for (const Particle& particle : particles_) {
      snapshot.sampled.insert(snapshot.sampled.end(), particle.pi.data(),
                              particle.pi.data() + pi_dim);
      snapshot.means.insert(snapshot.means.end(), particle.mean.data(),
                            particle.mean.data() + alpha_dim);
      snapshot.covariances.insert(snapshot.covariances.end(), particle.covariance.data(),
                                  particle.covariance.data() + alpha_dim * alpha_dim);
    }
    snapshot.weights = weights_;
    snapshot.log_weights = log_weights_;
    return snapshot;
  }

  // Replaces the belief, the generator and the step with a snapshot's (of a
  // filter with these options), after which the filter goes on bit for bit
  // as the one it was taken from. INVALID_ARGUMENT naming the field, and the
  // filter unchanged, when the snapshot does not fit.
  absl::Status Restore(const FilterSnapshot& snapshot) {
    const int pi_dim = PiDim(*model_);
    const int alpha_dim = AlphaDim(*model_);
    if (absl::Status status =
            CheckFilterSnapshot(snapshot, options_.num_particles, pi_dim, alpha_dim);
        !status.ok()) {
      return status;
    }
    std::vector<Particle> particles(options_.num_particles);
    for (size_t i = 0; i < particles.size(); ++i) {
      particles[i].pi = Eigen::Map<const PiState>(&snapshot.sampled[i * pi_dim], pi_dim);
      particles[i].mean = Eigen::Map<const typename Model::AlphaState>(
          &snapshot.means[i * alpha_dim], alpha_dim);
      particles[i].covariance = Eigen::Map<const AlphaCovariance>(
          &snapshot.covariances[i * alpha_dim * alpha_dim], alpha_dim, alpha_dim);
    }
    rng_.Restore(snapshot.rng);  // checked: never the all-zero state
    particles_ = std::move(particles);
    weights_ = snapshot.weights;
    log_weights_ = snapshot.log_weights;
    step_ = snapshot.step;
    return absl::OkStatus();
  }

  // Mixture moments over the full state: Σ_i w_i [Σ_i^full + (x_i − x̄)(x_i − x̄)ᵀ],
  // where Σ_i^full has the particle's Gaussian in the s^α block.
  BeliefMoments<kStateDim, kMaxStateDim> Moments() const {
    BeliefMoments<kStateDim, kMaxStateDim> moments;
    const int state_dim = StateDim(*model_);
    const int alpha_dim = AlphaDim(*model_);
    moments.mean.setZero(state_dim);
    for (int i = 0; i < num_particles(); ++i) {
      moments.mean += weights_[i] * model_->Compose(particles_[i].pi, particles_[i].mean);
    }
    moments.covariance.setZero(state_dim, state_dim);
    AlphaCovariance within = AlphaCovariance::Zero(alpha_dim, alpha_dim);
    for (int i = 0; i < num_particles(); ++i) {
      const State deviation =
          model_->Compose(particles_[i].pi, particles_[i].mean) - moments.mean;
      AddWeightedOuterProduct(moments.covariance, weights_[i], deviation);
      within += weights_[i] * particles_[i].covariance;
    }
    // AlphaBlock only places entries: one embedding of the weighted sum.
    moments.covariance += AlphaBlock(within);
    return moments;
  }

  // A particle's s^α covariance placed in the full state (zero elsewhere).
  // Through the model instance: a dynamic model's Compose is a member.
  StateCovarianceOf<Model> AlphaBlock(const AlphaCovariance& covariance) const {
    // Compose places s^α and s^π somewhere in the state; find the s^α block by
    // composing unit vectors, which keeps this independent of the layout.
    const int alpha_dim = AlphaDim(*model_);
    Eigen::Matrix<double, kStateDim, Model::kAlphaDim, Eigen::ColMajor, kMaxStateDim,
                  kMaxAlphaDim>
        embed;
    embed.resize(StateDim(*model_), alpha_dim);
    for (int j = 0; j < alpha_dim; ++j) {
      typename Model::AlphaState unit = Model::AlphaState::Zero(alpha_dim);
      unit(j) = 1.0;
      embed.col(j) = model_->Compose(PiState::Zero(PiDim(*model_)), unit);
    }
    return embed * covariance * embed.transpose();
  }

  // The Gaussian mixture marginal of s^α: its mean and covariance.
  BeliefMoments<Model::kAlphaDim, kMaxAlphaDim> AlphaMoments() const {
    BeliefMoments<Model::kAlphaDim, kMaxAlphaDim> moments;
    const int alpha_dim = AlphaDim(*model_);
    moments.mean.setZero(alpha_dim);
    for (int i = 0; i < num_particles(); ++i) moments.mean += weights_[i] * particles_[i].mean;
    moments.covariance.setZero(alpha_dim, alpha_dim);
    for (int i = 0; i < num_particles(); ++i) {
      const auto deviation = (particles_[i].mean - moments.mean).eval();
      moments.covariance +=
          weights_[i] * (particles_[i].covariance + deviation * deviation.transpose());
    }
    return moments;
  }

 private:
  RbParticleFilter(std::shared_ptr<const Model> model, const RbpfOptions& options, uint64_t seed)
      : model_(std::move(model)),
        options_(options),
        ukf_(options.ukf, AlphaDim(*model_)),
        rng_(seed) {
    const int n = options.num_particles;
    particles_.resize(n);
    for (int i = 0; i < n; ++i) {
      particles_[i] = Particle{model_->SampleInitialPi(rng_), model_->initial_alpha_mean(),
                               model_->initial_alpha_covariance()};
    }
    weights_.assign(n, 1.0 / n);
    log_weights_.assign(n, -std::log(static_cast<double>(n)));
  }

  // Lines 2–4 of Algorithm 1 for every particle, into next_particles_ and
  // next_log_weights_ (unnormalized), with the observation length M fixed at
  // compile time (or Eigen::Dynamic). The observation and R are converted to
  // M-sized types once here, not per particle; a model with state-dependent
  // noise gets R(s'^π) of each particle instead (rb_model.h).
  template <int M>
  void PredictAndCorrectParticles(int action, const ObservationVector& observation,
                                  FilterStepReport& report) {
    constexpr bool kStateDependentNoise = HasStateDependentObservationNoise<Model>::value;
    const int n = num_particles();
    next_particles_.resize(n);
    next_log_weights_.resize(n);
    const ObservationVectorOf<M> observation_m = observation;
    ObservationMatrixOf<M> noise_covariance;
    if constexpr (!kStateDependentNoise) noise_covariance = model_->observation_noise_covariance();
    for (int i = 0; i < n; ++i) {
      // Line 2: draw s'^π ~ p(· | s^π, a).
      const PiState pi_next = model_->SamplePiTransition(particles_[i].pi, action, rng_);
      // Line 3: AnalytUpd — exact Kalman predict, unscented update, Λ.
      const Particle predicted = PredictRbParticle(*model_, particles_[i], pi_next, action);
      if constexpr (kStateDependentNoise && M != Eigen::Dynamic) {
        // R(s'^π): the noise of the reading taken at the particle's new s^π.
        noise_covariance = model_->ObservationNoiseCovariance(pi_next);
      }
      UkfIterationReport iteration;
      const typename AlphaUkf<Model>::template Result<M> corrected = [&] {
        if constexpr (M == Eigen::Dynamic) {
          return CorrectRbParticle(*model_, ukf_, predicted, observation, &iteration);
        } else {
          return CorrectRbParticleFixedSize<M>(*model_, ukf_, predicted, observation_m,
                                               noise_covariance, &iteration);
        }
      }();
      report.covariance_repairs += corrected.repairs;
      report.relinearized_particles += iteration.relinearizations > 0;
      next_particles_[i] = Particle{pi_next, corrected.mean, corrected.covariance};
      // Line 4: reweight by Λ, in log space.
      const bool usable = corrected.mean.allFinite() && std::isfinite(corrected.log_likelihood);
      next_log_weights_[i] = usable ? log_weights_[i] + corrected.log_likelihood
                                    : -std::numeric_limits<double>::infinity();
      if (!usable) next_particles_[i] = predicted;
    }
  }

  // Documented recovery for total degeneracy (docs/ARCHITECTURE.md, Filters): the observation is
  // discarded; every particle keeps its predicted s'^π and Gaussian, with the
  // covariance inflated, and the weights become uniform.
  void Recover(int action) {
    const int n = num_particles();
    for (int i = 0; i < n; ++i) {
      Particle predicted = PredictRbParticle(*model_, particles_[i], next_particles_[i].pi, action);
      if (!predicted.mean.allFinite()) predicted.mean = particles_[i].mean;
      predicted.covariance *= options_.recovery_covariance_inflation;
      particles_[i] = predicted;
    }
    weights_.assign(n, 1.0 / n);
    log_weights_.assign(n, -std::log(static_cast<double>(n)));
  }

  void ResampleParticles() {
    const int n = num_particles();
    Resample(options_.resampling, weights_, n, rng_, &ancestors_);
    next_particles_.resize(n);
    for (int i = 0; i < n; ++i) next_particles_[i] = particles_[ancestors_[i]];
    particles_.swap(next_particles_);
    weights_.assign(n, 1.0 / n);
    log_weights_.assign(n, -std::log(static_cast<double>(n)));
  }

  // The buffers below, per particle, once the first update has sized the
  // scratch ones (memory admission counts with this).
 public:
  static constexpr int64_t kBytesPerParticle =
      2 * sizeof(Particle) + 3 * sizeof(double) + sizeof(int);

 private:
  std::shared_ptr<const Model> model_;
  RbpfOptions options_;
  AlphaUkf<Model> ukf_;
  Rng rng_;
  std::vector<Particle> particles_;
  std::vector<double> weights_;
  std::vector<double> log_weights_;
  int64_t step_ = 0;
  // Scratch buffers kept between steps so that an update does not allocate.
  std::vector<Particle> next_particles_;
  std::vector<double> next_log_weights_;
  std::vector<int> ancestors_;
};

}  // namespace rbplan

#endif  // RBPLAN_CORE_FILTERS_RB_PARTICLE_FILTER_H_
