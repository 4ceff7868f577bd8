#include "sim/sim_report.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace rbplan::sim {
namespace {

struct MeanAndError {
  double mean = 0.0;
  double stderr_of_mean = 0.0;
};

MeanAndError Estimate(const std::vector<double>& values) {
  MeanAndError out;
  if (values.empty()) return out;
  double sum = 0.0;
  for (double v : values) sum += v;
  out.mean = sum / static_cast<double>(values.size());
  if (values.size() < 2) return out;
  double squares = 0.0;
  for (double v : values) squares += (v - out.mean) * (v - out.mean);
  const double n = static_cast<double>(values.size());
  out.stderr_of_mean = std::sqrt(squares / (n - 1.0) / n);
  return out;
}

double Percent(int part, int whole) { return whole > 0 ? 100.0 * part / whole : 0.0; }

}  // namespace

SimSummary Summarize(const std::vector<EpisodeRecord>& episodes, double wall_seconds) {
  SimSummary summary;
  summary.episodes = static_cast<int>(episodes.size());
  summary.wall_seconds = wall_seconds;
  std::vector<double> returns, discounted;
  double upper = 0.0, steps = 0.0, plan_ms = 0.0;
  for (const EpisodeRecord& e : episodes) {
    if (e.failed()) {
      ++summary.failed;
      continue;
    }
    switch (e.outcome) {
      case EpisodeOutcome::kGoal:
        ++summary.goal;
        break;
      case EpisodeOutcome::kObstacle:
        ++summary.obstacle;
        break;
      case EpisodeOutcome::kStepLimit:
      case EpisodeOutcome::kRunning:
        ++summary.step_limit;
        break;
      case EpisodeOutcome::kTerminal:
        ++summary.terminal_events[EpisodeOutcomeText(e)];
        break;
    }
    returns.push_back(e.undiscounted_return);
    discounted.push_back(e.discounted_return);
    upper += e.upper_bound;
    steps += e.steps;
    plan_ms += e.total_plan_ms;
  }
  const MeanAndError r = Estimate(returns);
  const MeanAndError d = Estimate(discounted);
  summary.mean_return = r.mean;
  summary.return_stderr = r.stderr_of_mean;
  summary.mean_discounted_return = d.mean;
  summary.discounted_return_stderr = d.stderr_of_mean;
  if (const int completed = summary.episodes - summary.failed; completed > 0) {
    summary.mean_upper_bound = upper / completed;
    summary.mean_steps = steps / completed;
  }
  if (steps > 0) summary.mean_plan_ms = plan_ms / steps;
  return summary;
}

std::string StepHeader() {
  return absl::StrFormat("%4s %4s %-14s %8s %8s %7s %8s %8s %7s %7s %6s %8s %6s %6s %8s", "ep",
                         "step", "action", "true_x", "true_y", "true_th", "mean_x", "mean_y",
                         "sd_x", "sd_y", "ess", "reward", "iters", "visits", "plan_ms");
}

std::string FormatStep(const StepRecord& s) {
  return absl::StrFormat(
      "%4d %4d %-14s %8.3f %8.3f %7.3f %8.3f %8.3f %7.3f %7.3f %6.3f %8.3f %6d %6d %8.2f",
      s.episode, s.step, s.action_name, s.true_state[0], s.true_state[1], s.true_state[2],
      s.belief_mean[0], s.belief_mean[1], std::sqrt(std::max(0.0, s.belief_covariance[0])),
      std::sqrt(std::max(0.0, s.belief_covariance[4])), s.ess, s.reward, s.plan_iterations,
      s.plan_visits, s.plan_ms);
}

std::string EpisodeOutcomeText(const EpisodeRecord& episode) {
  if (episode.failed()) return "failed";
  return episode.outcome_name.empty() ? EpisodeOutcomeName(episode.outcome) : episode.outcome_name;
}

std::string FormatEpisode(const EpisodeRecord& e) {
  const double mean_plan_ms = e.steps > 0 ? e.total_plan_ms / e.steps : 0.0;
  std::string line = absl::StrFormat(
      "episode %d: outcome=%s steps=%d return=%.3f discounted_return=%.3f upper_bound=%.3f "
      "mean_plan_ms=%.2f world_seed=%d session_seed=%d",
      e.episode, EpisodeOutcomeText(e), e.steps, e.undiscounted_return, e.discounted_return,
      e.upper_bound, mean_plan_ms, e.world_seed, e.session_seed);
  if (e.retries > 0) absl::StrAppendFormat(&line, " retries=%d", e.retries);
  if (e.failed()) absl::StrAppendFormat(&line, " error=\"%s\"", e.status.ToString());
  return line;
}

std::string FormatSummary(const SimSummary& s) {
  std::string out = absl::StrFormat("summary: %d episode%s in %.2f s\n", s.episodes,
                                    s.episodes == 1 ? "" : "s", s.wall_seconds);
  absl::StrAppendFormat(&out, "  goal %d (%.1f%%), obstacle %d (%.1f%%), step limit %d (%.1f%%)",
                        s.goal, Percent(s.goal, s.episodes), s.obstacle,
                        Percent(s.obstacle, s.episodes), s.step_limit,
                        Percent(s.step_limit, s.episodes));
  if (s.failed > 0) {
    absl::StrAppendFormat(&out, ", failed %d (%.1f%%)", s.failed, Percent(s.failed, s.episodes));
  }
  absl::StrAppend(&out, "\n");
  // A line of its own, only for a model with events of its own, so that
  // the built-in models' summaries stay as they were.
  if (!s.terminal_events.empty()) {
    absl::StrAppend(&out, "  terminal events:");
    const char* separator = " ";
    for (const auto& [name, count] : s.terminal_events) {
      absl::StrAppendFormat(&out, "%s%s %d (%.1f%%)", separator, name, count,
                            Percent(count, s.episodes));
      separator = ", ";
    }
    absl::StrAppend(&out, "\n");
  }
  absl::StrAppendFormat(
      &out, "  return %.3f ± %.3f, discounted return %.3f ± %.3f (± one standard error%s)\n",
      s.mean_return, s.return_stderr, s.mean_discounted_return, s.discounted_return_stderr,
      s.failed > 0 ? ", over the episodes that did not fail" : "");
  absl::StrAppendFormat(
      &out, "  upper bound %.3f (mean), steps %.1f (mean), plan time %.2f ms (mean per plan)\n",
      s.mean_upper_bound, s.mean_steps, s.mean_plan_ms);
  return out;
}

}  // namespace rbplan::sim
