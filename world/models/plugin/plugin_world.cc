#include "world/models/plugin/plugin_world.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "core/math/angles.h"

namespace rbplan::sim {
namespace {

// How far from symmetric, or below zero in an eigenvalue, a covariance may be
// from rounding, relative to its largest entry: a plug-in that builds Q as
// A Aᵀ in doubles is off by a few ulps, never by 1e-9.
constexpr double kRelativeTolerance = 1e-9;

std::string PluginLabel(const PluginModel& model) {
  return absl::StrCat("model plug-in \"", model.family().name(), "\" (", model.family().origin(),
                      ")");
}

absl::Status PluginFault(const PluginModel& model, absl::string_view what) {
  return absl::FailedPreconditionError(absl::StrCat(PluginLabel(model), ": ", what));
}

bool AllFinite(const Eigen::Ref<const Eigen::MatrixXd>& values) { return values.allFinite(); }

// A square root L of the covariance `c` (L Lᵀ = c), so that L z with z
// standard normal is a draw from N(0, c). LLT when c is positive definite;
// a positive semidefinite c (a component without noise) has no Cholesky
// factor, so it takes V diag(√λ) from its eigendecomposition instead. `what`
// names the matrix in the refusal of one that is no covariance.
absl::StatusOr<Eigen::MatrixXd> CovarianceFactor(const PluginModel& model,
                                                 const Eigen::MatrixXd& c, absl::string_view what) {
  if (!AllFinite(c)) return PluginFault(model, absl::StrCat(what, " is not finite"));
  const double scale = std::max(1.0, c.cwiseAbs().maxCoeff());
  const double asymmetry = (c - c.transpose()).cwiseAbs().maxCoeff();
  if (asymmetry > kRelativeTolerance * scale) {
    return PluginFault(model, absl::StrCat(what, " is not symmetric (entries differ by ",
                                           asymmetry, " from their transposes)"));
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(c);
  if (llt.info() == Eigen::Success) return Eigen::MatrixXd(llt.matrixL());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(c);
  if (eigen.info() != Eigen::Success) {
    return PluginFault(model, absl::StrCat(what, ": its eigendecomposition did not converge"));
  }
  const double least = eigen.eigenvalues().minCoeff();
  if (least < -kRelativeTolerance * scale) {
    return PluginFault(model, absl::StrCat(what, " is not positive semidefinite (least eigenvalue ",
                                           least, ")"));
  }
  // Rounding may leave a zero eigenvalue slightly negative.
  return Eigen::MatrixXd(eigen.eigenvectors() *
                         eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal());
}

// `factor` z, z standard normal: factor.cols() draws, in component order.
Eigen::VectorXd GaussianNoise(const Eigen::MatrixXd& factor, Rng& rng) {
  Eigen::VectorXd z(factor.cols());
  for (Eigen::Index i = 0; i < z.size(); ++i) z(i) = rng.Normal();
  return factor * z;
}

}  // namespace

absl::StatusOr<std::unique_ptr<PluginWorld>> PluginWorld::Create(
    std::shared_ptr<const PluginModel> model, uint64_t seed) {
  if (model == nullptr) return absl::InvalidArgumentError("model: a plug-in world needs a model");
  std::unique_ptr<PluginWorld> world(new PluginWorld(std::move(model), seed));
  const PluginModel& plugin = *world->model_;
  const rbplan_model_shape& shape = plugin.shape();

  // The start state, s^π first, as the RBPF's initial belief draws it.
  world->sampled_.resize(shape.sampled_dim);
  plugin.SampleInitialSampled(world->rng_, world->sampled_.data());
  if (!AllFinite(world->sampled_)) {
    return PluginFault(plugin, "sample_initial_sampled gave a state that is not finite");
  }
  world->WrapSampledAngles(world->sampled_);

  Eigen::VectorXd mean(shape.analytic_dim);
  Eigen::MatrixXd covariance(shape.analytic_dim, shape.analytic_dim);
  plugin.InitialAnalytic(mean.data(), covariance.data());
  if (!AllFinite(mean)) return PluginFault(plugin, "initial_analytic's mean is not finite");
  absl::StatusOr<Eigen::MatrixXd> factor =
      CovarianceFactor(plugin, covariance, "initial_analytic's covariance");
  if (!factor.ok()) return factor.status();
  world->analytic_ = mean + GaussianNoise(*factor, world->rng_);
  return world;
}

PluginWorld::PluginWorld(std::shared_ptr<const PluginModel> model, uint64_t seed)
    : model_(std::move(model)), rng_(seed) {}

void PluginWorld::WrapSampledAngles(Eigen::VectorXd& sampled) const {
  for (Eigen::Index c = 0; c < sampled.size(); ++c) {
    if (model_->state_component_is_angle(static_cast<int>(c))) sampled(c) = WrapAngle(sampled(c));
  }
}

std::vector<double> PluginWorld::true_state() const {
  std::vector<double> state(sampled_.data(), sampled_.data() + sampled_.size());
  state.insert(state.end(), analytic_.data(), analytic_.data() + analytic_.size());
  return state;
}

std::string PluginWorld::outcome_name() const {
  if (outcome_ == EpisodeOutcome::kTerminal) return model_->terminal_event_name(terminal_event_);
  return EpisodeOutcomeName(outcome_);
}

double PluginWorld::upper_bound() const { return std::numeric_limits<double>::quiet_NaN(); }

absl::StatusOr<WorldStep> PluginWorld::Step(int action) {
  if (done()) {
    return absl::FailedPreconditionError(
        absl::StrCat("the episode has ended (", outcome_name(), ")"));
  }
  const rbplan_model_shape& shape = model_->shape();
  if (action < 0 || action >= shape.num_actions) {
    return absl::InvalidArgumentError(
        absl::StrCat("action: ", action, " is not in [0, ", shape.num_actions, ")"));
  }
  // Drawn on a copy of the stream and kept only when the whole step is
  // sound, so that a refused step leaves the world as it was.
  Rng rng = rng_;
  const std::string at_step = absl::StrCat(" at step ", steps_ + 1);

  Eigen::VectorXd sampled_next(shape.sampled_dim);
  model_->SampleSampledTransition(sampled_.data(), action, rng, sampled_next.data());
  if (!AllFinite(sampled_next)) {
    return PluginFault(*model_,
                       absl::StrCat("sample_sampled_transition gave a state that is not finite",
                                    at_step));
  }
  WrapSampledAngles(sampled_next);

  Eigen::MatrixXd f(shape.analytic_dim, shape.analytic_dim);
  Eigen::VectorXd b(shape.analytic_dim);
  Eigen::MatrixXd q(shape.analytic_dim, shape.analytic_dim);
  model_->AnalyticTransition(sampled_.data(), sampled_next.data(), action, f.data(), b.data(),
                             q.data());
  if (!AllFinite(f) || !AllFinite(b)) {
    return PluginFault(*model_, absl::StrCat("analytic_transition's F or b is not finite", at_step));
  }
  absl::StatusOr<Eigen::MatrixXd> q_factor =
      CovarianceFactor(*model_, q, absl::StrCat("analytic_transition's Q", at_step));
  if (!q_factor.ok()) return q_factor.status();
  const Eigen::VectorXd analytic_next = f * analytic_ + b + GaussianNoise(*q_factor, rng);

  // The sensor sees the state the action led to, with the noise of its
  // sampled part (rb_model.h: R(s'^π)).
  Eigen::VectorXd observation(shape.observation_dim);
  model_->Measure(sampled_next.data(), analytic_next.data(), observation.data());
  if (!AllFinite(observation)) {
    return PluginFault(*model_, absl::StrCat("measure gave an observation that is not finite",
                                             at_step));
  }
  Eigen::MatrixXd r(shape.observation_dim, shape.observation_dim);
  model_->ObservationNoise(sampled_next.data(), r.data());
  absl::StatusOr<Eigen::MatrixXd> r_factor =
      CovarianceFactor(*model_, r, absl::StrCat("observation_noise's R", at_step));
  if (!r_factor.ok()) return r_factor.status();
  observation += GaussianNoise(*r_factor, rng);
  for (int c = 0; c < shape.observation_dim; ++c) {
    if (model_->observation_component_is_angle(c)) observation(c) = WrapAngle(observation(c));
  }

  const rbplan_step_outcome evaluated =
      model_->EvaluateStep(sampled_next.data(), analytic_next.data(), action);
  if (evaluated.terminal_event >= shape.num_terminal_events || evaluated.terminal_event < -1 ||
      !std::isfinite(evaluated.running_reward)) {
    return PluginFault(*model_, absl::StrCat("evaluate_step gave terminal event ",
                                             evaluated.terminal_event, " (the model has ",
                                             shape.num_terminal_events, ") and running reward ",
                                             evaluated.running_reward, at_step));
  }
  const bool terminal = evaluated.terminal_event >= 0;
  const double reward =
      evaluated.running_reward +
      (terminal ? model_->terminal_event_reward(evaluated.terminal_event) : 0.0);

  // The step is sound: the world takes it.
  rng_ = rng;
  sampled_ = std::move(sampled_next);
  analytic_ = analytic_next;
  ++steps_;
  discounted_return_ += discount_weight_ * reward;
  undiscounted_return_ += reward;
  discount_weight_ *= shape.discount;

  WorldStep step;
  step.observation.assign(observation.data(), observation.data() + observation.size());
  step.reward = reward;
  if (terminal) {
    terminal_event_ = evaluated.terminal_event;
    step.outcome = EpisodeOutcome::kTerminal;
  } else if (steps_ >= shape.max_steps) {
    step.outcome = EpisodeOutcome::kStepLimit;
  }
  outcome_ = step.outcome;
  return step;
}

}  // namespace rbplan::sim
