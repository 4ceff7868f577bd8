// Model plug-ins for the loader's and the contract checker's tests, one
// source compiled once per fixture (-DRBPLAN_FIXTURE_<NAME>): a small
// correct model (a robot on a line, x sampled, a beacon b analytic, the
// offset b - x observed), the same with its own full-state views (VIEWS),
// and variants that each break one rule.

#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "core/plugin/model_plugin.h"

namespace fixture {

using rbplan::plugin::ConstVector;
using rbplan::plugin::Matrix;
using rbplan::plugin::Model;
using rbplan::plugin::Parameter;
using rbplan::plugin::Random;
using rbplan::plugin::Shape;
using rbplan::plugin::StepOutcome;
using rbplan::plugin::Vector;

#ifdef RBPLAN_FIXTURE_SHARED_STATE
// Shared by every model of the library: what the contract forbids.
double g_drift = 0.0;
#endif

class LineModel final : public Model {
 public:
  explicit LineModel(double noise) : noise_(noise) {}
  Shape shape() const override {
    Shape s;
    s.sampled_dim = 1;
    s.analytic_dim = 1;
    s.observation_dim = 1;
    s.num_actions = 3;
    s.num_terminal_events = 1;
    s.max_steps = 20;
    s.discount = 0.9;
#ifdef RBPLAN_FIXTURE_HUGE_SHAPE
    s.analytic_dim = 1000;
#endif
    return s;
  }
  const char* ActionName(int action) const override {
    static const char* const kNames[] = {"left", "stay", "right"};
    return kNames[action];
  }
  const char* TerminalEventName(int) const override { return "found"; }
  double TerminalEventReward(int) const override { return 10.0; }
  const char* StateComponentName(int component) const override {
    return component == 0 ? "x" : "b";
  }
#ifdef RBPLAN_FIXTURE_ANGLE
  // x is a heading and the offset a bearing: the host wraps both
  // (tests/sim/plugin_world_test.cc).
  bool StateComponentIsAngle(int component) const override { return component == 0; }
  bool ObservationComponentIsAngle(int /*component*/) const override { return true; }
#endif
  void SampleInitialSampled(Random& random, Vector sampled) const override {
#ifdef RBPLAN_FIXTURE_NONDETERMINISTIC
    sampled(0) = std::rand() / static_cast<double>(RAND_MAX);
    (void)random;
#else
    sampled(0) = 0.1 * random.Normal();
#endif
  }
  void InitialAnalytic(Vector mean, Matrix covariance) const override {
    mean(0) = 4.0;
    covariance(0, 0) = 4.0;
  }
  void SampleSampledTransition(ConstVector sampled, int action, Random& random,
                               Vector sampled_next) const override {
    sampled_next(0) = sampled(0) + (action - 1) + 0.1 * random.Normal();
#ifdef RBPLAN_FIXTURE_SHARED_STATE
    g_drift += 1e-3;
    sampled_next(0) += g_drift;
#endif
  }
  void AnalyticTransition(ConstVector, ConstVector, int, Matrix f, Vector b,
                          Matrix q) const override {
    f(0, 0) = 1.0;
    b(0) = 0.0;
    q(0, 0) = 0.0;
  }
  void Measure(ConstVector sampled, ConstVector analytic, Vector observation) const override {
    observation(0) = analytic(0) - sampled(0);
#ifdef RBPLAN_FIXTURE_NAN
    if (std::abs(sampled(0)) > 0.5) observation(0) = std::nan("");
#endif
  }
  void ObservationNoise(ConstVector, Matrix r) const override { r(0, 0) = noise_; }
  std::string CheckObservation(ConstVector observation) const override {
#ifdef RBPLAN_FIXTURE_ACCEPTS_NAN
    (void)observation;
    return "";
#else
    return std::isfinite(observation(0)) ? "" : "observation[0]: must be finite";
#endif
  }
  StepOutcome EvaluateStep(ConstVector sampled_next, ConstVector analytic_next,
                           int) const override {
    StepOutcome outcome;
    outcome.running_reward = -0.1;
    if (std::abs(analytic_next(0) - sampled_next(0)) < 0.5) outcome.terminal_event = 0;
    return outcome;
  }

#if defined(RBPLAN_FIXTURE_VIEWS) || defined(RBPLAN_FIXTURE_WRONG_VIEWS) || \
    defined(RBPLAN_FIXTURE_WRONG_LIKELIHOOD) || defined(RBPLAN_FIXTURE_PARTIAL_VIEWS)
  // The full-state views, the distribution the parts above describe (with
  // one thing wrong in the WRONG_ fixtures).
  void SampleTransition(ConstVector state, int action, Random& random,
                        Vector state_next) const override {
    state_next(0) = state(0) + (action - 1) + 0.1 * random.Normal();
    state_next(1) = state(1);
  }
  void SampleObservation(ConstVector state, Random& random, Vector observation) const override {
#ifdef RBPLAN_FIXTURE_WRONG_VIEWS
    const double stddev = 2.0 * std::sqrt(noise_);  // twice the sensor's
#else
    const double stddev = std::sqrt(noise_);
#endif
    observation(0) = state(1) - state(0) + stddev * random.Normal();
  }
  double ObservationLogLikelihood(ConstVector observation, ConstVector state) const override {
    const double e = observation(0) - (state(1) - state(0));
#ifdef RBPLAN_FIXTURE_WRONG_LIKELIHOOD
    return -0.5 * e * e / noise_;  // the normalizing constant forgotten
#else
    return -0.5 * (e * e / noise_ + std::log(2.0 * M_PI * noise_));
#endif
  }
#endif

 private:
  const double noise_;
};

struct Family {
#ifdef RBPLAN_FIXTURE_NAME
  static constexpr const char* kName = RBPLAN_FIXTURE_NAME;
#else
  static constexpr const char* kName = "line";
#endif
  static constexpr const char* kVersion = "0.1.0";
  static constexpr const char* kDescription = "a test model";
  static constexpr bool kHasRolloutPolicy = false;
  static constexpr bool kHasLeafValue = false;
#if defined(RBPLAN_FIXTURE_VIEWS) || defined(RBPLAN_FIXTURE_WRONG_VIEWS) || \
    defined(RBPLAN_FIXTURE_WRONG_LIKELIHOOD) || defined(RBPLAN_FIXTURE_PARTIAL_VIEWS)
  static constexpr bool kHasFullStateViews = true;
  using ModelType = LineModel;
#endif
  static const std::vector<Parameter>& Parameters() {
    static const std::vector<Parameter> parameters = {
#ifdef RBPLAN_FIXTURE_BAD_DEFAULT
        {"noise", "offset noise variance", 50.0, 0.01, 10.0},
#else
        {"noise", "offset noise variance", 0.25, 0.01, 10.0},
#endif
        {"rooms", "a whole number", 3, 1, 9, true},
    };
    return parameters;
  }
  static std::unique_ptr<Model> Create(const std::vector<double>& values, std::string* error) {
    if (values[1] == 7) {
      *error = "rooms: 7 rooms make no floor plan";
      return nullptr;
    }
    return std::make_unique<LineModel>(values[0]);
  }
};

}  // namespace fixture

#if defined(RBPLAN_FIXTURE_WRONG_ABI)
// A table as a plug-in built for another ABI version would export it.
extern "C" __attribute__((visibility("default"))) const rbplan_model_plugin*
rbplan_get_model_plugin(void) {
  static rbplan_model_plugin table = ::rbplan::plugin::internal::Table<fixture::Family>::Get();
  table.abi_version = RBPLAN_MODEL_ABI_VERSION + 98;
  return &table;
}
#elif defined(RBPLAN_FIXTURE_MISSING_FUNCTION)
extern "C" __attribute__((visibility("default"))) const rbplan_model_plugin*
rbplan_get_model_plugin(void) {
  static rbplan_model_plugin table = ::rbplan::plugin::internal::Table<fixture::Family>::Get();
  table.measure = nullptr;
  return &table;
}
#elif defined(RBPLAN_FIXTURE_PARTIAL_VIEWS)
// A sampler of the full-state views without the other two.
extern "C" __attribute__((visibility("default"))) const rbplan_model_plugin*
rbplan_get_model_plugin(void) {
  static rbplan_model_plugin table = ::rbplan::plugin::internal::Table<fixture::Family>::Get();
  table.sample_observation = nullptr;
  table.observation_log_likelihood = nullptr;
  return &table;
}
#elif defined(RBPLAN_FIXTURE_V1_TABLE)
// A table as a plug-in built before the fields added to version 1's end
// exports it: table_size stops before them. What lies beyond it here is
// not a function (the host must not read it).
extern "C" __attribute__((visibility("default"))) const rbplan_model_plugin*
rbplan_get_model_plugin(void) {
  static rbplan_model_plugin table = [] {
    rbplan_model_plugin t = ::rbplan::plugin::internal::Table<fixture::Family>::Get();
    t.table_size = RBPLAN_MODEL_PLUGIN_TABLE_SIZE_V1;
    std::memset(reinterpret_cast<char*>(&t) + RBPLAN_MODEL_PLUGIN_TABLE_SIZE_V1, 0x5a,
                sizeof t - RBPLAN_MODEL_PLUGIN_TABLE_SIZE_V1);
    return t;
  }();
  return &table;
}
#elif defined(RBPLAN_FIXTURE_SHORT_TABLE)
// A table that ends before version 1's last required field.
extern "C" __attribute__((visibility("default"))) const rbplan_model_plugin*
rbplan_get_model_plugin(void) {
  static rbplan_model_plugin table = ::rbplan::plugin::internal::Table<fixture::Family>::Get();
  table.table_size = offsetof(rbplan_model_plugin, leaf_value);
  return &table;
}
#elif defined(RBPLAN_FIXTURE_NO_ENTRY)
// Exports something, but not the entry point.
extern "C" __attribute__((visibility("default"))) int not_a_model(void) { return 1; }
#else
RBPLAN_MODEL_PLUGIN(fixture::Family)
#endif
