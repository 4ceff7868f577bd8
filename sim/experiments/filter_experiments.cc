#include "sim/experiments/filter_experiments.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "absl/strings/str_cat.h"
#include "core/filters/diagnostics.h"
#include "core/filters/rb_particle.h"
#include "core/filters/rb_particle_filter.h"
#include "core/filters/sir_particle_filter.h"
#include "core/math/angles.h"
#include "core/math/rng.h"
#include "core/models/localization/localization_model.h"
#include "core/planners/planner.h"
#include "core/quadrature/rule_cache.h"
#include "sim/experiments/closed_loop.h"
#include "world/models/localization/localization_world.h"

namespace rbplan::sim::experiments {
namespace {

using Model = LocalizationModel;

// What happened at one step of a driven trajectory.
struct StepRecord {
  int action = 0;
  ObservationVector observation;
  double rbpf_ess = 1.0;
  double sirpf_ess = 1.0;
  bool rbpf_resampled = false;
  bool sirpf_resampled = false;
  double position_nees = 0.0;        // RBPF, 2 dof
  double state_nees = 0.0;           // RBPF, 3 dof, heading error wrapped
  double nis = 0.0;                  // RBPF, 2J dof
  double sirpf_position_nees = 0.0;  // for comparison, 2 dof
};

struct DriveOptions {
  bool with_sirpf = true;
  bool with_consistency = true;
};

// The NIS of the RBPF at one step: the innovation of `observation` against
// the belief's one-step predictive, moment-matched to a Gaussian. Each
// particle's predictive is its UKF measurement prediction (ẑ_i, S_i) after a
// heading drawn from the transition and the exact Kalman predict (Algorithm
// 1, lines 2–3 without the update); the mixture's mean and covariance are
// Σ w_i ẑ_i and Σ w_i (S_i + (ẑ_i − ẑ)(ẑ_i − ẑ)ᵀ). FilterStepReport carries
// no innovation, so this is computed here from the core's pieces with its
// own random stream (the filter's is private), which draws different headings
// than the filter's update does: the predictive is the same distribution.
double MixtureNis(const RbParticleFilter<Model>& filter, int action,
                  const ObservationVector& observation, Rng& rng) {
  const Model& model = filter.model();
  const int m = model.observation_dim();
  const auto residual = [&](const ObservationVector& a, const ObservationVector& b) {
    return model.ObservationResidual(a, b);
  };
  std::vector<ObservationVector> means;
  std::vector<ObservationMatrix> covariances;
  for (const RbParticle<Model>& particle : filter.particles()) {
    const Model::PiState pi_next = model.SamplePiTransition(particle.pi, action, rng);
    RbParticle<Model> predicted = PredictRbParticle(model, particle, pi_next, action);
    const auto prediction = filter.ukf().PredictMeasurement(
        predicted.mean, predicted.covariance, model.observation_noise_covariance(),
        [&](const Model::AlphaState& alpha) { return model.Measure(pi_next, alpha); }, residual);
    means.push_back(prediction.mean);
    covariances.push_back(prediction.innovation_covariance);
  }
  const std::vector<double>& w = filter.weights();
  // Average residuals about one particle's prediction so that bearings near
  // ±π average on the right branch.
  ObservationVector offset = ObservationVector::Zero(m);
  for (size_t i = 0; i < means.size(); ++i) offset += w[i] * residual(means[i], means[0]);
  const ObservationVector mean = residual(means[0] + offset, ObservationVector::Zero(m));
  Eigen::MatrixXd covariance = Eigen::MatrixXd::Zero(m, m);
  for (size_t i = 0; i < means.size(); ++i) {
    const Eigen::VectorXd d = residual(means[i], mean);
    covariance += w[i] * (Eigen::MatrixXd(covariances[i]) + d * d.transpose());
  }
  return NormalizedErrorSquared(Eigen::VectorXd(residual(observation, mean)), covariance);
}

// Drives the RBPF-100 with RB-POMCPOW in the world seeded `world_seed`,
// feeding the SIRPF-1000 the same actions and observations.
absl::StatusOr<std::vector<StepRecord>> DriveTrajectory(
    const std::shared_ptr<const Model>& model, const Planner<Model>& planner, uint64_t world_seed,
    const DriveOptions& options) {
  const uint64_t agent_seed = AgentSeed(world_seed);
  absl::StatusOr<LocalizationWorld> world = LocalizationWorld::Create(model->options(), world_seed);
  if (!world.ok()) return world.status();
  RbpfOptions rb_options;
  rb_options.num_particles = 100;
  SirpfOptions sir_options;
  sir_options.num_particles = 1000;
  absl::StatusOr<RbParticleFilter<Model>> rbpf =
      RbParticleFilter<Model>::Create(model, rb_options, agent_seed);
  if (!rbpf.ok()) return rbpf.status();
  absl::StatusOr<SirParticleFilter<Model>> sirpf =
      SirParticleFilter<Model>::Create(model, sir_options, agent_seed ^ 0x5151ULL);
  if (!sirpf.ok()) return sirpf.status();
  Rng nis_rng(agent_seed ^ 0x4E15ULL);
  PlannerBudget budget;
  budget.max_iterations = 50;
  std::vector<StepRecord> steps;
  while (!world->done()) {
    const uint64_t plan_seed = agent_seed * 1000003ULL + static_cast<uint64_t>(steps.size());
    absl::StatusOr<PlanResult> plan = planner.PlanFromRb(rbpf->particles(), rbpf->weights(),
                                                         rb_options.ukf, budget, plan_seed, -1);
    if (!plan.ok()) return plan.status();
    StepRecord record;
    record.action = plan->best_action;
    absl::StatusOr<WorldStep> step = world->Step(record.action);
    if (!step.ok()) return step.status();
    record.observation = Eigen::Map<const Eigen::VectorXd>(
        step->observation.data(), static_cast<Eigen::Index>(step->observation.size()));
    if (options.with_consistency) {
      record.nis = MixtureNis(*rbpf, record.action, record.observation, nis_rng);
    }
    // The terminal step's observation updates the filters too: it is data the
    // filters would see, and it keeps the last step in the ESS average.
    absl::StatusOr<FilterStepReport> rb_report = rbpf->Update(record.action, record.observation);
    if (!rb_report.ok()) return rb_report.status();
    record.rbpf_ess = rb_report->normalized_ess;
    record.rbpf_resampled = rb_report->resampled;
    const Model::State& truth = world->state();
    if (options.with_sirpf) {
      absl::StatusOr<FilterStepReport> sir_report =
          sirpf->Update(record.action, record.observation);
      if (!sir_report.ok()) return sir_report.status();
      record.sirpf_ess = sir_report->normalized_ess;
      record.sirpf_resampled = sir_report->resampled;
      if (options.with_consistency) {
        const BeliefMoments<3> moments = sirpf->Moments();
        record.sirpf_position_nees =
            NormalizedErrorSquared(Eigen::VectorXd(truth.head<2>() - moments.mean.head<2>()),
                                   Eigen::MatrixXd(moments.covariance.topLeftCorner<2, 2>()));
      }
    }
    if (options.with_consistency) {
      const BeliefMoments<2> position = rbpf->AlphaMoments();
      record.position_nees =
          NormalizedErrorSquared(Eigen::VectorXd(truth.head<2>() - position.mean),
                                 Eigen::MatrixXd(position.covariance));
      const BeliefMoments<3> full = rbpf->Moments();
      Eigen::VectorXd error = truth - full.mean;
      error(2) = WrapAngle(error(2));
      record.state_nees = NormalizedErrorSquared(error, Eigen::MatrixXd(full.covariance));
    }
    steps.push_back(std::move(record));
  }
  return steps;
}

// Drives settings.episodes trajectories (or `episodes` when >= 0) in parallel.
absl::StatusOr<std::vector<std::vector<StepRecord>>> DriveAll(const ExperimentSettings& settings,
                                                               int episodes,
                                                               const DriveOptions& options) {
  absl::StatusOr<Model> created = Model::Create(LocalizationOptions());
  if (!created.ok()) return created.status();
  const auto model = std::make_shared<const Model>(*std::move(created));
  const PlannerPoint point = RbPomcpowPoint(3, 50);
  absl::StatusOr<Planner<Model>> planner =
      Planner<Model>::Create(model, point.agent.planner, std::make_shared<QuadratureRuleCache>());
  if (!planner.ok()) return planner.status();
  std::vector<std::vector<StepRecord>> trajectories(static_cast<size_t>(episodes));
  absl::Status status = ParallelFor(episodes, settings.threads, [&](int i) -> absl::Status {
    absl::StatusOr<std::vector<StepRecord>> steps =
        DriveTrajectory(model, *planner, WorldSeed(settings, i), options);
    if (!steps.ok()) return steps.status();
    trajectories[static_cast<size_t>(i)] = *std::move(steps);
    return absl::OkStatus();
  });
  if (!status.ok()) return status;
  return trajectories;
}

size_t LongestTrajectory(const std::vector<std::vector<StepRecord>>& trajectories) {
  size_t longest = 0;
  for (const auto& t : trajectories) longest = std::max(longest, t.size());
  return longest;
}

// Centred moving average over `window` steps (truncated at the ends).
std::vector<double> MovingAverage(const std::vector<double>& values, int window) {
  std::vector<double> smoothed(values.size());
  const int half = window / 2;
  const int n = static_cast<int>(values.size());
  for (int i = 0; i < n; ++i) {
    double sum = 0.0;
    int count = 0;
    for (int j = std::max(0, i - half); j <= std::min(n - 1, i + half); ++j) {
      sum += values[static_cast<size_t>(j)];
      ++count;
    }
    smoothed[static_cast<size_t>(i)] = sum / count;
  }
  return smoothed;
}

// One filter replayed over recorded sequences: the time of every Update.
template <typename Filter, typename Options>
absl::StatusOr<std::vector<double>> TimeUpdates(
    const std::shared_ptr<const Model>& model, const Options& options,
    const std::vector<std::vector<StepRecord>>& recordings) {
  std::vector<double> millis;
  for (size_t r = 0; r < recordings.size(); ++r) {
    absl::StatusOr<Filter> filter = Filter::Create(model, options, 7919 + r);
    if (!filter.ok()) return filter.status();
    for (const StepRecord& step : recordings[r]) {
      const auto start = std::chrono::steady_clock::now();
      absl::StatusOr<FilterStepReport> report = filter->Update(step.action, step.observation);
      const auto stop = std::chrono::steady_clock::now();
      if (!report.ok()) return report.status();
      millis.push_back(std::chrono::duration<double, std::milli>(stop - start).count());
    }
  }
  return millis;
}

}  // namespace

absl::Status RunTable1(const ExperimentSettings& settings) {
  // Recorded sequences: the first few trajectories of the ESS experiment.
  const int recordings_count = settings.quick ? 2 : 10;
  DriveOptions drive;
  drive.with_sirpf = false;
  drive.with_consistency = false;
  absl::StatusOr<std::vector<std::vector<StepRecord>>> recordings =
      DriveAll(settings, recordings_count, drive);
  if (!recordings.ok()) return recordings.status();
  absl::StatusOr<Model> created = Model::Create(LocalizationOptions());
  if (!created.ok()) return created.status();
  const auto model = std::make_shared<const Model>(*std::move(created));
  // Table I of the paper (Julia, their machine), in ms.
  struct PaperRow {
    int particles;
    double rbpf_ms;
    double sirpf_ms;
  };
  std::vector<PaperRow> rows = {{100, 9.073, 4.336}, {1000, 90.92, 32.14}, {10000, 910.2, 315.4}};
  if (settings.quick) rows.pop_back();
  CsvTable table({"filter", "particles", "updates", "median_ms", "mean_ms", "us_per_particle",
                  "paper_ms"});
  for (const PaperRow& row : rows) {
    for (const bool rb : {true, false}) {
      absl::StatusOr<std::vector<double>> millis;
      if (rb) {
        RbpfOptions options;
        options.num_particles = row.particles;
        millis = TimeUpdates<RbParticleFilter<Model>>(model, options, *recordings);
      } else {
        SirpfOptions options;
        options.num_particles = row.particles;
        millis = TimeUpdates<SirParticleFilter<Model>>(model, options, *recordings);
      }
      if (!millis.ok()) return millis.status();
      const double median = Median(*millis);
      const double mean = Mean(*millis);
      table.AddRow({rb ? "rbpf" : "sirpf", Cell(row.particles),
                    Cell(static_cast<int64_t>(millis->size())), Cell(median), Cell(mean),
                    Cell(1e3 * median / row.particles), Cell(rb ? row.rbpf_ms : row.sirpf_ms)});
      std::printf("  %-5s %6d particles: median %.4f ms, mean %.4f ms over %zu updates "
                  "(paper %.3f ms)\n",
                  rb ? "rbpf" : "sirpf", row.particles, median, mean, millis->size(),
                  rb ? row.rbpf_ms : row.sirpf_ms);
    }
  }
  const std::string path = OutputPath(settings, "table1.csv");
  if (absl::Status status = table.Write(path); !status.ok()) return status;
  return CheckCsv(path, 2 * static_cast<int>(rows.size()),
                  {"particles", "updates", "median_ms", "mean_ms", "us_per_particle", "paper_ms"});
}

absl::Status RunEss(const ExperimentSettings& settings) {
  DriveOptions drive;
  drive.with_consistency = false;
  absl::StatusOr<std::vector<std::vector<StepRecord>>> trajectories =
      DriveAll(settings, settings.episodes, drive);
  if (!trajectories.ok()) return trajectories.status();
  const size_t longest = LongestTrajectory(*trajectories);
  std::vector<double> rb_mean(longest), sir_mean(longest), rb_resampled(longest),
      sir_resampled(longest), runs(longest);
  double rb_all = 0, sir_all = 0, rb_below = 0, sir_below = 0, total = 0;
  for (size_t k = 0; k < longest; ++k) {
    for (const auto& t : *trajectories) {
      if (k >= t.size()) continue;
      runs[k] += 1;
      rb_mean[k] += t[k].rbpf_ess;
      sir_mean[k] += t[k].sirpf_ess;
      rb_resampled[k] += t[k].rbpf_resampled;
      sir_resampled[k] += t[k].sirpf_resampled;
      rb_all += t[k].rbpf_ess;
      sir_all += t[k].sirpf_ess;
      rb_below += t[k].rbpf_ess < 0.5;
      sir_below += t[k].sirpf_ess < 0.5;
      total += 1;
    }
    rb_mean[k] /= runs[k];
    sir_mean[k] /= runs[k];
    rb_resampled[k] /= runs[k];
    sir_resampled[k] /= runs[k];
  }
  constexpr int kWindow = 5;
  const std::vector<double> rb_smooth = MovingAverage(rb_mean, kWindow);
  const std::vector<double> sir_smooth = MovingAverage(sir_mean, kWindow);
  CsvTable table({"step", "runs", "rbpf100_ess", "sirpf1000_ess", "rbpf100_ess_ma5",
                  "sirpf1000_ess_ma5", "rbpf100_resample_rate", "sirpf1000_resample_rate",
                  "threshold"});
  for (size_t k = 0; k < longest; ++k) {
    table.AddRow({Cell(static_cast<int64_t>(k + 1)), Cell(runs[k]), Cell(rb_mean[k]),
                  Cell(sir_mean[k]), Cell(rb_smooth[k]), Cell(sir_smooth[k]),
                  Cell(rb_resampled[k]), Cell(sir_resampled[k]), Cell(0.5)});
  }
  std::printf("  mean normalized ESS over all %g steps: RBPF-100 %.3f, SIRPF-1000 %.3f; "
              "steps below 0.5: RBPF %.3f, SIRPF %.3f\n",
              total, rb_all / total, sir_all / total, rb_below / total, sir_below / total);
  const std::string path = OutputPath(settings, "ess.csv");
  if (absl::Status status = table.Write(path); !status.ok()) return status;
  return CheckCsv(path, -1,
                  {"step", "runs", "rbpf100_ess", "sirpf1000_ess", "rbpf100_ess_ma5",
                   "sirpf1000_ess_ma5", "rbpf100_resample_rate", "sirpf1000_resample_rate"});
}

absl::Status RunNees(const ExperimentSettings& settings) {
  DriveOptions drive;
  absl::StatusOr<std::vector<std::vector<StepRecord>>> trajectories =
      DriveAll(settings, settings.episodes, drive);
  if (!trajectories.ok()) return trajectories.status();
  absl::StatusOr<Model> created = Model::Create(LocalizationOptions());
  if (!created.ok()) return created.status();
  const int observation_dim = created->observation_dim();
  const size_t longest = LongestTrajectory(*trajectories);
  CsvTable table({"step", "runs", "position_nees", "position_lower", "position_upper",
                  "state_nees", "state_lower", "state_upper", "nis", "nis_lower", "nis_upper",
                  "sirpf_position_nees", "position_nees_median", "state_nees_median",
                  "nis_median", "sirpf_position_nees_median"});
  // Medians beside the means: a belief whose heading particles have collapsed
  // has a near-singular covariance, and one such step dominates a mean.
  std::vector<double> all_position, all_state, all_nis, all_sir;
  // Pooled over every (run, step): one average per statistic and its bounds.
  double pooled_position = 0, pooled_state = 0, pooled_nis = 0, pooled_sir = 0, pooled_n = 0;
  int position_inside = 0, state_inside = 0, nis_inside = 0, sir_inside = 0;
  for (size_t k = 0; k < longest; ++k) {
    double runs = 0, position = 0, state = 0, nis = 0, sir = 0;
    std::vector<double> step_position, step_state, step_nis, step_sir;
    for (const auto& t : *trajectories) {
      if (k >= t.size()) continue;
      runs += 1;
      step_position.push_back(t[k].position_nees);
      step_state.push_back(t[k].state_nees);
      step_nis.push_back(t[k].nis);
      step_sir.push_back(t[k].sirpf_position_nees);
      position += t[k].position_nees;
      state += t[k].state_nees;
      nis += t[k].nis;
      sir += t[k].sirpf_position_nees;
    }
    pooled_position += position;
    pooled_state += state;
    pooled_nis += nis;
    pooled_sir += sir;
    pooled_n += runs;
    const int n = static_cast<int>(runs);
    const ChiSquareBounds pb = AverageNeesBounds(2, n);
    const ChiSquareBounds sb = AverageNeesBounds(3, n);
    const ChiSquareBounds nb = AverageNeesBounds(observation_dim, n);
    position /= runs;
    state /= runs;
    nis /= runs;
    position_inside += position >= pb.lower && position <= pb.upper;
    state_inside += state >= sb.lower && state <= sb.upper;
    nis_inside += nis >= nb.lower && nis <= nb.upper;
    sir /= runs;
    sir_inside += sir >= pb.lower && sir <= pb.upper;
    table.AddRow({Cell(static_cast<int64_t>(k + 1)), Cell(n), Cell(position), Cell(pb.lower),
                  Cell(pb.upper), Cell(state), Cell(sb.lower), Cell(sb.upper), Cell(nis),
                  Cell(nb.lower), Cell(nb.upper), Cell(sir), Cell(Median(step_position)),
                  Cell(Median(step_state)), Cell(Median(step_nis)), Cell(Median(step_sir))});
    all_position.insert(all_position.end(), step_position.begin(), step_position.end());
    all_state.insert(all_state.end(), step_state.begin(), step_state.end());
    all_nis.insert(all_nis.end(), step_nis.begin(), step_nis.end());
    all_sir.insert(all_sir.end(), step_sir.begin(), step_sir.end());
  }
  const std::string path = OutputPath(settings, "nees.csv");
  if (absl::Status status = table.Write(path); !status.ok()) return status;
  if (absl::Status status =
          CheckCsv(path, -1,
                   {"step", "runs", "position_nees", "position_lower", "position_upper",
                    "state_nees", "state_lower", "state_upper", "nis", "nis_lower", "nis_upper",
                    "sirpf_position_nees", "position_nees_median", "state_nees_median",
                    "nis_median", "sirpf_position_nees_median"});
      !status.ok()) {
    return status;
  }
  const int pooled = static_cast<int>(pooled_n);
  CsvTable summary({"statistic", "dof", "samples", "mean", "lower95", "upper95",
                    "steps_inside_per_step_bounds", "steps", "median", "chi2_median",
                    "fraction_above_chi2_99"});
  const auto add = [&](const std::string& name, int dof, double sum, int inside,
                       const std::vector<double>& all) {
    const ChiSquareBounds b = AverageNeesBounds(dof, pooled);
    // The share of single values beyond χ²'s 99% quantile: 0.01 if consistent.
    const double q99 = ChiSquareQuantile(0.99, dof);
    double above = 0;
    for (const double v : all) above += v > q99;
    summary.AddRow({name, Cell(dof), Cell(pooled), Cell(sum / pooled_n), Cell(b.lower),
                    Cell(b.upper), Cell(inside), Cell(static_cast<int64_t>(longest)),
                    Cell(Median(all)), Cell(ChiSquareQuantile(0.5, dof)),
                    Cell(above / pooled_n)});
    std::printf("  %-20s (%d dof): mean %.3f over %d (run, step) pairs, pooled 95%% bounds "
                "[%.3f, %.3f]; %d of %zu per-step averages inside their bounds; median %.3f "
                "(chi2 %.3f); %.3f above the chi2 99%% quantile\n",
                name.c_str(), dof, sum / pooled_n, pooled, b.lower, b.upper, inside, longest,
                Median(all), ChiSquareQuantile(0.5, dof), above / pooled_n);
  };
  add("rbpf_position_nees", 2, pooled_position, position_inside, all_position);
  add("rbpf_state_nees", 3, pooled_state, state_inside, all_state);
  add("rbpf_nis", observation_dim, pooled_nis, nis_inside, all_nis);
  add("sirpf_position_nees", 2, pooled_sir, sir_inside, all_sir);
  const std::string summary_path = OutputPath(settings, "nees_summary.csv");
  if (absl::Status status = summary.Write(summary_path); !status.ok()) return status;
  return CheckCsv(summary_path, 4,
                  {"dof", "samples", "mean", "lower95", "upper95", "median", "chi2_median",
                   "fraction_above_chi2_99"});
}

}  // namespace rbplan::sim::experiments
