#ifndef RBPLAN_CORE_PLANNERS_SEARCH_TERMINATOR_H_
#define RBPLAN_CORE_PLANNERS_SEARCH_TERMINATOR_H_

// When one tree's search stops (docs/ARCHITECTURE.md, Planners): the iteration cap, the
// wall-clock deadline or cancellation, whichever comes first, checked between
// iterations. An iteration is not started when it is expected to overrun the
// deadline, so that the answer comes back inside the budget.
//
// Clock readings are part of the contract, because tests drive the deadline
// logic with a fake clock: the planner reads the clock once when a plan
// starts (`start_nanos`), once when it ends (for PlanResult::elapsed_nanos),
// and, when there is a deadline, each tree reads it once after every
// iteration; nowhere else. The expected duration of the next iteration is the mean
// of those done so far, (last reading − start) / iterations; so with a clock
// that advances by δ per reading and a budget B, exactly ⌊B / δ⌋ iterations
// run. Before the first iteration nothing is known and it always starts
// (unless cancelled): a plan with no iteration has no answer.

#include <atomic>
#include <cstdint>
#include <limits>

#include "core/planners/plan_result.h"
#include "core/planners/planner_budget.h"

namespace rbplan {
namespace planner_internal {

class SearchTerminator {
 public:
  // `time_budget_nanos` <= 0: no deadline. `cancelled` may be null.
  SearchTerminator(const PlannerClock* clock, int64_t start_nanos, int64_t time_budget_nanos,
                   int64_t max_iterations, const std::atomic<bool>* cancelled)
      : clock_(clock),
        start_nanos_(start_nanos),
        last_reading_nanos_(start_nanos),
        has_deadline_(time_budget_nanos > 0),
        deadline_nanos_(SaturatingAdd(start_nanos, time_budget_nanos)),
        max_iterations_(max_iterations),
        cancelled_(cancelled) {}

  // Whether the next iteration may start; when not, stop_reason() says why.
  bool ShouldStartIteration() {
    if (iterations_ >= max_iterations_) {
      stop_reason_ = PlanStopReason::kIterations;
      return false;
    }
    if (cancelled_ != nullptr && cancelled_->load(std::memory_order_relaxed)) {
      stop_reason_ = PlanStopReason::kCancelled;
      return false;
    }
    if (has_deadline_ && iterations_ > 0) {
      const int64_t mean_iteration_nanos = (last_reading_nanos_ - start_nanos_) / iterations_;
      if (SaturatingAdd(last_reading_nanos_, mean_iteration_nanos) > deadline_nanos_) {
        stop_reason_ = PlanStopReason::kDeadline;
        return false;
      }
    }
    return true;
  }

  // Records a finished iteration; reads the clock only when a deadline needs it.
  void IterationDone() {
    ++iterations_;
    if (has_deadline_) last_reading_nanos_ = clock_->NowNanos();
  }

  int64_t iterations() const { return iterations_; }
  PlanStopReason stop_reason() const { return stop_reason_; }

 private:
  static int64_t SaturatingAdd(int64_t a, int64_t b) {
    if (b > 0 && a > std::numeric_limits<int64_t>::max() - b) {
      return std::numeric_limits<int64_t>::max();
    }
    return a + b;
  }

  const PlannerClock* clock_;
  int64_t start_nanos_;
  int64_t last_reading_nanos_;
  bool has_deadline_;
  int64_t deadline_nanos_;
  int64_t max_iterations_;
  const std::atomic<bool>* cancelled_;
  int64_t iterations_ = 0;
  PlanStopReason stop_reason_ = PlanStopReason::kIterations;
};

}  // namespace planner_internal
}  // namespace rbplan

#endif  // RBPLAN_CORE_PLANNERS_SEARCH_TERMINATOR_H_
