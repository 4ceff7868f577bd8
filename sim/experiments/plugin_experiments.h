#ifndef RBPLAN_SIM_EXPERIMENTS_PLUGIN_EXPERIMENTS_H_
#define RBPLAN_SIM_EXPERIMENTS_PLUGIN_EXPERIMENTS_H_

// Experiments on a model plug-in (issue 27; docs/MODELS.md, docs/RESULTS.md
// "Light-dark: a plug-in model against its dimension").

#include "absl/status/status.h"
#include "sim/experiments/experiment_common.h"

namespace rbplan::sim::experiments {

// light_dark_sweep: the light-dark example plug-in (loaded from
// settings.model_plugin_dir) at d = 2..12 (quick: 2 and 6), its goal
// radius √d and its other parameters the example's defaults, RB-POMCPOW over
// an RBPF (with the default tensor Gauss-Hermite rules, and with Smolyak
// sparse grids) against POMCPOW over a SIR filter at equal planning time,
// common world seeds. Writes light_dark_sweep.csv (one row per d and
// planner) and light_dark_sweep_paired.csv (per d, each RB-POMCPOW arm minus
// POMCPOW, with its standard error over the paired episodes).
absl::Status RunLightDarkSweep(const ExperimentSettings& settings);

}  // namespace rbplan::sim::experiments

#endif  // RBPLAN_SIM_EXPERIMENTS_PLUGIN_EXPERIMENTS_H_
