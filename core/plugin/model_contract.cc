#include "core/plugin/model_contract.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstring>
#include <string>
#include <thread>
#include <utility>

#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "core/math/angles.h"
#include "core/math/rng.h"

namespace rbplan {
namespace {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;

// What one walk saw: every number the model returned, in order (compared
// bit for bit between runs), and the first breach of each kind.
struct WalkRecord {
  std::vector<double> numbers;
  absl::Status numbers_status;
  absl::Status observation_status;
};

// A draw from N(0, c) through c's eigendecomposition, V diag(√λ) z (a
// semidefinite c's rounding below 0 clamped).
Vector DrawThrough(const Eigen::SelfAdjointEigenSolver<Matrix>& eigen, Rng& rng) {
  Vector z(eigen.eigenvalues().size());
  for (int i = 0; i < z.size(); ++i) z(i) = rng.Normal();
  const Vector root = eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return Vector(eigen.eigenvectors() * root.asDiagonal() * z);
}

class Walker {
 public:
  explicit Walker(const PluginModel& model) : model_(model), s_(model.shape()) {}

  WalkRecord Walk(uint64_t seed, int steps) const {
    WalkRecord record;
    Rng rng(seed);
    const int ns = s_.sampled_dim, na = s_.analytic_dim, nm = s_.observation_dim;
    Vector pi(ns), pi_next(ns), mean(na), alpha(na), alpha_next(na), b(na), z(nm), noisy(nm);
    Matrix covariance(na, na), f(na, na), q(na, na), r(nm, nm);
    const auto keep = [&](const double* values, int count, const std::string& what) {
      for (int i = 0; i < count; ++i) {
        if (!std::isfinite(values[i]) && record.numbers_status.ok()) {
          record.numbers_status = Breach(absl::StrCat(what, "[", i, "] is ", values[i]));
        }
        record.numbers.push_back(values[i]);
      }
    };
    model_.SampleInitialSampled(rng, pi.data());
    keep(pi.data(), ns, "sample_initial_sampled: sampled");
    model_.InitialAnalytic(mean.data(), covariance.data());
    keep(mean.data(), na, "initial_analytic: mean");
    keep(covariance.data(), na * na, "initial_analytic: covariance");
    if (!record.numbers_status.ok()) return record;
    absl::StatusOr<Vector> initial_noise =
        CheckedDraw(covariance, "initial_analytic: covariance", true, rng);
    if (!initial_noise.ok()) {
      record.numbers_status = initial_noise.status();
      return record;
    }
    alpha = mean + *initial_noise;
    for (int step = 0; step < steps; ++step) {
      const int action = static_cast<int>(rng.UniformInt(static_cast<uint64_t>(s_.num_actions)));
      const std::string at = absl::StrCat("step ", step, ", action ", action, ": ");
      model_.SampleSampledTransition(pi.data(), action, rng, pi_next.data());
      keep(pi_next.data(), ns, at + "sample_sampled_transition");
      model_.AnalyticTransition(pi.data(), pi_next.data(), action, f.data(), b.data(), q.data());
      keep(f.data(), na * na, at + "analytic_transition: F");
      keep(b.data(), na, at + "analytic_transition: b");
      keep(q.data(), na * na, at + "analytic_transition: Q");
      if (!record.numbers_status.ok()) return record;
      absl::StatusOr<Vector> transition_noise =
          CheckedDraw(q, at + "analytic_transition: Q", false, rng);
      if (!transition_noise.ok()) {
        record.numbers_status = transition_noise.status();
        return record;
      }
      alpha_next = f * alpha + b + *transition_noise;
      model_.Measure(pi_next.data(), alpha_next.data(), z.data());
      keep(z.data(), nm, at + "measure");
      model_.ObservationNoise(pi_next.data(), r.data());
      keep(r.data(), nm * nm, at + "observation_noise: R");
      if (!record.numbers_status.ok()) return record;
      absl::StatusOr<Vector> sensor_noise = CheckedDraw(r, at + "observation_noise: R", true, rng);
      if (!sensor_noise.ok()) {
        record.numbers_status = sensor_noise.status();
        return record;
      }
      noisy = z + *sensor_noise;
      if (absl::Status accepted = model_.CheckObservation(noisy.data());
          !accepted.ok() && record.observation_status.ok()) {
        record.observation_status =
            Breach(absl::StrCat(at,
                                "check_observation refuses an observation its own sensor "
                                "gave (h plus noise drawn from R): ",
                                accepted.message()));
      }
      const rbplan_step_outcome outcome =
          model_.EvaluateStep(pi_next.data(), alpha_next.data(), action);
      keep(&outcome.running_reward, 1, at + "evaluate_step: running_reward");
      if (outcome.terminal_event < -1 || outcome.terminal_event >= s_.num_terminal_events) {
        record.numbers_status =
            Breach(absl::StrCat(at, "evaluate_step: terminal_event ", outcome.terminal_event,
                                " is not -1 or in [0, ", s_.num_terminal_events, ")"));
        return record;
      }
      record.numbers.push_back(outcome.terminal_event);
      if (model_.family().has_rollout_policy()) {
        const int rollout = model_.RolloutAction(pi_next.data(), alpha_next.data());
        if (rollout < 0 || rollout >= s_.num_actions) {
          record.numbers_status = Breach(absl::StrCat(at, "rollout_action returned ", rollout,
                                                      ", not in [0, ", s_.num_actions, ")"));
          return record;
        }
        record.numbers.push_back(rollout);
      }
      if (model_.family().has_leaf_value()) {
        const double value = model_.LeafValue(pi_next.data(), alpha_next.data());
        keep(&value, 1, at + "leaf_value");
      }
      if (model_.family().has_full_state_views()) {
        Vector state(ns + na), state_next(ns + na), sampled_z(nm);
        state << pi, alpha;
        model_.SampleTransition(state.data(), action, rng, state_next.data());
        keep(state_next.data(), ns + na, at + "sample_transition");
        state << pi_next, alpha_next;
        model_.SampleObservation(state.data(), rng, sampled_z.data());
        keep(sampled_z.data(), nm, at + "sample_observation");
        const double log_likelihood = model_.ObservationLogLikelihood(noisy.data(), state.data());
        keep(&log_likelihood, 1, at + "observation_log_likelihood");
        const double expected = GaussianLogDensity(noisy - z, r);
        if (record.numbers_status.ok() &&
            !(std::abs(log_likelihood - expected) <= 1e-8 * std::max(1.0, std::abs(expected)))) {
          record.numbers_status = Breach(absl::StrCat(
              at, "observation_log_likelihood gives ", log_likelihood,
              " where log N(o; h(s), R(s^pi)) of measure and observation_noise is ", expected));
        }
      }
      if (!record.numbers_status.ok()) return record;
      pi = pi_next;
      alpha = alpha_next;
      if (outcome.terminal_event >= 0) break;
    }
    // NaN is what a client that lost a reading might send: it must not
    // reach the filters.
    noisy(0) = std::nan("");
    if (model_.CheckObservation(noisy.data()).ok() && record.observation_status.ok()) {
      record.observation_status =
          Breach("check_observation accepts an observation whose component 0 is NaN");
    }
    return record;
  }

 private:
  static absl::Status Breach(const std::string& why) { return absl::FailedPreconditionError(why); }

  // A draw from N(0, c), once c is found symmetric (to rounding) and
  // positive definite, or with `definite` false, semidefinite (a transition
  // may leave a component noise-free); else the breach. One
  // eigendecomposition serves the check and the draw.
  static absl::StatusOr<Vector> CheckedDraw(const Matrix& c, const std::string& what,
                                            bool definite, Rng& rng) {
    const double scale = std::max(1.0, c.cwiseAbs().maxCoeff());
    if ((c - c.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) {
      return Breach(absl::StrCat(what, " is not symmetric"));
    }
    const Eigen::SelfAdjointEigenSolver<Matrix> eigen(c);
    const double least = eigen.eigenvalues().minCoeff();
    if (definite ? !(least > 0.0) : least < -1e-12 * scale) {
      return Breach(absl::StrCat(what, " is not positive ", definite ? "definite" : "semidefinite",
                                 " (least eigenvalue ", least, ")"));
    }
    return DrawThrough(eigen, rng);
  }

  // log N(residual; 0, r) with the observation's angle components of the
  // residual wrapped, as the host computes it from measure and
  // observation_noise.
  double GaussianLogDensity(Vector residual, const Matrix& r) const {
    for (int i = 0; i < residual.size(); ++i) {
      if (model_.observation_component_is_angle(i)) residual(i) = WrapAngle(residual(i));
    }
    const Eigen::LLT<Matrix> llt(r);
    const Matrix& l = llt.matrixL();
    double log_determinant = 0.0;
    for (int i = 0; i < r.rows(); ++i) log_determinant += 2.0 * std::log(l(i, i));
    const Vector whitened = llt.matrixL().solve(residual);
    return -0.5 * (whitened.squaredNorm() + log_determinant +
                   static_cast<double>(r.rows()) * std::log(2.0 * M_PI));
  }

  const PluginModel& model_;
  const rbplan_model_shape s_;
};

// Draws of one vector quantity, an angle component kept as its cosine and
// sine (so that draws either side of ±pi agree), compared by their means
// and variances.
class Draws {
 public:
  explicit Draws(std::vector<bool> angles) : angles_(std::move(angles)) {}
  void Add(const Vector& x) {
    std::vector<double> row;
    for (int i = 0; i < x.size(); ++i) {
      if (angles_[i]) {
        row.push_back(std::cos(x(i)));
        row.push_back(std::sin(x(i)));
      } else {
        row.push_back(x(i));
      }
    }
    rows_.push_back(std::move(row));
  }
  // Why `other`'s mean or variance of some coordinate differs from these
  // draws' by more than 6 standard errors of the difference (empty when
  // none does). The same number of draws of each.
  std::string Disagreement(const Draws& other) const {
    const size_t width = rows_.empty() ? 0 : rows_[0].size();
    for (size_t k = 0; k < width; ++k) {
      const Summary a = Summarize(k), b = other.Summarize(k);
      const double n = static_cast<double>(rows_.size());
      const double slack = 1e-9 * (1.0 + std::abs(a.mean) + std::abs(b.mean) + a.variance +
                                   b.variance);
      if (std::abs(a.mean - b.mean) > 6.0 * std::sqrt((a.variance + b.variance) / n) + slack) {
        return absl::StrCat("coordinate ", k, ": mean ", b.mean, " where ", a.mean, " is expected");
      }
      // The variance of a sample variance is about (mu_4 - sigma^4) / n.
      const double spread = std::max(a.fourth - a.variance * a.variance, 0.0) +
                            std::max(b.fourth - b.variance * b.variance, 0.0);
      if (std::abs(a.variance - b.variance) > 6.0 * std::sqrt(spread / n) + slack) {
        return absl::StrCat("coordinate ", k, ": variance ", b.variance, " where ", a.variance,
                            " is expected");
      }
    }
    return "";
  }

 private:
  struct Summary {
    double mean = 0.0, variance = 0.0, fourth = 0.0;  // central moments
  };
  Summary Summarize(size_t k) const {
    Summary out;
    const double n = static_cast<double>(rows_.size());
    for (const std::vector<double>& row : rows_) out.mean += row[k] / n;
    for (const std::vector<double>& row : rows_) {
      const double e = row[k] - out.mean;
      out.variance += e * e / n;
      out.fourth += e * e * e * e / n;
    }
    return out;
  }
  std::vector<bool> angles_;
  std::vector<std::vector<double>> rows_;
};

// A plug-in's own full-state views against the host's composition of them
// from its parts, by Monte Carlo: from an initial state, for each of the
// first four actions, the next state's and then the observation's means and
// variances over `draws` draws of each.
absl::Status CheckFullStateViews(const PluginModel& model, uint64_t seed, int draws) {
  const rbplan_model_shape s = model.shape();
  const int ns = s.sampled_dim, na = s.analytic_dim, nm = s.observation_dim;
  std::vector<bool> state_angles(ns + na, false), observation_angles(nm);
  for (int c = 0; c < ns; ++c) state_angles[c] = model.state_component_is_angle(c);
  for (int c = 0; c < nm; ++c) observation_angles[c] = model.observation_component_is_angle(c);
  Rng rng(seed);
  Vector state(ns + na), pi(ns), pi_next(ns), mean(na), b(na), next(ns + na), z(nm), h(nm);
  Matrix covariance(na, na), f(na, na), q(na, na), r(nm, nm);
  model.SampleInitialSampled(rng, pi.data());
  model.InitialAnalytic(mean.data(), covariance.data());
  state << pi, mean;
  for (int action = 0; action < std::min(s.num_actions, 4); ++action) {
    Draws composed(state_angles), own(state_angles);
    Draws composed_z(observation_angles), own_z(observation_angles);
    for (int k = 0; k < draws; ++k) {
      model.SampleSampledTransition(pi.data(), action, rng, pi_next.data());
      model.AnalyticTransition(pi.data(), pi_next.data(), action, f.data(), b.data(), q.data());
      const Eigen::SelfAdjointEigenSolver<Matrix> q_eigen(q);
      next << pi_next, f * mean + b + DrawThrough(q_eigen, rng);
      composed.Add(next);
      model.Measure(next.data(), next.data() + ns, h.data());
      model.ObservationNoise(next.data(), r.data());
      const Eigen::SelfAdjointEigenSolver<Matrix> r_eigen(r);
      composed_z.Add(h + DrawThrough(r_eigen, rng));
      model.SampleTransition(state.data(), action, rng, next.data());
      own.Add(next);
      model.SampleObservation(next.data(), rng, z.data());
      own_z.Add(z);
    }
    if (const std::string why = composed.Disagreement(own); !why.empty()) {
      return absl::FailedPreconditionError(absl::StrCat(
          "action ", action, ": sample_transition's next state, ", why,
          " from sample_sampled_transition and analytic_transition"));
    }
    if (const std::string why = composed_z.Disagreement(own_z); !why.empty()) {
      return absl::FailedPreconditionError(
          absl::StrCat("action ", action, ": sample_observation's observation, ", why,
                       " from measure and observation_noise"));
    }
  }
  return absl::OkStatus();
}

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

uint64_t WalkSeed(uint64_t seed, int walk) {
  return Rng(seed).Fork(static_cast<uint64_t>(walk)).NextU64();
}

}  // namespace

std::vector<ContractCheck> CheckModelContract(const PluginModelFamily& family,
                                              const std::vector<double>& values,
                                              const ContractOptions& options) {
  std::vector<ContractCheck> checks;
  absl::StatusOr<std::shared_ptr<const PluginModel>> model = family.Create(values, "parameters");
  checks.push_back({"makes a model of these parameters", model.status()});
  if (!model.ok()) return checks;

  const Walker walker(**model);
  std::vector<WalkRecord> walks;
  for (int k = 0; k < options.walks; ++k)
    walks.push_back(walker.Walk(WalkSeed(options.seed, k), options.steps));

  absl::Status numbers = absl::OkStatus();
  absl::Status observations = absl::OkStatus();
  for (const WalkRecord& walk : walks) {
    if (numbers.ok()) numbers = walk.numbers_status;
    if (observations.ok()) observations = walk.observation_status;
  }
  checks.push_back(
      {"finite numbers, covariances symmetric and positive definite, events and "
       "actions in range",
       numbers});
  checks.push_back({"check_observation accepts what the sensor gives, refuses NaN", observations});

  // Determinism: the same seed again, on the same model and on a second one.
  const WalkRecord again = walker.Walk(WalkSeed(options.seed, 0), options.steps);
  checks.push_back(
      {"deterministic with a seed",
       SameBits(again.numbers, walks[0].numbers)
           ? absl::OkStatus()
           : absl::FailedPreconditionError(
                 "the same seed gave other numbers: the model draws randomness from somewhere "
                 "other than the rbplan_random it is given, or keeps state between calls")});
  absl::StatusOr<std::shared_ptr<const PluginModel>> twin = family.Create(values, "parameters");
  absl::Status independent = twin.status();
  if (twin.ok() && !SameBits(Walker(**twin).Walk(WalkSeed(options.seed, 0), options.steps).numbers,
                             walks[0].numbers)) {
    independent = absl::FailedPreconditionError(
        "a second model of the same parameters gave other numbers for the same seed: models "
        "share state");
  }
  checks.push_back({"two models of the same parameters agree", independent});

  if ((*model)->family().has_full_state_views()) {
    checks.push_back({"the full-state views draw the distribution the parts describe",
                      CheckFullStateViews(**model, options.seed, options.full_state_draws)});
  }

  if (options.threads) {
    // The planners call one model from every search thread at once.
    std::vector<WalkRecord> parallel(walks.size());
    std::thread other([&] {
      for (size_t k = 0; k < walks.size(); k += 2) {
        parallel[k] = walker.Walk(WalkSeed(options.seed, static_cast<int>(k)), options.steps);
      }
    });
    for (size_t k = 1; k < walks.size(); k += 2) {
      parallel[k] = walker.Walk(WalkSeed(options.seed, static_cast<int>(k)), options.steps);
    }
    other.join();
    absl::Status agree = absl::OkStatus();
    for (size_t k = 0; k < walks.size() && agree.ok(); ++k) {
      if (!SameBits(parallel[k].numbers, walks[k].numbers)) {
        agree = absl::FailedPreconditionError(
            absl::StrCat("walk ", k,
                         " gave other numbers when another thread used the model at the same "
                         "time: it is not safe to call from several threads"));
      }
    }
    checks.push_back({"calls from two threads at once agree with calls from one", agree});
  }
  return checks;
}

absl::Status ContractStatus(const std::vector<ContractCheck>& checks) {
  for (const ContractCheck& check : checks) {
    if (!check.result.ok()) {
      return absl::Status(check.result.code(),
                          absl::StrCat(check.name, ": ", check.result.message()));
    }
  }
  return absl::OkStatus();
}

}  // namespace rbplan
