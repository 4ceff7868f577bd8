#ifndef RBPLAN_CORE_AGENT_MODEL_AGENT_H_
#define RBPLAN_CORE_AGENT_MODEL_AGENT_H_

// The PlanningAgent of a model that follows core/models/rb_model.h: its
// belief in an RBPF or a SIR filter (the paper, Algorithm 1), its plans by
// the configured planner. A model's module (core/models/<model>/) creates
// its agents with CreateModelAgent<Model> and provides
//
//   ActionInfo DescribeAction(const Model&, int index);
//
// in the model's namespace (found by argument-dependent lookup). The model
// may have run-time sizes (rb_model.h): every size here is asked of the
// model (StateDim, AlphaDim, AngleStateComponents), so the same agent serves
// a fixed-size and a run-time-sized model. A model
// whose belief does not fit these filters (analytic parts that are not
// Gaussian, observations of varying length) implements PlanningAgent itself;
// the service sees agents only (docs/ARCHITECTURE.md, Adding a model).

#include <Eigen/Core>
#include <array>
#include <memory>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/types/span.h"
#include "core/agent/planning_agent.h"
#include "core/filters/rb_particle_filter.h"
#include "core/filters/sir_particle_filter.h"
#include "core/math/angles.h"
#include "core/math/circular_statistics.h"
#include "core/math/rng.h"
#include "core/planners/planner.h"
#include "core/quadrature/rule_cache.h"

namespace rbplan {
namespace model_agent_internal {

// The search seed for a plan at a given belief step: independent of how many
// plans were asked before, so a retried Plan gives the same answer.
inline uint64_t PlanSeed(uint64_t agent_seed, int64_t step) {
  return Rng(agent_seed ^ 0x5DEECE66DULL).Fork(static_cast<uint64_t>(step) + 1).NextU64();
}

// The filter seed: a different stream from the planner's.
inline uint64_t FilterSeed(uint64_t agent_seed) { return Rng(agent_seed).Fork(0xF117E5).NextU64(); }

// `values` holds at most kMaxObservationDim values.
inline ObservationVector ToObservationVector(absl::Span<const double> values) {
  ObservationVector z(static_cast<int>(values.size()));
  for (int i = 0; i < z.size(); ++i) z(i) = values[i];
  return z;
}

template <typename Vector>
std::vector<double> ToStdVector(const Vector& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

// Shared by both filter kinds: the model, the planner and the common queries.
template <typename Model, typename Filter>
class FilterAgent : public PlanningAgent {
 public:
  FilterAgent(AgentConfig config, Filter filter, Planner<Model> planner)
      : config_(std::move(config)), filter_(std::move(filter)), planner_(std::move(planner)) {}

  const AgentConfig& config() const override { return config_; }
  int num_actions() const override { return filter_.model().num_actions(); }
  // DescribeAction(model, index) is the model module's, found by
  // argument-dependent lookup where the agent is instantiated.
  ActionInfo action(int index) const override { return DescribeAction(filter_.model(), index); }
  int observation_dim() const override { return filter_.model().observation_dim(); }
  int state_dim() const override { return StateDim(filter_.model()); }
  absl::Status CheckObservation(int /*action*/,
                                absl::Span<const double> observation) const override {
    if (static_cast<int>(observation.size()) != observation_dim()) {
      return absl::InvalidArgumentError(absl::StrCat("observation: expected ", observation_dim(),
                                                     " values, got ", observation.size()));
    }
    return filter_.model().CheckObservation(ToObservationVector(observation));
  }
  int64_t step() const override { return filter_.step(); }
  FilterSnapshot Snapshot() const override { return filter_.Snapshot(); }

  absl::StatusOr<FilterStepReport> UpdateBelief(int action,
                                                absl::Span<const double> observation) override {
    if (static_cast<int>(observation.size()) > kMaxObservationDim) {
      return absl::InvalidArgumentError(absl::StrCat("observation: expected ", observation_dim(),
                                                     " values, got ", observation.size()));
    }
    return filter_.Update(action, ToObservationVector(observation));
  }

  BeliefSummary Summary() const override {
    const std::vector<State> states = ParticleStates();
    const absl::Span<const int> angle_components = AngleStateComponents(filter_.model());
    const AngleAwareMoments<Model::kStateDim, kMaxStateDimOf<Model>> moments =
        AngleAwareBeliefMoments<Model::kStateDim, kMaxStateDimOf<Model>>(
            states, filter_.weights(), WithinParticleCovariance(), angle_components);
    BeliefSummary summary;
    summary.step = filter_.step();
    summary.num_particles = filter_.num_particles();
    summary.normalized_ess = filter_.normalized_ess();
    summary.mean = moments.mean;
    summary.covariance = moments.covariance;
    summary.angle_components.assign(angle_components.begin(), angle_components.end());
    summary.angles = moments.angles;
    return summary;
  }

 protected:
  absl::Status RestoreBelief(const FilterSnapshot& snapshot) override {
    return filter_.Restore(snapshot);
  }

  using State = typename Model::State;
  using StateCovariance = StateCovarianceOf<Model>;

  // Each particle's full-state mean, and Σ wᵢ Cᵢ of their own covariances.
  virtual std::vector<State> ParticleStates() const = 0;
  virtual StateCovariance WithinParticleCovariance() const = 0;

  // A copy of `values` with the listed components wrapped to (−π, π].
  template <typename Vector>
  static std::vector<double> WrappedAngles(const Vector& values,
                                           absl::Span<const int> angle_components) {
    std::vector<double> out = ToStdVector(values);
    for (const int component : angle_components) out[component] = WrapAngle(out[component]);
    return out;
  }

  AgentConfig config_;
  Filter filter_;
  Planner<Model> planner_;
};

template <typename Model>
class RbpfAgent final : public FilterAgent<Model, RbParticleFilter<Model>> {
  using Base = FilterAgent<Model, RbParticleFilter<Model>>;

 public:
  using Base::Base;

  absl::StatusOr<PlanResult> Plan(const PlannerBudget& budget, int tree_depth) const override {
    return this->planner_.PlanFromRb(
        this->filter_.particles(), this->filter_.weights(), this->filter_.options().ukf, budget,
        PlanSeed(this->config_.seed, this->filter_.step()), tree_depth);
  }

  std::vector<ParticleView> Particles() const override {
    std::vector<ParticleView> views;
    views.reserve(this->filter_.num_particles());
    for (int i = 0; i < this->filter_.num_particles(); ++i) {
      const auto& particle = this->filter_.particles()[i];
      const Eigen::Matrix<double, Model::kAlphaDim, Model::kAlphaDim, Eigen::RowMajor,
                          kMaxAlphaDimOf<Model>, kMaxAlphaDimOf<Model>>
          row_major = particle.covariance;
      views.push_back(ParticleView{Base::WrappedAngles(particle.pi,
                                                       AnglePiComponents(this->filter_.model())),
                                   this->filter_.weights()[i], ToStdVector(particle.mean),
                                   ToStdVector(row_major)});
    }
    return views;
  }

 private:
  std::vector<typename Base::State> ParticleStates() const override {
    std::vector<typename Base::State> states;
    states.reserve(this->filter_.num_particles());
    for (const auto& particle : this->filter_.particles()) {
      states.push_back(this->filter_.model().Compose(particle.pi, particle.mean));
    }
    return states;
  }

  typename Base::StateCovariance WithinParticleCovariance() const override {
    // AlphaBlock only places entries, so the embedding of the weighted sum
    // is the sum of the embeddings, bit for bit: sum first, embed once.
    const int alpha_dim = AlphaDim(this->filter_.model());
    typename Model::AlphaCovariance within = Model::AlphaCovariance::Zero(alpha_dim, alpha_dim);
    for (int i = 0; i < this->filter_.num_particles(); ++i) {
      within += this->filter_.weights()[i] * this->filter_.particles()[i].covariance;
    }
    return this->filter_.AlphaBlock(within);
  }

  std::unique_ptr<PlanningAgent> Clone() const override {
    return std::make_unique<RbpfAgent>(*this);
  }
};

template <typename Model>
class SirpfAgent final : public FilterAgent<Model, SirParticleFilter<Model>> {
  using Base = FilterAgent<Model, SirParticleFilter<Model>>;

 public:
  using Base::Base;

  absl::StatusOr<PlanResult> Plan(const PlannerBudget& budget, int tree_depth) const override {
    return this->planner_.PlanFromStates(this->filter_.particles(), this->filter_.weights(), budget,
                                         PlanSeed(this->config_.seed, this->filter_.step()),
                                         tree_depth);
  }

  std::vector<ParticleView> Particles() const override {
    std::vector<ParticleView> views;
    views.reserve(this->filter_.num_particles());
    for (int i = 0; i < this->filter_.num_particles(); ++i) {
      views.push_back(ParticleView{
          Base::WrappedAngles(this->filter_.particles()[i],
                              AngleStateComponents(this->filter_.model())),
          this->filter_.weights()[i],
          {},
          {}});
    }
    return views;
  }

 private:
  std::vector<typename Base::State> ParticleStates() const override {
    return std::vector<typename Base::State>(this->filter_.particles().begin(),
                                             this->filter_.particles().end());
  }

  typename Base::StateCovariance WithinParticleCovariance() const override {
    const int state_dim = StateDim(this->filter_.model());
    return Base::StateCovariance::Zero(state_dim, state_dim);  // a full-state particle is a point
  }

  std::unique_ptr<PlanningAgent> Clone() const override {
    return std::make_unique<SirpfAgent>(*this);
  }
};

}  // namespace model_agent_internal

// Bytes of one particle of `kind`'s filter for `Model` (the memory estimate).
template <typename Model>
int64_t ModelBytesPerParticle(FilterKind kind) {
  return kind == FilterKind::kRbpf ? RbParticleFilter<Model>::kBytesPerParticle
                                   : SirParticleFilter<Model>::kBytesPerParticle;
}

// The agent of `config` over `model`: the planner, then the filter seeded
// from the config's seed, in that order (the same seed gives the same belief
// and plans on every machine). `config` has been validated.
template <typename Model>
absl::StatusOr<std::unique_ptr<PlanningAgent>> CreateModelAgent(
    std::shared_ptr<const Model> model, const AgentConfig& config,
    std::shared_ptr<QuadratureRuleCache> rules) {
  using model_agent_internal::FilterSeed;
  absl::StatusOr<Planner<Model>> planner =
      Planner<Model>::Create(model, config.planner, std::move(rules));
  if (!planner.ok()) return planner.status();
  const uint64_t filter_seed = FilterSeed(config.seed);
  if (config.filter == FilterKind::kRbpf) {
    auto filter = RbParticleFilter<Model>::Create(model, config.rbpf, filter_seed);
    if (!filter.ok()) return filter.status();
    return std::unique_ptr<PlanningAgent>(std::make_unique<model_agent_internal::RbpfAgent<Model>>(
        config, *std::move(filter), *std::move(planner)));
  }
  auto filter = SirParticleFilter<Model>::Create(model, config.sirpf, filter_seed);
  if (!filter.ok()) return filter.status();
  return std::unique_ptr<PlanningAgent>(std::make_unique<model_agent_internal::SirpfAgent<Model>>(
      config, *std::move(filter), *std::move(planner)));
}

}  // namespace rbplan

#endif  // RBPLAN_CORE_AGENT_MODEL_AGENT_H_
