#ifndef RBPLAN_WORLD_MODELS_PLUGIN_PLUGIN_WORLD_H_
#define RBPLAN_WORLD_MODELS_PLUGIN_PLUGIN_WORLD_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "Eigen/Dense"
#include "absl/status/statusor.h"
#include "core/agent/scenario.h"
#include "core/math/rng.h"
#include "core/plugin/plugin_model.h"
#include "world/world.h"

namespace rbplan::sim {

// The true world of a plug-in model (docs/MODELS.md, docs/SIMULATOR.md
// "Plug-in models"): the plug-in's own generative model
// (core/plugin/model_plugin_abi.h), stepped with the world's seeded stream.
//
//   start   s^π from sample_initial_sampled, then s^α ~ N(m0, P0) from
//           initial_analytic (analytic_dim standard normals);
//   step    s'^π from sample_sampled_transition; s'^α = F s^α + b + w,
//           w ~ N(0, Q), F, b, Q = analytic_transition(s^π, s'^π, a)
//           (analytic_dim normals); o = h(s'^π, s'^α) + v, v ~ N(0, R(s'^π))
//           (observation_dim normals): the observation is of the state the
//           action led to, with the noise at its sampled part, as
//           core/models/rb_model.h's SampleObservation and the RBPF's
//           correction take it.
//
// The draws come in that order from one Rng(seed), so a seed fixes the
// episode. Angle components (state_component_is_angle,
// observation_component_is_angle) are wrapped to (−π, π] where they are
// drawn, as core/models/plugin/plugin_rb_model.cc wraps the sampled part.
// A Gaussian's factor is Eigen's LLT; a singular but positive semidefinite
// covariance (a noise-free component) falls back to the eigendecomposition;
// a matrix that is not finite, not symmetric or not positive semidefinite is
// the plug-in's fault and is refused (FAILED_PRECONDITION naming it) rather
// than turned into NaN states.
class PluginWorld final : public TrueWorld {
 public:
  // FAILED_PRECONDITION naming the plug-in when its start state is not
  // finite or its initial covariance is not a covariance.
  static absl::StatusOr<std::unique_ptr<PluginWorld>> Create(
      std::shared_ptr<const PluginModel> model, uint64_t seed);

  // INVALID_ARGUMENT for an unknown action, FAILED_PRECONDITION for an
  // episode that has ended or a plug-in that returned what is not a model
  // (non-finite numbers, a Q or R that is not a covariance); the world is
  // then unchanged.
  absl::StatusOr<WorldStep> Step(int action) override;

  const PluginModel& model() const { return *model_; }
  int num_actions() const override { return model_->shape().num_actions; }
  // s^π then s^α, the plug-in's component order (Session.belief's).
  std::vector<double> true_state() const override;
  int max_steps() const override { return model_->shape().max_steps; }
  int steps() const override { return steps_; }
  // kTerminal when a terminal event ended the episode (outcome_name() names
  // it), kStepLimit after max_steps without one.
  EpisodeOutcome outcome() const override { return outcome_; }
  std::string outcome_name() const override;
  // The terminal event that ended the episode, or -1.
  int terminal_event() const { return terminal_event_; }
  double discounted_return() const override { return discounted_return_; }
  double undiscounted_return() const override { return undiscounted_return_; }
  // Unknown: NaN. The ABI gives no bound on the running reward, so nothing
  // the host can compute bounds the return (docs/SIMULATOR.md, "Plug-in
  // models"); NaN says so in every report instead of a number that looks
  // like one.
  double upper_bound() const override;

 private:
  PluginWorld(std::shared_ptr<const PluginModel> model, uint64_t seed);

  // s^π as drawn, its angle components wrapped.
  void WrapSampledAngles(Eigen::VectorXd& sampled) const;

  std::shared_ptr<const PluginModel> model_;
  Rng rng_;
  Eigen::VectorXd sampled_;
  Eigen::VectorXd analytic_;
  int steps_ = 0;
  EpisodeOutcome outcome_ = EpisodeOutcome::kRunning;
  int terminal_event_ = -1;
  double discount_weight_ = 1.0;
  double discounted_return_ = 0.0;
  double undiscounted_return_ = 0.0;
};

// The world of a plug-in model's scenario (core/models/plugin/plugin_scenario.h),
// for WorldFactories: the factory of every plug-in model, whatever its name.
absl::StatusOr<std::unique_ptr<TrueWorld>> MakePluginWorld(const Scenario& scenario, uint64_t seed);

}  // namespace rbplan::sim

#endif  // RBPLAN_WORLD_MODELS_PLUGIN_PLUGIN_WORLD_H_
