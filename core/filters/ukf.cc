#include "core/filters/ukf.h"

#include "absl/strings/str_cat.h"

namespace rbplan {

absl::Status UkfOptions::Validate(int n) const {
  if (!(alpha > 0.0) || !std::isfinite(alpha)) {
    return absl::InvalidArgumentError("ukf.alpha: must be a finite number > 0");
  }
  if (!std::isfinite(beta)) return absl::InvalidArgumentError("ukf.beta: must be finite");
  if (!std::isfinite(kappa)) return absl::InvalidArgumentError("ukf.kappa: must be finite");
  const double lambda = alpha * alpha * (n + kappa) - n;
  if (!(n + lambda > 0.0)) {
    return absl::InvalidArgumentError(
        absl::StrCat("ukf: alpha²(n + kappa) must be > 0 for n = ", n,
                     " (the sigma-point spread sqrt(n + lambda) must be real)"));
  }
  if (!(min_eigenvalue > 0.0) || !std::isfinite(min_eigenvalue)) {
    return absl::InvalidArgumentError("ukf.min_eigenvalue: must be a finite number > 0");
  }
  return absl::OkStatus();
}

}  // namespace rbplan
