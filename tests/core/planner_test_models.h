#ifndef RBPLAN_TESTS_CORE_PLANNER_TEST_MODELS_H_
#define RBPLAN_TESTS_CORE_PLANNER_TEST_MODELS_H_

// Small models and helpers shared by the planner tests.

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <vector>

#include "core/filters/rb_particle.h"
#include "core/math/gaussian.h"
#include "core/math/rng.h"
#include "core/models/rb_model.h"

namespace rbplan {
namespace testing_models {

// A one-step decision: three actions. "cash-in" (index 2, deliberately not
// the first) pays +10 for certain and ends the episode; the other two cost
// 1 + 0.1 s^α² and go on. With γ = 0.9 the best alternative plan, waiting
// one step and then cashing in, is worth at most −1 + 0.9 · 10 = 8 < 10, so
// the optimal first action is cash-in with Q = 10 exactly.
// s^π is a 1-D random walk, s^α a 1-D random walk observed directly.
class OneStepModel {
 public:
  static constexpr int kPiDim = 1;
  static constexpr int kAlphaDim = 1;
  static constexpr int kStateDim = 2;
  using PiState = Eigen::Matrix<double, 1, 1>;
  using AlphaState = Eigen::Matrix<double, 1, 1>;
  using AlphaCovariance = Eigen::Matrix<double, 1, 1>;
  using State = Eigen::Vector2d;

  static constexpr int kCashIn = 2;
  static constexpr double kCashInReward = 10.0;

  OneStepModel() : noise_(ObservationMatrix::Constant(1, 1, 0.1)) {}

  int num_actions() const { return 3; }
  double discount() const { return 0.9; }
  int observation_dim() const { return 1; }

  PiState SamplePiTransition(const PiState& pi, int /*action*/, Rng& rng) const {
    return PiState(pi(0) + 0.1 * rng.Normal());
  }
  LinearGaussianTransition<1> TractableTransition(const PiState& /*pi*/, const PiState& /*pi_next*/,
                                                  int action) const {
    LinearGaussianTransition<1> t;
    t.F.setIdentity();
    t.b(0) = action == 0 ? 0.5 : -0.5;
    t.Q(0, 0) = 0.01;
    return t;
  }
  ObservationVector Measure(const PiState& /*pi*/, const AlphaState& alpha) const {
    ObservationVector o(1);
    o(0) = alpha(0);
    return o;
  }
  const ObservationMatrix& observation_noise_covariance() const { return noise_; }
  ObservationVector ObservationResidual(const ObservationVector& a,
                                        const ObservationVector& b) const {
    return a - b;
  }
  StepOutcome EvaluateStep(const PiState& /*pi_next*/, const AlphaState& alpha_next,
                           int action) const {
    // Cashing in is the model's one terminal event (event 0), worth
    // kCashInReward with no running part.
    if (action == kCashIn) return {kCashInReward, true, 0.0, 0};
    const double running = -1.0 - 0.1 * alpha_next(0) * alpha_next(0);
    return {running, false, running, -1};
  }
  int num_terminal_events() const { return 1; }
  double terminal_event_reward(int /*event*/) const { return kCashInReward; }
  // Deliberately not the best action: the test must not pass through the
  // rollout policy alone.
  int HeuristicAction(const PiState& /*pi*/, const AlphaState& /*alpha*/) const { return 0; }
  int GuidedAction(const PiState& /*pi*/, const AlphaState& /*alpha*/) const { return 0; }
  // Never cashing in: −1 per step forever, discounted (the mean's own cost
  // term left out), so that a test cannot pass through the leaf value alone.
  double HeuristicValue(const PiState& /*pi*/, const AlphaState& /*alpha*/) const {
    return -1.0 / (1.0 - discount());
  }

  PiState SampleInitialPi(Rng& rng) const { return PiState(rng.Normal()); }
  const AlphaState& initial_alpha_mean() const { return initial_mean_; }
  const AlphaCovariance& initial_alpha_covariance() const { return initial_covariance_; }

  static State Compose(const PiState& pi, const AlphaState& alpha) {
    return State(pi(0), alpha(0));
  }
  static PiState PiPart(const State& s) { return PiState(s(0)); }
  static AlphaState AlphaPart(const State& s) { return AlphaState(s(1)); }
  State SampleTransition(const State& s, int action, Rng& rng) const {
    const PiState pi_next = SamplePiTransition(PiPart(s), action, rng);
    const LinearGaussianTransition<1> t = TractableTransition(PiPart(s), pi_next, action);
    const double alpha = t.F(0, 0) * s(1) + t.b(0) + std::sqrt(t.Q(0, 0)) * rng.Normal();
    return State(pi_next(0), alpha);
  }
  ObservationVector SampleObservation(const State& s, Rng& rng) const {
    ObservationVector o(1);
    o(0) = s(1) + std::sqrt(noise_(0, 0)) * rng.Normal();
    return o;
  }
  double ObservationLogLikelihood(const ObservationVector& o, const State& s) const {
    const double r = o(0) - s(1);
    return -0.5 * (r * r / noise_(0, 0) + std::log(noise_(0, 0)) + kLog2Pi);
  }

 private:
  ObservationMatrix noise_;
  AlphaState initial_mean_ = AlphaState::Zero();
  AlphaCovariance initial_covariance_ = AlphaCovariance::Identity();
};

// `count` particles from a model's initial belief, as the RBPF makes them.
template <typename Model>
std::vector<RbParticle<Model>> InitialRbParticles(const Model& model, int count, Rng& rng) {
  std::vector<RbParticle<Model>> particles;
  for (int i = 0; i < count; ++i) {
    particles.push_back(RbParticle<Model>{model.SampleInitialPi(rng), model.initial_alpha_mean(),
                                          model.initial_alpha_covariance()});
  }
  return particles;
}

// `count` full states from a model's initial belief.
template <typename Model>
std::vector<typename Model::State> InitialStates(const Model& model, int count, Rng& rng) {
  std::vector<typename Model::State> states;
  const typename Model::AlphaCovariance l = model.initial_alpha_covariance().llt().matrixL();
  for (int i = 0; i < count; ++i) {
    const typename Model::PiState pi = model.SampleInitialPi(rng);
    typename Model::AlphaState z;
    for (int j = 0; j < Model::kAlphaDim; ++j) z(j) = rng.Normal();
    states.push_back(Model::Compose(pi, model.initial_alpha_mean() + l * z));
  }
  return states;
}

}  // namespace testing_models
}  // namespace rbplan

#endif  // RBPLAN_TESTS_CORE_PLANNER_TEST_MODELS_H_
