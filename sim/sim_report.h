#ifndef RBPLAN_SIM_SIM_REPORT_H_
#define RBPLAN_SIM_SIM_REPORT_H_

// rbplan-sim's text output: a line per step (optional), a line per episode,
// and the summary over all episodes. The CSV files carry the same numbers in
// full (sim_csv.h); these lines are for people.

#include <map>
#include <string>
#include <vector>

#include "sim/sim_records.h"

namespace rbplan::sim {

struct SimSummary {
  int episodes = 0;  // failed ones included
  int goal = 0;
  int obstacle = 0;
  int step_limit = 0;
  // Episodes ended by a model's own terminal event (EpisodeOutcome::kTerminal,
  // a plug-in's), by the event's name.
  std::map<std::string, int> terminal_events;
  int failed = 0;
  // Means over the episodes that did not fail and their standard errors
  // (sample stddev / √n; 0 with a single episode): a failed episode was cut
  // short, so its returns would bias them.
  double mean_return = 0.0;
  double return_stderr = 0.0;
  double mean_discounted_return = 0.0;
  double discounted_return_stderr = 0.0;
  double mean_upper_bound = 0.0;
  double mean_steps = 0.0;
  // Server search time per plan, over every step of those episodes.
  double mean_plan_ms = 0.0;
  double wall_seconds = 0.0;
};

// Over the episodes' scalar fields (their step logs are not needed).
SimSummary Summarize(const std::vector<EpisodeRecord>& episodes, double wall_seconds);

std::string StepHeader();
std::string FormatStep(const StepRecord& step);
std::string FormatEpisode(const EpisodeRecord& episode);
// "goal", "obstacle", "step-limit", or "failed" for a failed episode.
std::string EpisodeOutcomeText(const EpisodeRecord& episode);
// Several lines, each ending in '\n'.
std::string FormatSummary(const SimSummary& summary);

}  // namespace rbplan::sim

#endif  // RBPLAN_SIM_SIM_REPORT_H_
