#ifndef RBPLAN_CORE_MODELS_SEARCH_RESCUE_SEARCH_RESCUE_PLANNER_H_
#define RBPLAN_CORE_MODELS_SEARCH_RESCUE_SEARCH_RESCUE_PLANNER_H_

// The search-and-rescue planners (docs/SEARCH_AND_RESCUE.md, Planning): the
// POMCPOW control flow of core/planners/pomcpow_search.h and the shared
// tree driver (core/planners/tree_searches.h) over this model's steppers
// (search_rescue_steppers.h).
//
//   rb-pomcpow          RB-POMCPOW over the FastSLAM particles;
//   pomcpow-rb-sampled  POMCPOW over full states drawn from them (the
//                       follow-up paper's RB-MC-POMCPOW: one draw of the
//                       landmarks and victims per simulation);
//   pomcpow             POMCPOW over the joint SIR filter's states;
//   rb-pomcp            RB-POMCP (the paper's appendix) over the FastSLAM
//                       particles, the RB-POMCPOW step of
//                       search_rescue_steppers.h, its branches keyed by
//                       the observation grid (observation_key_resolution);
//   pomcp               POMCP over the joint SIR filter's states.
//
// Immutable after Create; the Plan methods are const and thread-safe.

#include <cstdint>
#include <memory>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/models/search_rescue/fastslam_filter.h"
#include "core/models/search_rescue/joint_sir_filter.h"
#include "core/models/search_rescue/search_rescue_model.h"
#include "core/planners/plan_result.h"
#include "core/planners/planner_budget.h"
#include "core/planners/planner_options.h"
#include "core/planners/quadrature_source.h"
#include "core/quadrature/rule_cache.h"

namespace rbplan {

class SearchRescuePlanner {
 public:
  // INVALID_ARGUMENT for options that do not validate or an algorithm this
  // model has no planner for.
  static absl::StatusOr<SearchRescuePlanner> Create(std::shared_ptr<const SearchRescueModel> model,
                                                    const PlannerOptions& options,
                                                    std::shared_ptr<QuadratureRuleCache> cache);
  static absl::Status CheckAlgorithm(PlannerAlgorithm algorithm);

  // From a FastSLAM belief: rb-pomcpow, pomcpow-rb-sampled or rb-pomcp.
  absl::StatusOr<PlanResult> PlanFromFastSlam(const FastSlamFilter& filter,
                                              const PlannerBudget& budget, uint64_t seed,
                                              int tree_depth) const;
  // From the joint SIR filter's belief: pomcpow or pomcp.
  absl::StatusOr<PlanResult> PlanFromJointSir(const JointSirFilter& filter,
                                              const PlannerBudget& budget, uint64_t seed,
                                              int tree_depth) const;

  const PlannerOptions& options() const { return options_; }

 private:
  SearchRescuePlanner(std::shared_ptr<const SearchRescueModel> model, const PlannerOptions& options,
                      QuadratureSource<2> simulate_rule)
      : model_(std::move(model)), options_(options), simulate_rule_(std::move(simulate_rule)) {}

  std::shared_ptr<const SearchRescueModel> model_;
  PlannerOptions options_;
  QuadratureSource<2> simulate_rule_;
};

}  // namespace rbplan

#endif  // RBPLAN_CORE_MODELS_SEARCH_RESCUE_SEARCH_RESCUE_PLANNER_H_
