#include "client/load/load_report.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "client/load/report_internal.h"

namespace rbplan::load {
namespace report_internal {

std::vector<HistogramBin> LinearBins(const LatencyHistogram& histogram, int bins) {
  std::vector<HistogramBin> out;
  if (histogram.count() == 0 || bins < 1) return out;
  const int64_t low = histogram.min();
  const int64_t high = histogram.max();
  if (high == low) {
    out.push_back({high, histogram.count()});
    return out;
  }
  const double width = static_cast<double>(high - low) / bins;
  out.resize(static_cast<size_t>(bins));
  for (int i = 0; i < bins; ++i) {
    out[static_cast<size_t>(i)].upper_nanos =
        i == bins - 1 ? high : low + static_cast<int64_t>(width * (i + 1));
  }
  // Values at or below `edge`: whole buckets below it, and the share of the
  // one it cuts. Buckets are clipped to [min, max], where values are known
  // to lie.
  const std::vector<LatencyHistogram::Bucket> buckets = histogram.NonEmptyBuckets();
  auto at_or_below = [&buckets, low, high](int64_t edge) {
    double total = 0.0;
    for (const LatencyHistogram::Bucket& bucket : buckets) {
      const double from = static_cast<double>(std::max(bucket.lower, low));
      const double to = static_cast<double>(std::min(bucket.upper, high + 1));
      const double cut = static_cast<double>(edge) + 1.0;  // [from, to) below edge + 1
      if (cut >= to) {
        total += static_cast<double>(bucket.count);
      } else if (cut > from) {
        total += static_cast<double>(bucket.count) * (cut - from) / (to - from);
      }
    }
    return total;
  };
  int64_t previous = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    const int64_t cumulative =
        i + 1 == out.size() ? histogram.count()
                            : static_cast<int64_t>(std::llround(at_or_below(out[i].upper_nanos)));
    out[i].count = std::max<int64_t>(0, cumulative - previous);
    previous = std::max(previous, cumulative);
  }
  return out;
}

double PerSecond(int64_t count, absl::Duration total) {
  const double seconds = absl::ToDoubleSeconds(total);
  return seconds > 0.0 ? static_cast<double>(count) / seconds : 0.0;
}

}  // namespace report_internal

SloVerdict CheckSlo(const LoadResult& result) {
  SloVerdict verdict;
  if (!result.options.max_p99_ms) return verdict;
  verdict.checked = true;
  verdict.limit_ms = *result.options.max_p99_ms;
  const LatencyHistogram& accepted = result.measured.operation(kCallOp).ok;
  if (accepted.count() == 0) {
    verdict.met = false;
    return verdict;
  }
  verdict.p99_ms = report_internal::Ms(accepted.Percentile(99));
  verdict.met = *verdict.p99_ms <= verdict.limit_ms;
  return verdict;
}

std::string FormatAsciiHistogram(const LatencyHistogram& histogram, int bins, int width) {
  const std::vector<report_internal::HistogramBin> coarse =
      report_internal::LinearBins(histogram, bins);
  int64_t fullest = 0;
  for (const auto& bin : coarse) fullest = std::max(fullest, bin.count);
  std::string out;
  for (const auto& bin : coarse) {
    const int bar =
        fullest == 0 ? 0 : static_cast<int>((bin.count * width + fullest - 1) / fullest);
    absl::StrAppendFormat(&out, "  %10.3f [%d]%*s|%s\n", report_internal::Ms(bin.upper_nanos),
                          bin.count,
                          std::max(1, 10 - static_cast<int>(absl::StrCat(bin.count).size())), "",
                          std::string(static_cast<size_t>(bar), '#'));
  }
  return out;
}

}  // namespace rbplan::load
