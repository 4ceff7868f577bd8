#ifndef RBPLAN_SIM_EXPERIMENTS_PLANNER_EXPERIMENTS_H_
#define RBPLAN_SIM_EXPERIMENTS_PLANNER_EXPERIMENTS_H_

// The planning experiments of Section IV-C (Fig. 4 and the text around it):
// cumulative reward against tree iterations, against wall-clock budget, and
// the speed-up at equal reward derived from the two.

#include "absl/status/status.h"
#include "sim/experiments/experiment_common.h"

namespace rbplan::sim::experiments {

// reward_vs_iterations.csv: RB-POMCPOW at q = 1..5 with 50 iterations (and
// q = 3 at more iterations, for the time axis); POMCPOW with the SIRPF-1000
// and POMCPOW over RBPF-100 sampled states at 50..1000 iterations. Mean
// discounted return ± s.e., planning time per step, and the mean upper bound.
absl::Status RunRewardVsIterations(const ExperimentSettings& settings);

// reward_vs_time.csv: every planner given the same wall-clock budget per plan
// (5, 10, 20, 50 ms; iteration cap high).
absl::Status RunRewardVsTime(const ExperimentSettings& settings);

// speedup.csv: from the two tables above (read back from the output dir), the
// planning time each planner needs to match the other's reward, by linear
// interpolation of its reward-against-time curve.
absl::Status RunSpeedup(const ExperimentSettings& settings);

}  // namespace rbplan::sim::experiments

#endif  // RBPLAN_SIM_EXPERIMENTS_PLANNER_EXPERIMENTS_H_
