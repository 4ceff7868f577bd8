#ifndef RBPLAN_CORE_MODELS_RB_MODEL_H_
#define RBPLAN_CORE_MODELS_RB_MODEL_H_

// The Rao-Blackwellized model interface (docs/ARCHITECTURE.md, The Rao-Blackwell
// factorization).
//
// Filters and planners are templates over a model type; there is no virtual
// dispatch in the hot loops. A model type `M` provides:
//
//   static constexpr int kPiDim;      // dimension of the sampled part s^π
//   static constexpr int kAlphaDim;   // dimension of the analytic part s^α
//   static constexpr int kStateDim;   // kPiDim + kAlphaDim
//   using PiState = Eigen::Matrix<double, kPiDim, 1>;
//   using AlphaState = Eigen::Matrix<double, kAlphaDim, 1>;
//   using AlphaCovariance = Eigen::Matrix<double, kAlphaDim, kAlphaDim>;
//   using State = Eigen::Matrix<double, kStateDim, 1>;
//
// Run-time sizes (a model whose dimensions are known only when it is built,
// e.g. a plug-in model, issue 27): any of kPiDim, kAlphaDim, kStateDim may be
// Eigen::Dynamic. Each dynamic one comes with a compile-time bound and the
// run-time size,
//
//   static constexpr int kMaxPiDim, kMaxAlphaDim, kMaxStateDim;
//   int pi_dim() const; int alpha_dim() const; int state_dim() const;
//
// and the types are bounded-dynamic Eigen types, whose storage is a
// fixed-capacity array (stack-allocated; the filter and planner loops never
// touch the heap for them):
//
//   using PiState = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxPiDim, 1>;
//   using AlphaState = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor,
//                                    kMaxAlphaDim, 1>;
//   using AlphaCovariance = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
//                                         Eigen::ColMajor, kMaxAlphaDim, kMaxAlphaDim>;
//   using State = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxStateDim, 1>;
//
// (VectorOf / SquareMatrixOf below spell these for either kind). Core code
// never reads kPiDim & co. as a size: it asks PiDim(model), AlphaDim(model),
// StateDim(model) (the constant for a fixed model, the run-time size for a
// dynamic one) and kMaxPiDimOf<M>, kMaxAlphaDimOf<M>, kMaxStateDimOf<M> (the
// constant, or the bound), so a fixed-size model compiles to what it did
// before. The rest of the interface is the same for both kinds:
//
//   int num_actions() const;
//   double discount() const;
//   int observation_dim() const;
//
//   // Non-tractable transition s'^π ~ p(· | s^π, a) (Algorithm 1, line 2).
//   PiState SamplePiTransition(const PiState&, int action, Rng&) const;
//   // Tractable process model given (s^π, s'^π, a): s'^α = F s^α + b + w,
//   // w ~ N(0, Q) (the Kalman predict of AnalytUpd, Algorithm 1, line 3).
//   // AlphaTransitionOf<M> is LinearGaussianTransition<kAlphaDim, kMaxAlphaDimOf<M>>
//   // (LinearGaussianTransition<kAlphaDim> for a fixed model).
//   AlphaTransitionOf<M> TractableTransition(
//       const PiState& pi, const PiState& pi_next, int action) const;
//   // Noise-free measurement h(s^α, s^π), its noise covariance R, and the
//   // residual o_a - o_b with angular components wrapped.
//   ObservationVector Measure(const PiState&, const AlphaState&) const;
//   const ObservationMatrix& observation_noise_covariance() const;
//   ObservationVector ObservationResidual(const ObservationVector& a,
//                                         const ObservationVector& b) const;
//   // Optional: observation noise that depends on the sampled part, R(s^π)
//   // (light-dark problems: the noise grows away from the light). When a
//   // model has it (HasStateDependentObservationNoise), the RBPF's
//   // correction and the RB planners' measurement updates and weights use
//   // R(s'^π) of each particle instead of observation_noise_covariance()
//   // (ObservationNoiseCovarianceAt); a model without it takes the
//   // constant-R path, unchanged. The full-state likelihoods (SIR filter,
//   // POMCP, POMCPOW) are the model's own ObservationLogLikelihood, which
//   // must then use R(s^π) too.
//   ObservationMatrix ObservationNoiseCovariance(const PiState& pi) const;
//   // The same two into vectors of any Eigen type (fixed-size in the RBPF's
//   // inner loop): h written into `out` (of length observation_dim()), and
//   // the angular components of a residual a − b wrapped in place.
//   template <typename Derived>
//   void MeasureInto(const PiState&, const AlphaState&,
//                    Eigen::MatrixBase<Derived>& out) const;
//   template <typename Derived>
//   void WrapResidualAngles(Eigen::MatrixBase<Derived>& residual) const;
//   // Reward of landing in s' after action a, and whether s' ends the episode:
//   // the smooth running reward, and which terminal event (if any) s' is in.
//   // reward = running_reward + terminal_event_reward(terminal_event).
//   StepOutcome EvaluateStep(const PiState& pi_next, const AlphaState& alpha_next,
//                            int action) const;
//   // The ways an episode can end (goal, collision, ...), each with a fixed
//   // reward: planners integrate a terminal reward as P(event) × reward, so
//   // that a rule with negative weights can never make it impossible.
//   int num_terminal_events() const;               // ≤ kMaxTerminalEvents
//   double terminal_event_reward(int event) const;
//   // Rollout policies from a point estimate: one that heads for the goal
//   // and ignores what could end the episode badly (cheap, certainty
//   // equivalent), and one that steers around it.
//   int HeuristicAction(const PiState& pi, const AlphaState& alpha_mean) const;
//   int GuidedAction(const PiState& pi, const AlphaState& alpha_mean) const;
//   // An analytic leaf value: the discounted return of following the guided
//   // path from a known state with the noise at its mean (an optimistic
//   // cost-to-go estimate, cheap: no sampling).
//   double HeuristicValue(const PiState& pi, const AlphaState& alpha) const;
//
//   // The initial belief: s^π sampled, s^α | s^π Gaussian.
//   PiState SampleInitialPi(Rng&) const;
//   const AlphaState& initial_alpha_mean() const;
//   const AlphaCovariance& initial_alpha_covariance() const;
//
//   // Full-state views, so that the same model serves the SIR filter and
//   // plain POMCP/POMCPOW, which treat the whole state as a particle. Core
//   // code calls them through the model instance (model.Compose(...)), so a
//   // fixed model may keep them static and a dynamic one make them members.
//   State Compose(const PiState&, const AlphaState&) const;
//   PiState PiPart(const State&) const;
//   AlphaState AlphaPart(const State&) const;
//   State SampleTransition(const State&, int action, Rng&) const;
//   ObservationVector SampleObservation(const State&, Rng&) const;
//   double ObservationLogLikelihood(const ObservationVector&, const State&) const;
//   // The same for states[0..count), the SIR filter's step (a model may
//   // vectorize it; the numbers must be those of the one-state function).
//   void ObservationLogLikelihoods(const ObservationVector&, const State* states,
//                                  int count, double* log_likelihoods) const;
//
//   // Which components are angles (circular moments in the belief summary
//   // and the tree export), either as constants
//   static constexpr std::array<int, K> kAngleStateComponents, kAnglePiComponents;
//   // or, for a model that knows them at run time,
//   absl::Span<const int> angle_state_components() const;
//   absl::Span<const int> angle_pi_components() const;
//   // (AngleStateComponents(model), AnglePiComponents(model); none if absent).
//
// Nothing in core/filters or core/planners may depend on what the components
// mean (heading, landmarks): only on this interface.

#include <Eigen/Core>
#include <type_traits>
#include <utility>

#include "absl/types/span.h"

namespace rbplan {

// Vectors and square matrices of size N (Eigen::Dynamic: a run-time size of
// at most MaxN, in fixed-capacity storage). For a fixed N these are exactly
// Eigen::Matrix<double, N, 1> and Eigen::Matrix<double, N, N>.
template <int N, int MaxN = N>
using VectorOf = Eigen::Matrix<double, N, 1, Eigen::ColMajor, MaxN, 1>;
template <int N, int MaxN = N>
using SquareMatrixOf = Eigen::Matrix<double, N, N, Eigen::ColMajor, MaxN, MaxN>;

// The compile-time capacity of a model's parts: the size itself for a fixed
// model, the declared bound (kMaxPiDim, ...) for a run-time-sized one.
template <typename Model>
constexpr int MaxPiDimOf() {
  if constexpr (Model::kPiDim == Eigen::Dynamic) {
    return Model::kMaxPiDim;
  } else {
    return Model::kPiDim;
  }
}
template <typename Model>
constexpr int MaxAlphaDimOf() {
  if constexpr (Model::kAlphaDim == Eigen::Dynamic) {
    return Model::kMaxAlphaDim;
  } else {
    return Model::kAlphaDim;
  }
}
template <typename Model>
constexpr int MaxStateDimOf() {
  if constexpr (Model::kStateDim == Eigen::Dynamic) {
    return Model::kMaxStateDim;
  } else {
    return Model::kStateDim;
  }
}
template <typename Model>
inline constexpr int kMaxPiDimOf = MaxPiDimOf<Model>();
template <typename Model>
inline constexpr int kMaxAlphaDimOf = MaxAlphaDimOf<Model>();
template <typename Model>
inline constexpr int kMaxStateDimOf = MaxStateDimOf<Model>();

// The sizes of a model's parts: a compile-time constant for a fixed model
// (so the loops over them keep constant bounds), the model's run-time size
// for a dynamic one. Every size in core/filters, core/planners and
// core/agent is spelled this way.
template <typename Model>
int PiDim(const Model& model) {
  if constexpr (Model::kPiDim == Eigen::Dynamic) {
    return model.pi_dim();
  } else {
    static_cast<void>(model);
    return Model::kPiDim;
  }
}
template <typename Model>
int AlphaDim(const Model& model) {
  if constexpr (Model::kAlphaDim == Eigen::Dynamic) {
    return model.alpha_dim();
  } else {
    static_cast<void>(model);
    return Model::kAlphaDim;
  }
}
template <typename Model>
int StateDim(const Model& model) {
  if constexpr (Model::kStateDim == Eigen::Dynamic) {
    return model.state_dim();
  } else {
    static_cast<void>(model);
    return Model::kStateDim;
  }
}

// A full-state covariance of a model (kStateDim square, bounded if dynamic).
template <typename Model>
using StateCovarianceOf = SquareMatrixOf<Model::kStateDim, kMaxStateDimOf<Model>>;

// Observations have a model-dependent length; a fixed upper bound keeps them
// on the stack (no allocation in the filter and planner loops). 48: the
// search-and-rescue model's three numbers for each of up to 16 landmarks
// (the localization model reads two of up to 16).
inline constexpr int kMaxObservationDim = 48;
using ObservationVector =
    Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxObservationDim, 1>;
using ObservationMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor,
                                        kMaxObservationDim, kMaxObservationDim>;

// Observation vectors and matrices whose length M is known at compile time:
// the RBPF dispatches once per step on the observation length and runs its
// per-particle UKF algebra at that fixed size (core/filters/rb_particle.h).
// M = Eigen::Dynamic gives the run-time-sized types above.
template <int M>
struct ObservationTypes {
  using Vector = Eigen::Matrix<double, M, 1>;
  using Matrix = Eigen::Matrix<double, M, M>;
};
template <>
struct ObservationTypes<Eigen::Dynamic> {
  using Vector = ObservationVector;
  using Matrix = ObservationMatrix;
};
template <int M>
using ObservationVectorOf = typename ObservationTypes<M>::Vector;
template <int M>
using ObservationMatrixOf = typename ObservationTypes<M>::Matrix;

// s'^α = F s^α + b + w, w ~ N(0, Q). MaxN bounds a run-time N.
template <int N, int MaxN = N>
struct LinearGaussianTransition {
  SquareMatrixOf<N, MaxN> F;
  VectorOf<N, MaxN> b;
  SquareMatrixOf<N, MaxN> Q;
};

// The tractable transition type of a model.
template <typename Model>
using AlphaTransitionOf = LinearGaussianTransition<Model::kAlphaDim, kMaxAlphaDimOf<Model>>;

// At most this many terminal events per model (fixed-size accumulators in
// the planners' expected transitions).
inline constexpr int kMaxTerminalEvents = 4;

struct StepOutcome {
  double reward = 0.0;  // running_reward + the terminal event's reward
  bool terminal = false;
  double running_reward = 0.0;
  int terminal_event = -1;  // in [0, num_terminal_events()), or -1
};

namespace rb_model_internal {
// Detects(Op, M): whether the expression Op<M> is well formed (the
// detection idiom), for the optional parts of the interface.
template <template <typename> class Op, typename Model, typename = void>
struct Detects : std::false_type {};
template <template <typename> class Op, typename Model>
struct Detects<Op, Model, std::void_t<Op<Model>>> : std::true_type {};

template <typename Model>
using StateDependentNoiseOp = decltype(std::declval<const Model&>().ObservationNoiseCovariance(
    std::declval<const typename Model::PiState&>()));
template <typename Model>
using RuntimeStateAnglesOp = decltype(std::declval<const Model&>().angle_state_components());
template <typename Model>
using StaticStateAnglesOp = decltype(Model::kAngleStateComponents);
template <typename Model>
using RuntimePiAnglesOp = decltype(std::declval<const Model&>().angle_pi_components());
template <typename Model>
using StaticPiAnglesOp = decltype(Model::kAnglePiComponents);

}  // namespace rb_model_internal

// Whether a model's observation noise depends on the sampled part (it has
// ObservationNoiseCovariance(const PiState&), see the top of this file).
template <typename Model>
struct HasStateDependentObservationNoise
    : rb_model_internal::Detects<rb_model_internal::StateDependentNoiseOp, Model> {};

// R at the sampled part s^π: R(s^π) for a model with state-dependent noise
// (by value), else the constant observation_noise_covariance() (by
// reference, as the callers read it before).
template <typename Model>
decltype(auto) ObservationNoiseCovarianceAt(const Model& model,
                                            const typename Model::PiState& pi) {
  if constexpr (HasStateDependentObservationNoise<Model>::value) {
    return ObservationMatrix(model.ObservationNoiseCovariance(pi));
  } else {
    static_cast<void>(pi);
    return model.observation_noise_covariance();
  }
}

// The angle components of a model's full state and of its sampled part:
// angle_state_components() / angle_pi_components() if the model answers at
// run time, else its kAngleStateComponents / kAnglePiComponents constants,
// else none.
template <typename Model>
absl::Span<const int> AngleStateComponents(const Model& model) {
  using rb_model_internal::Detects;
  static_cast<void>(model);  // read in one branch only
  if constexpr (Detects<rb_model_internal::RuntimeStateAnglesOp, Model>::value) {
    return model.angle_state_components();
  } else if constexpr (Detects<rb_model_internal::StaticStateAnglesOp, Model>::value) {
    return absl::MakeConstSpan(Model::kAngleStateComponents);
  } else {
    return {};
  }
}
template <typename Model>
absl::Span<const int> AnglePiComponents(const Model& model) {
  using rb_model_internal::Detects;
  static_cast<void>(model);  // read in one branch only
  if constexpr (Detects<rb_model_internal::RuntimePiAnglesOp, Model>::value) {
    return model.angle_pi_components();
  } else if constexpr (Detects<rb_model_internal::StaticPiAnglesOp, Model>::value) {
    return absl::MakeConstSpan(Model::kAnglePiComponents);
  } else {
    return {};
  }
}

}  // namespace rbplan

#endif  // RBPLAN_CORE_MODELS_RB_MODEL_H_
