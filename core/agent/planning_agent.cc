#include "core/agent/planning_agent.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "core/planners/planner.h"

namespace rbplan {
namespace {

// The search seed for a plan at a given belief step: independent of how many
// plans were asked before, so a retried Plan gives the same answer.
uint64_t PlanSeed(uint64_t agent_seed, int64_t step) {
  return Rng(agent_seed ^ 0x5DEECE66DULL).Fork(static_cast<uint64_t>(step) + 1).NextU64();
}

// The filter seed: a different stream from the planner's.
uint64_t FilterSeed(uint64_t agent_seed) { return Rng(agent_seed).Fork(0xF117E5).NextU64(); }

template <typename Model>
ActionInfo DescribeAction(const Model& model, int index) {
  const LocalizationAction& a = model.action(index);
  return ActionInfo{a.name, {a.speed, a.turn_rate}};
}

// `values` holds at most kMaxObservationDim values.
ObservationVector ToObservationVector(absl::Span<const double> values) {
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
  ActionInfo action(int index) const override { return DescribeAction(filter_.model(), index); }
  int observation_dim() const override { return filter_.model().observation_dim(); }
  int state_dim() const override { return Model::kStateDim; }
  absl::Status CheckObservation(absl::Span<const double> observation) const override {
    if (static_cast<int>(observation.size()) != observation_dim()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "observation: expected ", observation_dim(), " values, got ", observation.size()));
    }
    return filter_.model().CheckObservation(ToObservationVector(observation));
  }
  int64_t step() const override { return filter_.step(); }
  FilterSnapshot Snapshot() const override { return filter_.Snapshot(); }

  absl::StatusOr<FilterStepReport> UpdateBelief(int action,
                                                absl::Span<const double> observation) override {
    if (static_cast<int>(observation.size()) > kMaxObservationDim) {
      return absl::InvalidArgumentError(absl::StrCat("observation: expected ",
                                                     observation_dim(), " values, got ",
                                                     observation.size()));
    }
    return filter_.Update(action, ToObservationVector(observation));
  }

  BeliefSummary Summary() const override {
    const std::vector<State> states = ParticleStates();
    const AngleAwareMoments<Model::kStateDim> moments = AngleAwareBeliefMoments<Model::kStateDim>(
        states, filter_.weights(), WithinParticleCovariance(), Model::kAngleStateComponents);
    BeliefSummary summary;
    summary.step = filter_.step();
    summary.num_particles = filter_.num_particles();
    summary.normalized_ess = filter_.normalized_ess();
    summary.mean = moments.mean;
    summary.covariance = moments.covariance;
    summary.angle_components.assign(Model::kAngleStateComponents.begin(),
                                    Model::kAngleStateComponents.end());
    summary.angles = moments.angles;
    return summary;
  }

 protected:
  absl::Status RestoreBelief(const FilterSnapshot& snapshot) override {
    return filter_.Restore(snapshot);
  }

  using State = typename Model::State;
  using StateCovariance = Eigen::Matrix<double, Model::kStateDim, Model::kStateDim>;

  // Each particle's full-state mean, and Σ wᵢ Cᵢ of their own covariances.
  virtual std::vector<State> ParticleStates() const = 0;
  virtual StateCovariance WithinParticleCovariance() const = 0;

  // A copy of `values` with the listed components wrapped to (−π, π].
  template <typename Vector, size_t N>
  static std::vector<double> WrappedAngles(const Vector& values,
                                           const std::array<int, N>& angle_components) {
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
    return this->planner_.PlanFromRb(this->filter_.particles(), this->filter_.weights(),
                                     this->filter_.options().ukf, budget,
                                     PlanSeed(this->config_.seed, this->filter_.step()),
                                     tree_depth);
  }

  std::vector<ParticleView> Particles() const override {
    std::vector<ParticleView> views;
    views.reserve(this->filter_.num_particles());
    for (int i = 0; i < this->filter_.num_particles(); ++i) {
      const auto& particle = this->filter_.particles()[i];
      const Eigen::Matrix<double, Model::kAlphaDim, Model::kAlphaDim, Eigen::RowMajor>
          row_major = particle.covariance;
      views.push_back(ParticleView{Base::WrappedAngles(particle.pi, Model::kAnglePiComponents),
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
      states.push_back(Model::Compose(particle.pi, particle.mean));
    }
    return states;
  }

  typename Base::StateCovariance WithinParticleCovariance() const override {
    // AlphaBlock only places entries, so the embedding of the weighted sum
    // is the sum of the embeddings, bit for bit: sum first, embed once.
    typename Model::AlphaCovariance within = Model::AlphaCovariance::Zero();
    for (int i = 0; i < this->filter_.num_particles(); ++i) {
      within += this->filter_.weights()[i] * this->filter_.particles()[i].covariance;
    }
    return RbParticleFilter<Model>::AlphaBlock(within);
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
    return this->planner_.PlanFromStates(this->filter_.particles(), this->filter_.weights(),
                                         budget,
                                         PlanSeed(this->config_.seed, this->filter_.step()),
                                         tree_depth);
  }

  std::vector<ParticleView> Particles() const override {
    std::vector<ParticleView> views;
    views.reserve(this->filter_.num_particles());
    for (int i = 0; i < this->filter_.num_particles(); ++i) {
      views.push_back(ParticleView{
          Base::WrappedAngles(this->filter_.particles()[i], Model::kAngleStateComponents),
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
    return Base::StateCovariance::Zero();  // a full-state particle is a point
  }

  std::unique_ptr<PlanningAgent> Clone() const override {
    return std::make_unique<SirpfAgent>(*this);
  }
};

}  // namespace

int64_t EstimatedAgentMemoryBytes(const AgentConfig& config) {
  // The model, the planner and its options, the session record and its
  // protobuf resource: about 28 KiB in-process for the canonical scenario
  // (PlanningAgentTest.MemoryEstimateBoundsWhatAnAgentAllocates), kept with a
  // margin for the service's record and larger scenarios.
  constexpr int64_t kFixedBytes = 64 * 1024;
  if (config.filter == FilterKind::kRbpf) {
    return kFixedBytes + static_cast<int64_t>(config.rbpf.num_particles) *
                             RbParticleFilter<LocalizationModel>::kBytesPerParticle;
  }
  return kFixedBytes + static_cast<int64_t>(config.sirpf.num_particles) *
                           SirParticleFilter<LocalizationModel>::kBytesPerParticle;
}

std::string FilterKindName(FilterKind kind) {
  switch (kind) {
    case FilterKind::kRbpf:
      return "rbpf";
    case FilterKind::kSirpf:
      return "sirpf";
  }
  return "unknown";
}

absl::StatusOr<FilterKind> ParseFilterKind(const std::string& name) {
  if (name == "rbpf") return FilterKind::kRbpf;
  if (name == "sirpf") return FilterKind::kSirpf;
  return absl::InvalidArgumentError(
      absl::StrCat("filter: unknown kind \"", name, "\" (expected rbpf or sirpf)"));
}

absl::Status AgentConfig::Validate() const {
  if (absl::Status status = scenario.Validate(); !status.ok()) return status;
  switch (filter) {
    case FilterKind::kRbpf:
      if (absl::Status status = rbpf.Validate(LocalizationModel::kAlphaDim); !status.ok()) {
        return status;
      }
      break;
    case FilterKind::kSirpf:
      if (absl::Status status = sirpf.Validate(); !status.ok()) return status;
      if (NeedsRbBelief(planner.algorithm)) {
        return absl::InvalidArgumentError(absl::StrCat(
            "planner.algorithm: ", PlannerAlgorithmName(planner.algorithm),
            " plans over Rao-Blackwellized particles and needs filter kind rbpf"));
      }
      break;
    default:
      return absl::InvalidArgumentError("filter: unknown kind");
  }
  return planner.Validate();
}

absl::StatusOr<std::unique_ptr<PlanningAgent>> PlanningAgent::Create(
    const AgentConfig& config, std::shared_ptr<QuadratureRuleCache> rules) {
  if (absl::Status status = config.Validate(); !status.ok()) return status;
  if (rules == nullptr) return absl::InvalidArgumentError("rules: must not be null");
  absl::StatusOr<LocalizationModel> model_or = LocalizationModel::Create(config.scenario);
  if (!model_or.ok()) return model_or.status();
  auto model = std::make_shared<const LocalizationModel>(*std::move(model_or));
  absl::StatusOr<Planner<LocalizationModel>> planner =
      Planner<LocalizationModel>::Create(model, config.planner, std::move(rules));
  if (!planner.ok()) return planner.status();
  const uint64_t filter_seed = FilterSeed(config.seed);
  if (config.filter == FilterKind::kRbpf) {
    auto filter = RbParticleFilter<LocalizationModel>::Create(model, config.rbpf, filter_seed);
    if (!filter.ok()) return filter.status();
    return std::unique_ptr<PlanningAgent>(std::make_unique<RbpfAgent<LocalizationModel>>(
        config, *std::move(filter), *std::move(planner)));
  }
  auto filter = SirParticleFilter<LocalizationModel>::Create(model, config.sirpf, filter_seed);
  if (!filter.ok()) return filter.status();
  return std::unique_ptr<PlanningAgent>(std::make_unique<SirpfAgent<LocalizationModel>>(
      config, *std::move(filter), *std::move(planner)));
}

absl::StatusOr<std::unique_ptr<PlanningAgent>> PlanningAgent::Restore(
    const AgentConfig& config, std::shared_ptr<QuadratureRuleCache> rules,
    const FilterSnapshot& snapshot) {
  // The model, the planner and a filter of the config's size, whose initial
  // belief the snapshot's then replaces.
  absl::StatusOr<std::unique_ptr<PlanningAgent>> agent = Create(config, std::move(rules));
  if (!agent.ok()) return agent.status();
  if (absl::Status status = (*agent)->RestoreBelief(snapshot); !status.ok()) return status;
  return agent;
}

}  // namespace rbplan
