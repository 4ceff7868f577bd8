// A d-dimensional light-dark problem as an rbplan model plug-in
// (docs/MODELS.md). The robot is at x in R^d and does not know where; it
// sees its position, o = x + v, v ~ N(0, sigma(x_1)^2 I), through noise that
// grows with the distance of the first coordinate from a light at x_1 = L:
// sigma(x_1) = noise_floor + noise_slope * |x_1 - L|. It moves one unit
// along one axis per step (with a little process noise) and ends the
// episode by declaring that it is at the origin: +goal_reward within
// goal_radius, -miss_penalty outside. Good plans go to the light first,
// where they can see, then home. The 1-D original is Platt et al.'s
// (2010) light-dark domain, as in PFTExperiments' LightDark.
//
// The Rao-Blackwell split (the paper, Section III): x_1 sets the noise, so
// it is the sampled part; given x_1, the other d - 1 coordinates move and
// are seen linearly with Gaussian noise, so they are the analytic part (a
// Kalman filter per particle is exact for them).

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "core/plugin/model_plugin.h"

namespace light_dark {

using rbplan::plugin::ConstVector;
using rbplan::plugin::Matrix;
using rbplan::plugin::Model;
using rbplan::plugin::Parameter;
using rbplan::plugin::Random;
using rbplan::plugin::Shape;
using rbplan::plugin::StepOutcome;
using rbplan::plugin::Vector;

// The parameters, in this order.
enum Index {
  kDimension,
  kLight,
  kNoiseFloor,
  kNoiseSlope,
  kStart,
  kStartStddev,
  kProcessStddev,
  kGoalRadius,
  kGoalReward,
  kMissPenalty,
  kStepCost,
  kDiscount,
  kMaxSteps,
};

// The largest d the "dimension" parameter allows (Parameters()).
constexpr int kMaxDimension = 12;
constexpr double kLogTwoPi = 1.8378770664093454835606594728112;

struct Options {
  int dimension;
  double light, noise_floor, noise_slope, start, start_stddev, process_stddev, goal_radius,
      goal_reward, miss_penalty, step_cost, discount;
  int max_steps;
};

class LightDarkModel final : public Model {
 public:
  // Action 0 declares arrival; 1 + 2i and 2 + 2i move +1 and -1 along axis i.
  explicit LightDarkModel(const Options& options) : options_(options) {
    const int d = options.dimension;
    action_names_.push_back("declare");
    for (int i = 0; i < d; ++i) {
      action_names_.push_back("+x" + std::to_string(i + 1));
      action_names_.push_back("-x" + std::to_string(i + 1));
      component_names_.push_back("x" + std::to_string(i + 1));
    }
  }

  Shape shape() const override {
    const int d = options_.dimension;
    Shape s;
    s.sampled_dim = 1;
    s.analytic_dim = d - 1;
    s.observation_dim = d;
    s.num_actions = 2 * d + 1;
    s.num_terminal_events = 2;
    s.max_steps = options_.max_steps;
    s.discount = options_.discount;
    return s;
  }
  const char* ActionName(int action) const override { return action_names_[action].c_str(); }
  const char* TerminalEventName(int event) const override { return event == 0 ? "goal" : "miss"; }
  double TerminalEventReward(int event) const override {
    return event == 0 ? options_.goal_reward : -options_.miss_penalty;
  }
  const char* StateComponentName(int component) const override {
    return component_names_[component].c_str();
  }

  void SampleInitialSampled(Random& random, Vector sampled) const override {
    sampled(0) = options_.start + options_.start_stddev * random.Normal();
  }
  void InitialAnalytic(Vector mean, Matrix covariance) const override {
    mean.setConstant(options_.start);
    covariance.setIdentity();
    covariance *= options_.start_stddev * options_.start_stddev;
  }

  void SampleSampledTransition(ConstVector sampled, int action, Random& random,
                               Vector sampled_next) const override {
    sampled_next(0) = sampled(0) + Move(action, 0) + options_.process_stddev * random.Normal();
  }
  void AnalyticTransition(ConstVector /*sampled*/, ConstVector /*sampled_next*/, int action,
                          Matrix f, Vector b, Matrix q) const override {
    f.setIdentity();
    for (int j = 0; j < b.size(); ++j) b(j) = Move(action, j + 1);
    q.setIdentity();
    q *= options_.process_stddev * options_.process_stddev;
  }
  void Measure(ConstVector sampled, ConstVector analytic, Vector observation) const override {
    observation(0) = sampled(0);
    observation.tail(analytic.size()) = analytic;
  }
  void ObservationNoise(ConstVector sampled, Matrix r) const override {
    const double sigma = NoiseStddev(sampled(0));
    r.setIdentity();
    r *= sigma * sigma;
  }
  std::string CheckObservation(ConstVector observation) const override {
    for (int i = 0; i < observation.size(); ++i) {
      if (!std::isfinite(observation(i))) {
        return "observation[" + std::to_string(i) + "]: must be a finite position";
      }
    }
    return "";
  }
  StepOutcome EvaluateStep(ConstVector sampled_next, ConstVector analytic_next,
                           int action) const override {
    StepOutcome outcome;
    outcome.running_reward = -options_.step_cost;
    if (action == 0) {
      const double squared = sampled_next.squaredNorm() + analytic_next.squaredNorm();
      outcome.terminal_event = squared <= options_.goal_radius * options_.goal_radius ? 0 : 1;
    }
    return outcome;
  }

  // Certainty-equivalent: straight home from the estimate, the farthest axis
  // first, declaring once within the goal (it never seeks the light).
  int RolloutAction(ConstVector sampled, ConstVector analytic_mean) const override {
    int axis = 0;
    double farthest = std::abs(sampled(0));
    for (int j = 0; j < analytic_mean.size(); ++j) {
      if (std::abs(analytic_mean(j)) > farthest) {
        farthest = std::abs(analytic_mean(j));
        axis = j + 1;
      }
    }
    const double squared = sampled.squaredNorm() + analytic_mean.squaredNorm();
    if (squared <= options_.goal_radius * options_.goal_radius) return 0;
    const double coordinate = axis == 0 ? sampled(0) : analytic_mean(axis - 1);
    return coordinate > 0 ? 2 + 2 * axis : 1 + 2 * axis;
  }

  // The full-state views for the SIR filter and POMCPOW (Family's
  // kHasFullStateViews): the distribution the host would compose from the
  // parts above, computed knowing what they are (F = I, Q and R multiples of
  // I: sigma itself, no matrix), and in the host's order, so that they give
  // its numbers bit for bit (the twin test checks it).
  void SampleTransition(ConstVector state, int action, Random& random,
                        Vector state_next) const override {
    const int d = options_.dimension;
    state_next(0) = state(0) + Move(action, 0) + options_.process_stddev * random.Normal();
    for (int j = 1; j < d; ++j) state_next(j) = state(j) + Move(action, j);
    for (int j = 1; j < d; ++j) state_next(j) += options_.process_stddev * random.Normal();
  }
  void SampleObservation(ConstVector state, Random& random, Vector observation) const override {
    const double sigma = NoiseStddev(state(0));
    for (int i = 0; i < options_.dimension; ++i) {
      observation(i) = state(i) + sigma * random.Normal();
    }
  }
  // log N(o; x, sigma(x_1)^2 I).
  double ObservationLogLikelihood(ConstVector observation, ConstVector state) const override {
    const int d = options_.dimension;
    const double sigma = NoiseStddev(state(0));
    double whitened[kMaxDimension];
    for (int i = 0; i < d; ++i) whitened[i] = (observation(i) - state(i)) / sigma;
    double log_determinant = 0.0;
    const double log_variance = 2.0 * std::log(sigma);
    for (int i = 0; i < d; ++i) log_determinant += log_variance;
    return -0.5 * (ConstVector(whitened, d).squaredNorm() + log_determinant + d * kLogTwoPi);
  }

  // The leaf value: the return of RolloutAction's path from this state
  // without noise (a certainty-equivalent estimate: the steps home, then the
  // declare's goal reward), at most max_steps steps of it.
  // The planner calls it at every quadrature point of every new leaf: the
  // position lives on the stack (a std::vector here was a malloc and a free
  // per call, a fifth of the plug-in's extra cost; docs/MODELS.md, Speed).
  double LeafValue(ConstVector sampled, ConstVector analytic) const override {
    const int d = static_cast<int>(sampled.size() + analytic.size());
    double position[kMaxDimension];
    for (int j = 0; j < sampled.size(); ++j) position[j] = sampled(j);
    for (int j = 0; j < analytic.size(); ++j) position[sampled.size() + j] = analytic(j);
    double value = 0.0;
    double weight = 1.0;
    for (int step = 0; step < options_.max_steps; ++step) {
      double squared = 0.0;
      int axis = 0;
      for (int j = 0; j < d; ++j) {
        squared += position[j] * position[j];
        if (std::abs(position[j]) > std::abs(position[axis])) axis = j;
      }
      value -= weight * options_.step_cost;
      if (squared <= options_.goal_radius * options_.goal_radius) {
        return value + weight * options_.goal_reward;  // the declare
      }
      position[axis] += position[axis] > 0 ? -1.0 : 1.0;
      weight *= options_.discount;
    }
    return value;
  }

 private:
  // The displacement of `action` along axis `axis`.
  // sigma(x_1) = noise_floor + noise_slope * |x_1 - L|.
  double NoiseStddev(double x1) const {
    return options_.noise_floor + options_.noise_slope * std::abs(x1 - options_.light);
  }
  static double Move(int action, int axis) {
    if (action == 1 + 2 * axis) return 1.0;
    if (action == 2 + 2 * axis) return -1.0;
    return 0.0;
  }

  const Options options_;
  std::vector<std::string> action_names_;
  std::vector<std::string> component_names_;
};

struct Family {
  static constexpr const char* kName = "light-dark";
  static constexpr const char* kVersion = "1.0.0";
  static constexpr const char* kDescription =
      "d-dimensional light-dark: noise grows away from a light on the first axis; declare "
      "arrival at the origin";
  static constexpr bool kHasRolloutPolicy = true;
  static constexpr bool kHasLeafValue = true;
  static constexpr bool kHasFullStateViews = true;
  using ModelType = LightDarkModel;  // final: the table calls it directly

  static const std::vector<Parameter>& Parameters() {
    static const std::vector<Parameter> parameters = {
        {"dimension", "d: the sampled x1 and d - 1 analytic coordinates", 4, 2, kMaxDimension,
         true},
        {"light", "L: where on x1 the observation noise is least", 5.0, -100, 100},
        {"noise_floor", "observation noise stddev at the light", 0.05, 1e-3, 10},
        {"noise_slope", "observation noise stddev added per unit of |x1 - L|", 0.5, 0, 10},
        {"start", "mean of every coordinate at the start", 2.0, -100, 100},
        {"start_stddev", "stddev of every coordinate at the start", 1.5, 1e-3, 100},
        {"process_stddev", "stddev of each step's motion noise, per axis", 0.05, 1e-4, 10},
        {"goal_radius", "declaring within this distance of the origin is a goal", 1.0, 1e-3, 100},
        {"goal_reward", "reward of a goal", 100.0, 0, 1e6},
        {"miss_penalty", "cost of declaring outside the goal", 100.0, 0, 1e6},
        {"step_cost", "cost of every step", 1.0, 0, 1e6},
        {"discount", "discount per step", 0.95, 0.01, 1},
        {"max_steps", "steps an episode lasts at most", 60, 1, 10000, true},
    };
    return parameters;
  }

  static std::unique_ptr<Model> Create(const std::vector<double>& v, std::string* error) {
    Options o;
    o.dimension = static_cast<int>(v[kDimension]);
    o.light = v[kLight];
    o.noise_floor = v[kNoiseFloor];
    o.noise_slope = v[kNoiseSlope];
    o.start = v[kStart];
    o.start_stddev = v[kStartStddev];
    o.process_stddev = v[kProcessStddev];
    o.goal_radius = v[kGoalRadius];
    o.goal_reward = v[kGoalReward];
    o.miss_penalty = v[kMissPenalty];
    o.step_cost = v[kStepCost];
    o.discount = v[kDiscount];
    o.max_steps = static_cast<int>(v[kMaxSteps]);
    if (o.goal_reward + o.miss_penalty <= 0) {
      *error = "goal_reward: with miss_penalty, must make a goal better than a miss";
      return nullptr;
    }
    return std::make_unique<LightDarkModel>(o);
  }
};

}  // namespace light_dark

RBPLAN_MODEL_PLUGIN(light_dark::Family)
