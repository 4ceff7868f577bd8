#ifndef RBPLAN_SIM_EXPERIMENTS_FILTER_EXPERIMENTS_H_
#define RBPLAN_SIM_EXPERIMENTS_FILTER_EXPERIMENTS_H_

// The filter experiments of Section IV-B and Table I: belief-update time,
// normalized ESS of the RBPF-100 against the SIRPF-1000, and the RBPF's
// NEES/NIS consistency.
//
// All three run the filters on the same true trajectories: the world seeded
// base + i, driven by RB-POMCPOW (Smolyak q = 3 in Simulate, the mean in
// Rollout, 50 iterations) planning from the RBPF-100 — the paper's agent. The
// SIRPF-1000 is fed the same actions and observations, so the two filters'
// ESS are compared on identical data.

#include "absl/status/status.h"
#include "sim/experiments/experiment_common.h"

namespace rbplan::sim::experiments {

// table1.csv: time per Update of the RBPF and the SIRPF at 100, 1,000 and
// 10,000 particles over recorded (action, observation) sequences; median and
// mean, with the paper's Table I beside them. Single-threaded whatever
// --threads says, so that the timed filter does not share a core with
// another worker of this tool.
absl::Status RunTable1(const ExperimentSettings& settings);

// ess.csv: normalized ESS (before resampling) per step, averaged over the
// episodes still running at that step, with a centred moving average and the
// 0.5 resampling threshold.
absl::Status RunEss(const ExperimentSettings& settings);

// nees.csv and nees_summary.csv: the RBPF's position NEES (2 dof), full-state
// NEES (3 dof) and NIS (2J dof) per step averaged over runs, with two-sided
// 95% χ² bounds for that many runs.
absl::Status RunNees(const ExperimentSettings& settings);

}  // namespace rbplan::sim::experiments

#endif  // RBPLAN_SIM_EXPERIMENTS_FILTER_EXPERIMENTS_H_
