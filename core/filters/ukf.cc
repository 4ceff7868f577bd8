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
  if (max_relinearizations < 0 || max_relinearizations > kMaxRelinearizations) {
    return absl::InvalidArgumentError(absl::StrCat("ukf.max_relinearizations: must be in [0, ",
                                                   kMaxRelinearizations, "], got ",
                                                   max_relinearizations));
  }
  if (!(relinearization_trigger >= 0.0) || !std::isfinite(relinearization_trigger)) {
    return absl::InvalidArgumentError(
        absl::StrCat("ukf.relinearization_trigger: must be a finite number >= 0, got ",
                     relinearization_trigger));
  }
  if (!(relinearization_tolerance > 0.0) || !std::isfinite(relinearization_tolerance)) {
    return absl::InvalidArgumentError(
        absl::StrCat("ukf.relinearization_tolerance: must be a finite number > 0, got ",
                     relinearization_tolerance));
  }
  return absl::OkStatus();
}

}  // namespace rbplan
