#ifndef RBPLAN_CORE_PLANNERS_PLANNER_H_
#define RBPLAN_CORE_PLANNERS_PLANNER_H_

// The planner: one entry point for the five tree searches of
// docs/ARCHITECTURE.md, Planners, templated over the model (static
// polymorphism down to every step).
//
//   auto planner = Planner<LocalizationModel>::Create(model, options, cache);
//   auto plan = planner->PlanFromRb(rbpf.particles(), rbpf.weights(),
//                                   rbpf.options().ukf, budget, seed, -1);
//
// PlanFromRb starts from a Rao-Blackwellized belief and runs any algorithm:
// RB-POMCPOW and RB-POMCP search over the RB particles themselves; POMCPOW,
// POMCPOW-RB-sampled and POMCP search over full states, drawing at each
// iteration a particle by weight and then s^α ~ N(μ, Σ) from its Gaussian
// (the paper's third arm). PlanFromStates starts from full-state particles
// (an SIR belief) and runs POMCPOW or POMCP.
//
// A Planner is immutable after Create; its Plan methods are const and may be
// called from several threads at once. Each call builds its trees, searches
// and frees them: nothing is kept between plans.

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "core/filters/filter_step.h"
#include "core/filters/rb_particle.h"
#include "core/filters/ukf.h"
#include "core/math/rng.h"
#include "core/planners/plan_result.h"
#include "core/planners/planner_budget.h"
#include "core/planners/planner_options.h"
#include "core/planners/pomcp.h"
#include "core/planners/pomcpow.h"
#include "core/planners/quadrature_source.h"
#include "core/planners/rb_pomcp.h"
#include "core/planners/rb_pomcpow.h"
#include "core/planners/rollout.h"
#include "core/planners/root_belief.h"
#include "core/planners/root_parallel.h"
#include "core/planners/search_terminator.h"
#include "core/planners/tree_searches.h"
#include "core/quadrature/rule_cache.h"

namespace rbplan {

template <typename Model>
class Planner {
 public:
  using Particle = RbParticle<Model>;
  using State = typename Model::State;
  using Ukf = AlphaUkf<Model>;
  using RuleSource = AlphaQuadratureSource<Model>;

  // Validates the options and fetches the deterministic quadrature rules
  // from `cache` (built there once; at the model's run-time dimension of
  // s^α for a dynamic model). A null cache gets a private one.
  static absl::StatusOr<Planner> Create(std::shared_ptr<const Model> model,
                                        const PlannerOptions& options,
                                        std::shared_ptr<QuadratureRuleCache> cache) {
    if (model == nullptr) return absl::InvalidArgumentError("model: must not be null");
    if (absl::Status status = ValidateModelDimensions(*model); !status.ok()) return status;
    if (absl::Status status = options.Validate(); !status.ok()) return status;
    if (cache == nullptr) cache = std::make_shared<QuadratureRuleCache>();
    const int alpha_dim = AlphaDim(*model);
    absl::StatusOr<RuleSource> simulate_rule =
        RuleSource::Create(options.simulate_quadrature, *cache, alpha_dim);
    if (!simulate_rule.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("planner.simulate_quadrature: ", simulate_rule.status().message()));
    }
    absl::StatusOr<RuleSource> rollout_rule =
        RuleSource::Create(options.rollout_quadrature, *cache, alpha_dim);
    if (!rollout_rule.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("planner.rollout_quadrature: ", rollout_rule.status().message()));
    }
    return Planner(std::move(model), options, *std::move(simulate_rule), *std::move(rollout_rule));
  }

  // Plans from an RB belief (`weights` need not be normalized). `tree_depth`
  // >= 0 returns each tree flattened down to belief nodes of that depth; -1
  // returns none. INVALID_ARGUMENT for a bad belief, UKF options or
  // tree_depth; CANCELLED if cancelled before the first iteration.
  absl::StatusOr<PlanResult> PlanFromRb(const std::vector<Particle>& particles,
                                        const std::vector<double>& weights,
                                        const UkfOptions& ukf_options, const PlannerBudget& budget,
                                        uint64_t seed, int tree_depth) const {
    const PlanStart start(budget);
    if (absl::Status s = CheckTreeDepth(tree_depth); !s.ok()) return s;
    if (absl::Status s = planner_internal::ValidateBeliefWeights(weights, particles.size());
        !s.ok()) {
      return s;
    }
    if (absl::Status s = planner_internal::ValidateRbParticles<Model>(particles); !s.ok()) {
      return s;
    }
    if (absl::Status s = planner_internal::ValidateRbParticleSizes(*model_, particles); !s.ok()) {
      return s;
    }
    const int alpha_dim = AlphaDim(*model_);
    if (absl::Status s = ukf_options.Validate(alpha_dim); !s.ok()) return s;
    const planner_internal::WeightedIndexSampler sampler(weights);
    const Ukf ukf(ukf_options, alpha_dim);
    const auto draw_particle = [&](Rng& rng) -> const Particle& {
      return particles[static_cast<size_t>(sampler.Sample(rng))];
    };
    const auto draw_state = [&](Rng& rng) -> State {
      return planner_internal::SampleFullState(
          *model_, particles[static_cast<size_t>(sampler.Sample(rng))], rng);
    };
    switch (options_.algorithm) {
      case PlannerAlgorithm::kRbPomcpow:
      case PlannerAlgorithm::kRbPomcp:
        // The RB searches' UKF work runs at a compile-time observation
        // length for the common ones, chosen once per plan — the lengths
        // RbParticleFilter::Update chooses once per step (6, 8, 16: J = 3, 4,
        // 8 landmarks of the localization model); any other length, and a
        // model without the fixed-size measurement functions, takes the
        // run-time-sized path.
        if constexpr (!HasFixedSizeMeasurement<Model>::value) {
          return RunRb<Eigen::Dynamic>(start, budget, seed, tree_depth, draw_particle, ukf);
        } else {
          switch (model_->observation_dim()) {
            case 6:
              return RunRb<6>(start, budget, seed, tree_depth, draw_particle, ukf);
            case 8:
              return RunRb<8>(start, budget, seed, tree_depth, draw_particle, ukf);
            case 16:
              return RunRb<16>(start, budget, seed, tree_depth, draw_particle, ukf);
            default:
              return RunRb<Eigen::Dynamic>(start, budget, seed, tree_depth, draw_particle, ukf);
          }
        }
      case PlannerAlgorithm::kPomcpow:
      case PlannerAlgorithm::kPomcpowRbSampled:
        return RunPomcpow(start, budget, seed, tree_depth, draw_state);
      case PlannerAlgorithm::kPomcp:
        return RunPomcp(start, budget, seed, tree_depth, draw_state);
    }
    return absl::InternalError("planner.algorithm: not a PlannerAlgorithm");
  }

  // Plans from full-state particles with POMCPOW or POMCP; INVALID_ARGUMENT
  // for the algorithms that need an RB belief.
  absl::StatusOr<PlanResult> PlanFromStates(const std::vector<State>& states,
                                            const std::vector<double>& weights,
                                            const PlannerBudget& budget, uint64_t seed,
                                            int tree_depth) const {
    const PlanStart start(budget);
    if (NeedsRbBelief(options_.algorithm)) {
      return absl::InvalidArgumentError(
          absl::StrCat("planner.algorithm: ", PlannerAlgorithmName(options_.algorithm),
                       " plans from a Rao-Blackwellized belief; use PlanFromRb"));
    }
    if (absl::Status s = CheckTreeDepth(tree_depth); !s.ok()) return s;
    if (absl::Status s = planner_internal::ValidateBeliefWeights(weights, states.size()); !s.ok()) {
      return s;
    }
    if (absl::Status s = planner_internal::ValidateStates<Model>(states); !s.ok()) return s;
    if (absl::Status s = planner_internal::ValidateStateSizes(*model_, states); !s.ok()) return s;
    const planner_internal::WeightedIndexSampler sampler(weights);
    const auto draw_state = [&](Rng& rng) -> const State& {
      return states[static_cast<size_t>(sampler.Sample(rng))];
    };
    if (options_.algorithm == PlannerAlgorithm::kPomcp) {
      return RunPomcp(start, budget, seed, tree_depth, draw_state);
    }
    return RunPomcpow(start, budget, seed, tree_depth, draw_state);
  }

  const PlannerOptions& options() const { return options_; }
  const Model& model() const { return *model_; }

 private:
  Planner(std::shared_ptr<const Model> model, const PlannerOptions& options,
          RuleSource simulate_rule, RuleSource rollout_rule)
      : model_(std::move(model)),
        options_(options),
        simulate_rule_(std::move(simulate_rule)),
        rollout_rule_(std::move(rollout_rule)) {}

  static absl::Status CheckTreeDepth(int tree_depth) {
    return planner_internal::CheckTreeDepth(tree_depth);
  }

  planner_internal::RolloutSettings RolloutSettingsFromOptions() const {
    planner_internal::RolloutSettings settings;
    settings.leaf = options_.leaf_value;
    settings.policy = options_.rollout_policy;
    settings.condition_on_survival = options_.condition_on_survival;
    settings.max_steps = options_.max_rollout_depth;
    settings.discount = model_->discount();
    settings.epsilon = options_.discount_epsilon;
    return settings;
  }

  planner_internal::PomcpowParameters PomcpowParametersFromOptions() const {
    return planner_internal::PomcpowParametersOf(options_, model_->num_actions(),
                                                 model_->discount());
  }

  planner_internal::PomcpParameters PomcpParametersFromOptions() const {
    return planner_internal::PomcpParametersOf(options_, model_->num_actions(), model_->discount());
  }

  // RB-POMCPOW (Algorithm 2) or RB-POMCP (the appendix) at observation
  // length M (PlanFromRb's dispatch).
  template <int M, typename DrawParticle>
  absl::StatusOr<PlanResult> RunRb(const PlanStart& start, const PlannerBudget& budget,
                                   uint64_t seed, int tree_depth, const DrawParticle& draw_particle,
                                   const Ukf& ukf) const {
    if (options_.algorithm == PlannerAlgorithm::kRbPomcp) {
      return Run(start, budget, seed, tree_depth, draw_particle, [&](int64_t iterations) {
        return planner_internal::RbPomcpSearch<Model, M>(
            planner_internal::RbPomcpStepper<Model, M>(
                model_.get(), &ukf, simulate_rule_.ForSearch(), rollout_rule_.ForSearch(),
                RolloutSettingsFromOptions()),
            PomcpParametersFromOptions(), model_->observation_dim(), iterations);
      });
    }
    return Run(start, budget, seed, tree_depth, draw_particle, [&](int64_t iterations) {
      return planner_internal::RbPomcpowSearch<Model, M>(
          planner_internal::RbPomcpowStepper<Model, M>(
              model_.get(), &ukf, simulate_rule_.ForSearch(), rollout_rule_.ForSearch(),
              RolloutSettingsFromOptions()),
          PomcpowParametersFromOptions(), model_->observation_dim(), iterations);
    });
  }

  template <typename DrawState>
  absl::StatusOr<PlanResult> RunPomcpow(const PlanStart& start, const PlannerBudget& budget,
                                        uint64_t seed, int tree_depth,
                                        const DrawState& draw_state) const {
    return Run(start, budget, seed, tree_depth, draw_state, [&](int64_t iterations) {
      return planner_internal::StatePomcpowSearch<Model>(
          planner_internal::PomcpowStepper<Model>(model_.get(), RolloutSettingsFromOptions()),
          PomcpowParametersFromOptions(), model_->observation_dim(), iterations);
    });
  }

  template <typename DrawState>
  absl::StatusOr<PlanResult> RunPomcp(const PlanStart& start, const PlannerBudget& budget,
                                      uint64_t seed, int tree_depth,
                                      const DrawState& draw_state) const {
    return Run(start, budget, seed, tree_depth, draw_state, [&](int64_t iterations) {
      return planner_internal::StatePomcpSearch<Model>(
          planner_internal::PomcpStepper<Model>(model_.get(), RolloutSettingsFromOptions()),
          PomcpParametersFromOptions(), model_->observation_dim(), iterations);
    });
  }

  template <typename DrawRoot, typename MakeSearch>
  absl::StatusOr<PlanResult> Run(const PlanStart& start, const PlannerBudget& budget, uint64_t seed,
                                 int tree_depth, const DrawRoot& draw_root,
                                 const MakeSearch& make_search) const {
    return planner_internal::RunTreeSearches(options_, start, budget, seed, tree_depth, draw_root,
                                             make_search);
  }

  std::shared_ptr<const Model> model_;
  PlannerOptions options_;
  RuleSource simulate_rule_;
  RuleSource rollout_rule_;
};

}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_PLANNER_H_
