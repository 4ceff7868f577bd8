#ifndef RBPLAN_SIM_EXPERIMENTS_MAP_EXPERIMENTS_H_
#define RBPLAN_SIM_EXPERIMENTS_MAP_EXPERIMENTS_H_

// The experiments that test the paper's idea directly (issue 10, item 7), on
// the map family (world/maps/map_family.h), each planner with its defaults:
//
//   equal_time   RB-POMCPOW against POMCPOW at equal wall-clock budgets per
//                plan (1, 2, 5, 10, 20 ms) on every map: returns, and paired
//                differences over common world seeds with standard errors.
//   speedup_eq   reward against iterations (and its time per plan) of both on
//                the canonical map, and the speed-up at equal reward: the time
//                POMCPOW needs to match each RB-POMCPOW point.
//   root_q       root Q quality from the canonical start against ground-truth
//                action values (a forced first action, then a strong closed-
//                loop planner): bias, spread across plan seeds, correlation,
//                regret, for RB-POMCPOW at Smolyak q = 1..5 and GH 2..4 and for
//                POMCPOW, at 50 iterations.
//   presets      the paper's configuration (PlannerPreset("paper")) against
//                today's defaults and POMCPOW at 50 iterations, on every map.

#include "absl/status/status.h"
#include "sim/experiments/closed_loop.h"
#include "sim/experiments/experiment_common.h"

namespace rbplan::sim::experiments {

// Each planner at its defaults (PlannerOptions()): RB-POMCPOW with an
// RBPF-100, POMCPOW with an SIRPF-1000.
PlannerPoint DefaultRbPomcpowPoint();
PlannerPoint DefaultPomcpowPoint();

absl::Status RunEqualTimeOnMaps(const ExperimentSettings& settings);
absl::Status RunSpeedupAtEqualReward(const ExperimentSettings& settings);
absl::Status RunRootQuality(const ExperimentSettings& settings);
absl::Status RunPresetsOnMaps(const ExperimentSettings& settings);

}  // namespace rbplan::sim::experiments

#endif  // RBPLAN_SIM_EXPERIMENTS_MAP_EXPERIMENTS_H_
