#ifndef RBPLAN_SIM_EXPERIMENTS_PLANNER_SPEC_H_
#define RBPLAN_SIM_EXPERIMENTS_PLANNER_SPEC_H_

// A planner configuration written as text, for the tuning sweep and the
// experiments' command lines:
//
//   LABEL:key=value;key=value;...   (";", not ",": ","  separates configurations in a list flag)
//
// Keys (every one optional; unset ones keep the preset's value):
//   preset       default | paper (PlannerPreset), applied first
//   algo         rb-pomcpow | pomcpow | pomcpow-rb-sampled | rb-pomcp | pomcp
//   filter       rbpf | sirpf (default: rbpf for algorithms that need it,
//                sirpf otherwise); particles (default 100 RBPF, 1000 SIRPF)
//   sim, rollout_rule    quadrature specs ("gh:3", "smolyak:3", "mean", "mc:4", "cubature", "auto:3")
//   policy       random | heuristic | guided
//   leaf         rollout | zero | heuristic
//   survival     0 | 1 (condition_on_survival)
//   c, ka, aa, ko, ao    exploration constant and widening parameters
//   depth, rollout_depth, iterations (max_iterations), threads
//
// e.g. "rb:algo=rb-pomcpow;sim=gh:3;leaf=zero;c=30".

#include <string>

#include "absl/status/statusor.h"
#include "sim/experiments/closed_loop.h"

namespace rbplan::sim::experiments {

// INVALID_ARGUMENT naming the key for an unknown key or a bad value. The
// point's budget is left empty (the caller sets iterations or time).
absl::StatusOr<PlannerPoint> ParsePlannerPoint(const std::string& spec);

}  // namespace rbplan::sim::experiments

#endif  // RBPLAN_SIM_EXPERIMENTS_PLANNER_SPEC_H_
