#ifndef RBPLAN_CORE_PLUGIN_PLUGIN_MODEL_H_
#define RBPLAN_CORE_PLUGIN_PLUGIN_MODEL_H_

// The host's side of a model plug-in (docs/MODELS.md): a family, the table
// a plug-in exported (model_plugin_abi.h) checked once, and a model, one
// instance of the family made from parameter values checked against the
// family's schema. No loading here (the core does no I/O): whoever opened
// the library (plugins/model_plugin_library.h) hands over the table and a
// handle that keeps the library mapped as long as a family or model lives.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/math/rng.h"
#include "core/plugin/model_plugin_abi.h"

namespace rbplan {

// rbplan_random over one of the core's streams (the plug-in draws from the
// host's seeded Rng, so that a seed fixes everything).
class PluginRandom {
 public:
  explicit PluginRandom(Rng* rng);
  rbplan_random* get() { return &random_; }

 private:
  rbplan_random random_;
};

struct PluginParameter {
  std::string name;
  std::string description;
  double default_value = 0.0;
  double minimum = 0.0;
  double maximum = 0.0;
  bool integer = false;
};

class PluginModel;

class PluginModelFamily : public std::enable_shared_from_this<PluginModelFamily> {
 public:
  // Checks `table` (its ABI version first, then every field: names, the
  // parameter schema, the functions that must be there) and copies what it
  // describes. FAILED_PRECONDITION naming `origin` (the library's path) and
  // what is wrong; a table of another ABI version names both versions.
  static absl::StatusOr<std::shared_ptr<const PluginModelFamily>> FromTable(
      const rbplan_model_plugin* table, std::shared_ptr<const void> library, std::string origin);

  const std::string& name() const { return name_; }
  const std::string& version() const { return version_; }
  const std::string& description() const { return description_; }
  const std::string& origin() const { return origin_; }
  const std::vector<PluginParameter>& parameters() const { return parameters_; }
  bool has_rollout_policy() const { return table_.rollout_action != nullptr; }
  bool has_leaf_value() const { return table_.leaf_value != nullptr; }
  // The plug-in gives the full-state views itself (model_plugin_abi.h); else
  // BoundedPluginRbModel makes them from the Rao-Blackwell parts.
  bool has_full_state_views() const { return table_.sample_transition != nullptr; }

  // Every parameter's value: those given by name, the defaults for the
  // rest, each checked (finite, within its bounds, whole if an integer).
  // INVALID_ARGUMENT naming `field` + ".name" for an unknown name or a
  // bad value.
  absl::StatusOr<std::vector<double>> ResolveParameters(const std::map<std::string, double>& given,
                                                        const std::string& field) const;

  // A model of these parameter values (from ResolveParameters): the
  // plug-in's create, then its shape checked against the host's bounds
  // (RBPLAN_MODEL_MAX_*). INVALID_ARGUMENT with the plug-in's message naming
  // `field` when it refuses the values; FAILED_PRECONDITION when it returns
  // a shape out of bounds (the plug-in is wrong, not the caller).
  absl::StatusOr<std::shared_ptr<const PluginModel>> Create(const std::vector<double>& values,
                                                            const std::string& field) const;

 private:
  PluginModelFamily() = default;
  friend class PluginModel;

  // The plug-in's table, copied (a shorter table of version 1 with the
  // fields added at its end zero, so absent).
  rbplan_model_plugin table_{};
  std::shared_ptr<const void> library_;
  std::string origin_;
  std::string name_;
  std::string version_;
  std::string description_;
  std::vector<PluginParameter> parameters_;
};

// One model: the plug-in's instance, destroyed with the last reference. The
// functions forward to the table, on the host's arrays; sizes are the
// shape's (every array must hold that many values).
class PluginModel {
 public:
  ~PluginModel();
  PluginModel(const PluginModel&) = delete;
  PluginModel& operator=(const PluginModel&) = delete;

  const PluginModelFamily& family() const { return *family_; }
  const rbplan_model_shape& shape() const { return shape_; }
  const std::vector<double>& parameter_values() const { return values_; }
  const std::string& action_name(int action) const { return action_names_[action]; }
  const std::string& terminal_event_name(int event) const { return event_names_[event]; }
  double terminal_event_reward(int event) const { return event_rewards_[event]; }
  const std::string& state_component_name(int component) const {
    return component_names_[component];
  }
  bool state_component_is_angle(int component) const { return state_angles_[component]; }
  bool observation_component_is_angle(int component) const {
    return observation_angles_[component];
  }

  void SampleInitialSampled(Rng& rng, double* sampled) const {
    PluginRandom random(&rng);
    table().sample_initial_sampled(model_, random.get(), sampled);
  }
  void InitialAnalytic(double* mean, double* covariance) const {
    table().initial_analytic(model_, mean, covariance);
  }
  void SampleSampledTransition(const double* sampled, int action, Rng& rng,
                               double* sampled_next) const {
    PluginRandom random(&rng);
    table().sample_sampled_transition(model_, sampled, action, random.get(), sampled_next);
  }
  void AnalyticTransition(const double* sampled, const double* sampled_next, int action, double* f,
                          double* b, double* q) const {
    table().analytic_transition(model_, sampled, sampled_next, action, f, b, q);
  }
  void Measure(const double* sampled, const double* analytic, double* observation) const {
    table().measure(model_, sampled, analytic, observation);
  }
  void ObservationNoise(const double* sampled, double* r) const {
    table().observation_noise(model_, sampled, r);
  }
  // OK, or INVALID_ARGUMENT with the plug-in's reason.
  absl::Status CheckObservation(const double* observation) const;
  rbplan_step_outcome EvaluateStep(const double* sampled_next, const double* analytic_next,
                                   int action) const {
    rbplan_step_outcome outcome{0.0, -1};
    table().evaluate_step(model_, sampled_next, analytic_next, action, &outcome);
    return outcome;
  }
  // Only when family().has_rollout_policy() / has_leaf_value().
  int RolloutAction(const double* sampled, const double* analytic_mean) const {
    return table().rollout_action(model_, sampled, analytic_mean);
  }
  double LeafValue(const double* sampled, const double* analytic) const {
    return table().leaf_value(model_, sampled, analytic);
  }
  // Only when family().has_full_state_views(). A state is sampled_dim +
  // analytic_dim values, the sampled components first.
  void SampleTransition(const double* state, int action, Rng& rng, double* state_next) const {
    PluginRandom random(&rng);
    table().sample_transition(model_, state, action, random.get(), state_next);
  }
  void SampleObservation(const double* state, Rng& rng, double* observation) const {
    PluginRandom random(&rng);
    table().sample_observation(model_, state, random.get(), observation);
  }
  double ObservationLogLikelihood(const double* observation, const double* state) const {
    return table().observation_log_likelihood(model_, observation, state);
  }

 private:
  friend class PluginModelFamily;
  PluginModel() = default;

  // The family's table: the family (and its library) lives as long as
  // its models.
  const rbplan_model_plugin& table() const { return family_->table_; }

  std::shared_ptr<const PluginModelFamily> family_;
  void* model_ = nullptr;
  rbplan_model_shape shape_{};
  std::vector<double> values_;
  std::vector<std::string> action_names_;
  std::vector<std::string> event_names_;
  std::vector<double> event_rewards_;
  std::vector<std::string> component_names_;
  std::vector<bool> state_angles_;
  std::vector<bool> observation_angles_;
};

}  // namespace rbplan

#endif  // RBPLAN_CORE_PLUGIN_PLUGIN_MODEL_H_
