#ifndef RBPLAN_SERVER_SCHEDULING_PLAN_BUDGET_H_
#define RBPLAN_SERVER_SCHEDULING_PLAN_BUDGET_H_

#include <optional>

#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace rbplan::server {

// The budget rule (docs/ARCHITECTURE.md, A Plan; docs/API.md): a plan searches for
//   min(requested, server maximum, deadline − margin − now),
// where an unset request takes the session's default budget. Computed when
// the plan starts, so that time spent queueing comes off the budget and the
// answer still arrives before the deadline. DEADLINE_EXCEEDED when nothing is
// left.
struct BudgetInputs {
  std::optional<absl::Duration> requested;
  absl::Duration session_default;
  absl::Duration server_max;
  absl::Time deadline = absl::InfiniteFuture();
  absl::Duration margin;
};

absl::StatusOr<absl::Duration> EffectiveBudget(const BudgetInputs& inputs, absl::Time now);

// The budget as it would be if the plan started at `start`, never below
// zero: what admission control charges for a plan.
absl::Duration BudgetIfStartedAt(const BudgetInputs& inputs, absl::Time start);

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_SCHEDULING_PLAN_BUDGET_H_
