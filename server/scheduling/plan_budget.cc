#include "server/scheduling/plan_budget.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace rbplan::server {

absl::Duration BudgetIfStartedAt(const BudgetInputs& inputs, absl::Time start) {
  absl::Duration budget =
      std::min(inputs.requested.value_or(inputs.session_default), inputs.server_max);
  if (inputs.deadline != absl::InfiniteFuture()) {
    budget = std::min(budget, inputs.deadline - inputs.margin - start);
  }
  return std::max(budget, absl::ZeroDuration());
}

absl::StatusOr<absl::Duration> EffectiveBudget(const BudgetInputs& inputs, absl::Time now) {
  const absl::Duration budget = BudgetIfStartedAt(inputs, now);
  if (budget <= absl::ZeroDuration()) {
    return absl::DeadlineExceededError(absl::StrCat(
        "no time left to plan: the deadline is ", absl::FormatDuration(inputs.deadline - now),
        " away and the server keeps a margin of ", absl::FormatDuration(inputs.margin),
        " (--deadline-margin)"));
  }
  return budget;
}

}  // namespace rbplan::server
