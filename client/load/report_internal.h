#ifndef RBPLAN_CLIENT_LOAD_REPORT_INTERNAL_H_
#define RBPLAN_CLIENT_LOAD_REPORT_INTERNAL_H_

// What the text and JSON reports compute alike, so that both always show the
// same numbers.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "client/load/latency_histogram.h"
#include "client/load/load_driver.h"

namespace rbplan::load::report_internal {

inline double Ms(int64_t nanos) { return static_cast<double>(nanos) * 1e-6; }
inline double Ms(absl::Duration duration) { return absl::ToDoubleMilliseconds(duration); }

// The percentiles every report lists, with their JSON key and text label.
struct PercentileSpec {
  double percentile;
  const char* key;
  const char* label;
};
inline const std::vector<PercentileSpec>& ReportedPercentiles() {
  static const auto* const kSpecs = new std::vector<PercentileSpec>{
      {10, "p10", "10"}, {25, "p25", "25"}, {50, "p50", "50"}, {75, "p75", "75"},
      {90, "p90", "90"}, {95, "p95", "95"}, {99, "p99", "99"}, {99.9, "p99_9", "99.9"}};
  return *kSpecs;
}

struct HistogramBin {
  int64_t upper_nanos = 0;
  int64_t count = 0;
};
// Equal-width bins from min to max (a single bin when they are equal). A
// fine bucket that straddles bins is shared between them in proportion to
// its overlap (its values taken as spread evenly), and the counts are
// rounded on the cumulative sum, so the bins add up exactly to the count.
std::vector<HistogramBin> LinearBins(const LatencyHistogram& histogram, int bins);

// Calls per second over the run's total time (0 when it took no time).
double PerSecond(int64_t count, absl::Duration total);

// How the percentiles are computed, for the reader of the report.
inline constexpr char kPercentileMethod[] =
    "nearest-rank percentiles from a log-bucketed histogram (256 sub-buckets per power of two): "
    "relative error <= 0.2%; count, fastest, slowest and average are exact";

}  // namespace rbplan::load::report_internal

#endif  // RBPLAN_CLIENT_LOAD_REPORT_INTERNAL_H_
