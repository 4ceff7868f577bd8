#ifndef RBPLAN_CORE_FILTERS_RESAMPLING_H_
#define RBPLAN_CORE_FILTERS_RESAMPLING_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "core/math/rng.h"

namespace rbplan {

enum class ResamplingScheme { kSystematic, kStratified, kMultinomial, kResidual };

// "systematic", "stratified", "multinomial", "residual".
std::string ResamplingSchemeName(ResamplingScheme scheme);
absl::StatusOr<ResamplingScheme> ParseResamplingScheme(const std::string& name);

// Draws `count` ancestor indices from normalized `weights` (non-negative,
// summing to one within rounding) with the given scheme. `ancestors` is
// resized to `count`; indices come out in non-decreasing order for the
// systematic and stratified schemes. Uses `rng` only; deterministic for a seed.
void Resample(ResamplingScheme scheme, absl::Span<const double> weights, int count, Rng& rng,
              std::vector<int>* ancestors);

// The buffers a resampling needs (cumulative sums; for the residual scheme
// counts, residuals and their draws), kept by a filter between steps.
struct ResamplingScratch {
  std::vector<double> sums;
  std::vector<double> residual;
  std::vector<double> residual_sums;
  std::vector<double> partial;
  std::vector<int> copies;
  std::vector<int> drawn;
};

// The same, with `scratch`'s buffers instead of new ones: once they have
// grown to the particle count, a resampling allocates nothing.
void Resample(ResamplingScheme scheme, absl::Span<const double> weights, int count, Rng& rng,
              std::vector<int>* ancestors, ResamplingScratch* scratch);

}  // namespace rbplan

#endif  // RBPLAN_CORE_FILTERS_RESAMPLING_H_
