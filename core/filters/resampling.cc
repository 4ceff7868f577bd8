#include "core/filters/resampling.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/types/span.h"
#include "core/math/rng.h"

// Every scheme below works the same way: it produces a non-decreasing
// sequence of `count` positions in [0, total), where total = Σ w_i, and maps
// each position to the particle whose cumulative-weight interval
// [C_{i-1}, C_i) contains it, walking the cumulative sum once (O(N + count)).
// The schemes differ only in how the positions are generated.
//
// Two deliberate robustness choices, beyond the header's contract:
//  * Positions are scaled by the computed total rather than by 1, so weights
//    that sum to 1 only "within rounding" are treated exactly as proportional
//    weights and no position can fall beyond the last cumulative sum because
//    the sum came out at 0.9999999999999999.
//  * Negative and non-finite weights are treated as zero. If nothing positive
//    is left, there is no distribution to sample, and the ancestors are made
//    a uniform systematic draw over all particles (the least surprising
//    choice for a caller that will reweight anyway); filters are expected to
//    detect the degenerate case before calling (docs/ARCHITECTURE.md, Filters).
//
// All schemes return the ancestors in non-decreasing order (the header only
// promises it for systematic and stratified; for multinomial and residual it
// is a by-product of generating sorted positions / expanding counts, and the
// order of i.i.d. draws carries no information).

namespace rbplan {
namespace {

// Cumulative sums of the sanitized weights and the index of the last particle
// with positive weight (-1 if none). The walk never goes past that index, so
// a position that rounding pushed to >= total lands on a particle that can
// legitimately be chosen, never on a trailing zero-weight one nor past the end.
// The sums live in a scratch vector of the caller's (ResamplingScratch), so
// that a filter resampling every step allocates nothing once warmed up.
struct Cumulative {
  std::vector<double>* sums = nullptr;
  int last_positive = -1;
  double total = 0.0;
};

Cumulative BuildCumulative(absl::Span<const double> weights, std::vector<double>* storage) {
  Cumulative cumulative;
  cumulative.sums = storage;
  storage->resize(weights.size());
  double running = 0.0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    const double w = weights[i];
    // `w > 0.0` is false for NaN as well as for negatives and zeros.
    if (w > 0.0 && std::isfinite(w)) {
      running += w;
      cumulative.last_positive = static_cast<int>(i);
    }
    (*storage)[i] = running;
  }
  cumulative.total = running;
  return cumulative;
}

// Maps non-decreasing positions (each in [0, total], the upper end reached
// only through rounding) to ancestor indices. A particle i is selected only
// when C_{i-1} <= position < C_i, which is impossible for a zero-weight
// particle (C_{i-1} == C_i), except via the clamp at `last_positive`, which
// has positive weight by construction.
class Walker {
 public:
  explicit Walker(const Cumulative& cumulative) : cumulative_(cumulative) {}

  int Next(double position) {
    const std::vector<double>& sums = *cumulative_.sums;
    while (index_ < cumulative_.last_positive && sums[index_] <= position) ++index_;
    return index_;
  }

 private:
  const Cumulative& cumulative_;
  int index_ = 0;
};

void SystematicPositions(const Cumulative& cumulative, int count, Rng& rng,
                         std::vector<int>* ancestors) {
  // One uniform shared by all strata: (k + u) · total / count.
  const double step = cumulative.total / count;
  const double u = rng.Uniform();
  Walker walker(cumulative);
  for (int k = 0; k < count; ++k) {
    (*ancestors)[k] = walker.Next((static_cast<double>(k) + u) * step);
  }
}

void StratifiedPositions(const Cumulative& cumulative, int count, Rng& rng,
                         std::vector<int>* ancestors) {
  // An independent uniform in each stratum [k, k + 1) · total / count. The
  // positions stay non-decreasing under rounding because k + u_k <= k + 1.
  const double step = cumulative.total / count;
  Walker walker(cumulative);
  for (int k = 0; k < count; ++k) {
    (*ancestors)[k] = walker.Next((static_cast<double>(k) + rng.Uniform()) * step);
  }
}

// Multinomial sampling in O(N + count) by generating the order statistics of
// `count` i.i.d. uniforms directly: with E_0, ..., E_count i.i.d. Exp(1) and
// S = Σ E_j, the partial sums (E_0 + ... + E_k) / S, k = 0..count-1, are
// distributed as the sorted uniforms (the exponential-spacings
// representation of uniform order statistics). No sort and no binary search
// is needed; the price is one logarithm per draw. UniformOpen() keeps the
// logarithm finite.
void MultinomialPositions(const Cumulative& cumulative, int count, Rng& rng,
                          std::vector<double>* partial_storage, std::vector<int>* ancestors) {
  std::vector<double>& partial = *partial_storage;
  partial.resize(static_cast<std::size_t>(count));
  double running = 0.0;
  for (int k = 0; k < count; ++k) {
    running += -std::log(rng.UniformOpen());
    partial[k] = running;
  }
  // The (count + 1)-th spacing only enters the normalizer: it is what makes
  // the largest position strictly below the total.
  const double normalizer = running - std::log(rng.UniformOpen());
  const double scale = cumulative.total / normalizer;
  Walker walker(cumulative);
  for (int k = 0; k < count; ++k) (*ancestors)[k] = walker.Next(partial[k] * scale);
}

// Residual resampling: particle i first gets floor(count · w_i) copies
// deterministically, and the remaining R = count - Σ floor(count · w_i)
// ancestors are drawn multinomially from the residual weights
// count · w_i - floor(count · w_i) (which sum to R). The expected count is
// count · w_i, with a lower variance than plain multinomial.
void ResidualResample(const Cumulative& cumulative, absl::Span<const double> weights, int count,
                      Rng& rng, ResamplingScratch* scratch, std::vector<int>* ancestors) {
  const std::size_t n = weights.size();
  std::vector<int>& copies = scratch->copies;
  copies.assign(n, 0);
  std::vector<double>& residual = scratch->residual;
  residual.assign(n, 0.0);
  const double scale = static_cast<double>(count) / cumulative.total;
  int assigned = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = weights[i];
    if (!(w > 0.0 && std::isfinite(w))) continue;
    const double expected = w * scale;
    const double whole = std::floor(expected);
    // Rounding could make the floors add up to more than `count` (e.g.
    // expected values of 1.0000000000000002); never hand out more copies
    // than there are ancestors.
    const int deterministic = std::min(static_cast<int>(whole), count - assigned);
    copies[i] = deterministic;
    assigned += deterministic;
    residual[i] = std::max(0.0, expected - whole);
  }
  const int remaining = count - assigned;
  if (remaining > 0) {
    Cumulative residual_cumulative = BuildCumulative(residual, &scratch->residual_sums);
    // Rounding could leave residuals of zero while floors fell short; the
    // original weights are then the correct residual distribution's support.
    const Cumulative& source =
        residual_cumulative.last_positive >= 0 ? residual_cumulative : cumulative;
    std::vector<int>& drawn = scratch->drawn;
    drawn.resize(static_cast<std::size_t>(remaining));
    MultinomialPositions(source, remaining, rng, &scratch->partial, &drawn);
    for (int index : drawn) ++copies[index];
  }
  // Expand the counts in index order, so the output is sorted.
  int k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (int c = 0; c < copies[i]; ++c) (*ancestors)[k++] = static_cast<int>(i);
  }
}

}  // namespace

std::string ResamplingSchemeName(ResamplingScheme scheme) {
  switch (scheme) {
    case ResamplingScheme::kSystematic:
      return "systematic";
    case ResamplingScheme::kStratified:
      return "stratified";
    case ResamplingScheme::kMultinomial:
      return "multinomial";
    case ResamplingScheme::kResidual:
      return "residual";
  }
  // Only reachable through a cast of an out-of-range integer.
  return "unknown";
}

absl::StatusOr<ResamplingScheme> ParseResamplingScheme(const std::string& name) {
  // Exact, lower-case names: these come from configuration and are echoed
  // back by ResamplingSchemeName, so one spelling keeps the round trip exact.
  for (ResamplingScheme scheme :
       {ResamplingScheme::kSystematic, ResamplingScheme::kStratified,
        ResamplingScheme::kMultinomial, ResamplingScheme::kResidual}) {
    if (name == ResamplingSchemeName(scheme)) return scheme;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("unknown resampling scheme \"", name,
                   "\"; expected one of: systematic, stratified, multinomial, residual"));
}

void Resample(ResamplingScheme scheme, absl::Span<const double> weights, int count, Rng& rng,
              std::vector<int>* ancestors) {
  ResamplingScratch scratch;
  Resample(scheme, weights, count, rng, ancestors, &scratch);
}

void Resample(ResamplingScheme scheme, absl::Span<const double> weights, int count, Rng& rng,
              std::vector<int>* ancestors, ResamplingScratch* scratch) {
  if (count <= 0 || weights.empty()) {
    // No ancestors requested, or no particle to name: there is no valid index
    // to return, so the result is empty rather than filled with garbage.
    ancestors->clear();
    return;
  }
  ancestors->resize(static_cast<std::size_t>(count));

  Cumulative cumulative = BuildCumulative(weights, &scratch->sums);
  if (cumulative.last_positive < 0) {
    // Degenerate input (all weights zero, negative or non-finite): fall back
    // to equal weights, see the comment at the top of the file.
    scratch->residual.assign(weights.size(), 1.0);
    cumulative = BuildCumulative(scratch->residual, &scratch->sums);
    SystematicPositions(cumulative, count, rng, ancestors);
    return;
  }

  switch (scheme) {
    case ResamplingScheme::kSystematic:
      SystematicPositions(cumulative, count, rng, ancestors);
      return;
    case ResamplingScheme::kStratified:
      StratifiedPositions(cumulative, count, rng, ancestors);
      return;
    case ResamplingScheme::kMultinomial:
      MultinomialPositions(cumulative, count, rng, &scratch->partial, ancestors);
      return;
    case ResamplingScheme::kResidual:
      ResidualResample(cumulative, weights, count, rng, scratch, ancestors);
      return;
  }
  // Out-of-range enum value: use the default scheme rather than leave the
  // output unset.
  SystematicPositions(cumulative, count, rng, ancestors);
}

}  // namespace rbplan
