#ifndef RBPLAN_CORE_PLUGIN_MODEL_PLUGIN_H_
#define RBPLAN_CORE_PLUGIN_MODEL_PLUGIN_H_

// Writing a model plug-in in C++ (docs/MODELS.md). A plug-in implements
// rbplan::plugin::Model for one parameter set and a family struct that names
// the model and makes it from parameter values, then exports the family:
//
//   struct MyFamily {
//     static constexpr const char* kName = "my-model";
//     static constexpr const char* kVersion = "1.0.0";
//     static constexpr const char* kDescription = "what it models, in a line";
//     static constexpr bool kHasRolloutPolicy = false;  // Model::RolloutAction
//     static constexpr bool kHasLeafValue = false;      // Model::LeafValue
//     // Optional: Model::SampleTransition, SampleObservation and
//     // ObservationLogLikelihood (default false: the host composes them).
//     static constexpr bool kHasFullStateViews = false;
//     // Optional: the class Create returns, declared `final`, so that the
//     // table calls it directly rather than through the vtable (default
//     // rbplan::plugin::Model; Create is checked to return one).
//     using ModelType = MyModel;
//     static const std::vector<rbplan::plugin::Parameter>& Parameters();
//     // A model from the values (in Parameters()' order, each within its
//     // bounds), or null with *error naming the parameter.
//     static std::unique_ptr<rbplan::plugin::Model> Create(
//         const std::vector<double>& values, std::string* error);
//   };
//   RBPLAN_MODEL_PLUGIN(MyFamily)
//
// This header is compiled into the plug-in, by the plug-in's compiler: only
// the C table of model_plugin_abi.h crosses into the server, so C++
// exceptions and classes never do. An exception thrown by Create becomes its
// error; one thrown by any other function ends the process (they are
// noexcept at the boundary), as a crash in the model would.
//
// Vectors and matrices are Eigen maps of the host's arrays, already sized:
// write every coefficient of an output. Each function's contract is that of
// the table's entry of the same name in model_plugin_abi.h.

#include <Eigen/Core>
#include <algorithm>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/plugin/model_plugin_abi.h"

namespace rbplan::plugin {

using ConstVector = Eigen::Map<const Eigen::VectorXd>;
using Vector = Eigen::Map<Eigen::VectorXd>;
using Matrix = Eigen::Map<Eigen::MatrixXd>;

// The host's seeded stream: the only randomness a model may use.
class Random {
 public:
  explicit Random(rbplan_random* random) : random_(random) {}
  double Uniform() { return random_->uniform(random_->state); }  // in [0, 1)
  double Normal() { return random_->normal(random_->state); }    // N(0, 1)

 private:
  rbplan_random* random_;
};

struct Parameter {
  const char* name;
  const char* description;
  double default_value;
  double minimum;
  double maximum;
  bool integer = false;
};

struct Shape {
  int sampled_dim = 0;
  int analytic_dim = 0;
  int observation_dim = 0;
  int num_actions = 0;
  int num_terminal_events = 0;
  int max_steps = 0;
  double discount = 1.0;
};

struct StepOutcome {
  double running_reward = 0.0;
  int terminal_event = -1;  // -1: the episode goes on
};

class Model {
 public:
  virtual ~Model() = default;

  virtual Shape shape() const = 0;
  virtual const char* ActionName(int action) const = 0;
  virtual const char* TerminalEventName(int event) const = 0;
  virtual double TerminalEventReward(int event) const = 0;
  virtual const char* StateComponentName(int component) const = 0;
  virtual bool StateComponentIsAngle(int /*component*/) const { return false; }
  virtual bool ObservationComponentIsAngle(int /*component*/) const { return false; }

  virtual void SampleInitialSampled(Random& random, Vector sampled) const = 0;
  virtual void InitialAnalytic(Vector mean, Matrix covariance) const = 0;
  virtual void SampleSampledTransition(ConstVector sampled, int action, Random& random,
                                       Vector sampled_next) const = 0;
  virtual void AnalyticTransition(ConstVector sampled, ConstVector sampled_next, int action,
                                  Matrix f, Vector b, Matrix q) const = 0;
  virtual void Measure(ConstVector sampled, ConstVector analytic, Vector observation) const = 0;
  virtual void ObservationNoise(ConstVector sampled, Matrix r) const = 0;
  // Empty when the observation is one the sensor can give; else why not,
  // naming the component ("observation[2]: ...").
  virtual std::string CheckObservation(ConstVector observation) const = 0;
  virtual StepOutcome EvaluateStep(ConstVector sampled_next, ConstVector analytic_next,
                                   int action) const = 0;

  // Called only when the family says it has them.
  virtual int RolloutAction(ConstVector /*sampled*/, ConstVector /*analytic_mean*/) const {
    return 0;
  }
  virtual double LeafValue(ConstVector /*sampled*/, ConstVector /*analytic*/) const { return 0.0; }

  // The full-state views (model_plugin_abi.h, sample_transition), called
  // only when the family has kHasFullStateViews. `state` is the sampled
  // components, then the analytic ones.
  virtual void SampleTransition(ConstVector /*state*/, int /*action*/, Random& /*random*/,
                                Vector /*state_next*/) const {}
  virtual void SampleObservation(ConstVector /*state*/, Random& /*random*/,
                                 Vector /*observation*/) const {}
  virtual double ObservationLogLikelihood(ConstVector /*observation*/,
                                          ConstVector /*state*/) const {
    return 0.0;
  }
};

namespace internal {

inline void WriteError(const std::string& message, char* error, size_t error_size) {
  if (error == nullptr || error_size == 0) return;
  const size_t length = std::min(message.size(), error_size - 1);
  std::copy(message.begin(), message.begin() + static_cast<std::ptrdiff_t>(length), error);
  error[length] = '\0';
}

// What `create` hands the host: the model and its shape, read once (every
// function needs the sizes; a virtual call for them each time would cost).
struct Instance {
  std::unique_ptr<Model> model;
  Shape shape;
};

inline const Shape& ShapeOf(const void* model) {
  return static_cast<const Instance*>(model)->shape;
}

// Family::kHasFullStateViews, false when the family does not say.
template <typename Family, typename = void>
struct HasFullStateViews : std::false_type {};
template <typename Family>
struct HasFullStateViews<Family, std::void_t<decltype(Family::kHasFullStateViews)>>
    : std::bool_constant<Family::kHasFullStateViews> {};

// Family::ModelType, Model when the family does not say.
template <typename Family, typename = void>
struct ModelTypeOf {
  using type = Model;
};
template <typename Family>
struct ModelTypeOf<Family, std::void_t<typename Family::ModelType>> {
  using type = typename Family::ModelType;
};

template <typename Family>
struct Table {
  using ModelType = typename ModelTypeOf<Family>::type;
  static_assert(std::is_base_of_v<Model, ModelType>, "ModelType must derive from plugin::Model");

  // The model as its own class (Create checked it is one): a final class's
  // functions are then called directly, not through the vtable.
  static const ModelType& Of(const void* model) {
    return static_cast<const ModelType&>(*static_cast<const Instance*>(model)->model);
  }

  static void* Create(const double* values, char* error, size_t error_size) noexcept {
    try {
      const std::vector<double> given(values, values + Family::Parameters().size());
      std::string why;
      std::unique_ptr<Model> model = Family::Create(given, &why);
      if (model == nullptr) {
        WriteError(why.empty() ? "the parameters make no model" : why, error, error_size);
        return nullptr;
      }
      if (dynamic_cast<const ModelType*>(model.get()) == nullptr) {
        WriteError("the family's Create returned a model that is not its ModelType", error,
                   error_size);
        return nullptr;
      }
      const Shape shape = model->shape();
      return new Instance{std::move(model), shape};
    } catch (const std::exception& exception) {
      WriteError(exception.what(), error, error_size);
    } catch (...) {
      WriteError("the model's Create threw", error, error_size);
    }
    return nullptr;
  }
  static void Destroy(void* model) noexcept { delete static_cast<Instance*>(model); }
  static void GetShape(const void* model, rbplan_model_shape* out) noexcept {
    const Shape& s = ShapeOf(model);
    *out =
        rbplan_model_shape{s.sampled_dim,         s.analytic_dim, s.observation_dim, s.num_actions,
                           s.num_terminal_events, s.max_steps,    s.discount};
  }
  static const char* ActionName(const void* model, int action) noexcept {
    return Of(model).ActionName(action);
  }
  static const char* EventName(const void* model, int event) noexcept {
    return Of(model).TerminalEventName(event);
  }
  static double EventReward(const void* model, int event) noexcept {
    return Of(model).TerminalEventReward(event);
  }
  static const char* ComponentName(const void* model, int component) noexcept {
    return Of(model).StateComponentName(component);
  }
  static int ComponentIsAngle(const void* model, int component) noexcept {
    return Of(model).StateComponentIsAngle(component) ? 1 : 0;
  }
  static int ObservationIsAngle(const void* model, int component) noexcept {
    return Of(model).ObservationComponentIsAngle(component) ? 1 : 0;
  }
  static void SampleInitial(const void* model, rbplan_random* random, double* sampled) noexcept {
    const Shape& s = ShapeOf(model);
    Random stream(random);
    Of(model).SampleInitialSampled(stream, Vector(sampled, s.sampled_dim));
  }
  static void InitialAnalytic(const void* model, double* mean, double* covariance) noexcept {
    const Shape& s = ShapeOf(model);
    Of(model).InitialAnalytic(Vector(mean, s.analytic_dim),
                              Matrix(covariance, s.analytic_dim, s.analytic_dim));
  }
  static void SampledTransition(const void* model, const double* sampled, int action,
                                rbplan_random* random, double* sampled_next) noexcept {
    const Shape& s = ShapeOf(model);
    Random stream(random);
    Of(model).SampleSampledTransition(ConstVector(sampled, s.sampled_dim), action, stream,
                                      Vector(sampled_next, s.sampled_dim));
  }
  static void AnalyticTransition(const void* model, const double* sampled,
                                 const double* sampled_next, int action, double* f, double* b,
                                 double* q) noexcept {
    const Shape& s = ShapeOf(model);
    const int n = s.analytic_dim;
    Of(model).AnalyticTransition(ConstVector(sampled, s.sampled_dim),
                                 ConstVector(sampled_next, s.sampled_dim), action, Matrix(f, n, n),
                                 Vector(b, n), Matrix(q, n, n));
  }
  static void Measure(const void* model, const double* sampled, const double* analytic,
                      double* observation) noexcept {
    const Shape& s = ShapeOf(model);
    Of(model).Measure(ConstVector(sampled, s.sampled_dim), ConstVector(analytic, s.analytic_dim),
                      Vector(observation, s.observation_dim));
  }
  static void ObservationNoise(const void* model, const double* sampled, double* r) noexcept {
    const Shape& s = ShapeOf(model);
    Of(model).ObservationNoise(ConstVector(sampled, s.sampled_dim),
                               Matrix(r, s.observation_dim, s.observation_dim));
  }
  static int CheckObservation(const void* model, const double* observation, char* error,
                              size_t error_size) noexcept {
    const Shape& s = ShapeOf(model);
    const std::string why = Of(model).CheckObservation(ConstVector(observation, s.observation_dim));
    if (why.empty()) return 0;
    WriteError(why, error, error_size);
    return 1;
  }
  static void EvaluateStep(const void* model, const double* sampled_next,
                           const double* analytic_next, int action,
                           rbplan_step_outcome* outcome) noexcept {
    const Shape& s = ShapeOf(model);
    const StepOutcome got =
        Of(model).EvaluateStep(ConstVector(sampled_next, s.sampled_dim),
                               ConstVector(analytic_next, s.analytic_dim), action);
    *outcome = rbplan_step_outcome{got.running_reward, got.terminal_event};
  }
  static int RolloutAction(const void* model, const double* sampled,
                           const double* analytic_mean) noexcept {
    const Shape& s = ShapeOf(model);
    return Of(model).RolloutAction(ConstVector(sampled, s.sampled_dim),
                                   ConstVector(analytic_mean, s.analytic_dim));
  }
  static double LeafValue(const void* model, const double* sampled,
                          const double* analytic) noexcept {
    const Shape& s = ShapeOf(model);
    return Of(model).LeafValue(ConstVector(sampled, s.sampled_dim),
                               ConstVector(analytic, s.analytic_dim));
  }

  static void FullTransition(const void* model, const double* state, int action,
                             rbplan_random* random, double* state_next) noexcept {
    const Shape& s = ShapeOf(model);
    const int n = s.sampled_dim + s.analytic_dim;
    Random stream(random);
    Of(model).SampleTransition(ConstVector(state, n), action, stream, Vector(state_next, n));
  }
  static void FullObservation(const void* model, const double* state, rbplan_random* random,
                              double* observation) noexcept {
    const Shape& s = ShapeOf(model);
    Random stream(random);
    Of(model).SampleObservation(ConstVector(state, s.sampled_dim + s.analytic_dim), stream,
                                Vector(observation, s.observation_dim));
  }
  static double FullLogLikelihood(const void* model, const double* observation,
                                  const double* state) noexcept {
    const Shape& s = ShapeOf(model);
    return Of(model).ObservationLogLikelihood(ConstVector(observation, s.observation_dim),
                                              ConstVector(state, s.sampled_dim + s.analytic_dim));
  }

  static const std::vector<rbplan_model_parameter>& Parameters() {
    static const std::vector<rbplan_model_parameter> parameters = [] {
      std::vector<rbplan_model_parameter> out;
      for (const Parameter& p : Family::Parameters()) {
        out.push_back(rbplan_model_parameter{p.name, p.description, p.default_value, p.minimum,
                                             p.maximum, p.integer ? 1 : 0});
      }
      return out;
    }();
    return parameters;
  }

  static const rbplan_model_plugin& Get() {
    static const rbplan_model_plugin table = [] {
      rbplan_model_plugin t{};
      t.abi_version = RBPLAN_MODEL_ABI_VERSION;
      t.table_size = sizeof(rbplan_model_plugin);
      t.name = Family::kName;
      t.version = Family::kVersion;
      t.description = Family::kDescription;
      t.num_parameters = static_cast<int>(Parameters().size());
      t.parameters = Parameters().data();
      t.create = &Create;
      t.destroy = &Destroy;
      t.shape = &GetShape;
      t.action_name = &ActionName;
      t.terminal_event_name = &EventName;
      t.terminal_event_reward = &EventReward;
      t.state_component_name = &ComponentName;
      t.state_component_is_angle = &ComponentIsAngle;
      t.observation_component_is_angle = &ObservationIsAngle;
      t.sample_initial_sampled = &SampleInitial;
      t.initial_analytic = &InitialAnalytic;
      t.sample_sampled_transition = &SampledTransition;
      t.analytic_transition = &AnalyticTransition;
      t.measure = &Measure;
      t.observation_noise = &ObservationNoise;
      t.check_observation = &CheckObservation;
      t.evaluate_step = &EvaluateStep;
      t.rollout_action = Family::kHasRolloutPolicy ? &RolloutAction : nullptr;
      t.leaf_value = Family::kHasLeafValue ? &LeafValue : nullptr;
      constexpr bool kViews = HasFullStateViews<Family>::value;
      t.sample_transition = kViews ? &FullTransition : nullptr;
      t.sample_observation = kViews ? &FullObservation : nullptr;
      t.observation_log_likelihood = kViews ? &FullLogLikelihood : nullptr;
      return t;
    }();
    return table;
  }
};

}  // namespace internal
}  // namespace rbplan::plugin

// Exports Family as this library's model (one per library).
#define RBPLAN_MODEL_PLUGIN(Family)                                            \
  extern "C" __attribute__((visibility("default"))) const rbplan_model_plugin* \
  rbplan_get_model_plugin(void) {                                              \
    return &::rbplan::plugin::internal::Table<Family>::Get();                  \
  }

#endif  // RBPLAN_CORE_PLUGIN_MODEL_PLUGIN_H_
