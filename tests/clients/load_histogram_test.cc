// rbplan-load's latency histogram against exact percentiles of the sorted
// samples, and its options parsing. No server needed.

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "client/load/latency_histogram.h"
#include "client/load/load_options.h"
#include "client/load/proc_status.h"
#include "client/load/report_internal.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace rbplan::load {
namespace {

// The nearest-rank percentile of `sorted`: the ceil(p/100 n)-th smallest.
int64_t ExactPercentile(const std::vector<int64_t>& sorted, double p) {
  if (p <= 0) return sorted.front();
  if (p >= 100) return sorted.back();
  const auto rank = static_cast<size_t>(std::ceil(p / 100.0 * static_cast<double>(sorted.size())));
  return sorted[std::max<size_t>(rank, 1) - 1];
}

void ExpectPercentilesMatch(std::vector<int64_t> values) {
  LatencyHistogram histogram;
  for (int64_t v : values) histogram.Record(v);
  std::sort(values.begin(), values.end());
  ASSERT_EQ(histogram.count(), static_cast<int64_t>(values.size()));
  EXPECT_EQ(histogram.min(), values.front());
  EXPECT_EQ(histogram.max(), values.back());
  long double sum = 0;
  for (int64_t v : values) sum += v;
  EXPECT_NEAR(histogram.mean(), static_cast<double>(sum / values.size()), 1e-6 * histogram.mean());
  for (double p : {0.0, 0.1, 1.0, 10.0, 25.0, 50.0, 75.0, 90.0, 95.0, 99.0, 99.9, 99.99, 100.0}) {
    const int64_t exact = ExactPercentile(values, p);
    const int64_t estimate = histogram.Percentile(p);
    // The documented bound: 1/512 of the value, plus 1 ns of rounding.
    EXPECT_LE(std::abs(estimate - exact),
              static_cast<int64_t>(LatencyHistogram::kMaxRelativeError * exact) + 1)
        << "p" << p << " exact " << exact << " estimate " << estimate;
    // Also well inside the 1% the reports promise.
    EXPECT_LE(std::abs(estimate - exact), 0.01 * exact + 1) << "p" << p;
  }
}

TEST(LatencyHistogramTest, EmptyAnswersZero) {
  LatencyHistogram histogram;
  EXPECT_EQ(histogram.count(), 0);
  EXPECT_EQ(histogram.min(), 0);
  EXPECT_EQ(histogram.max(), 0);
  EXPECT_EQ(histogram.mean(), 0.0);
  EXPECT_EQ(histogram.Percentile(50), 0);
  EXPECT_TRUE(histogram.NonEmptyBuckets().empty());
}

TEST(LatencyHistogramTest, SingleValueIsExact) {
  LatencyHistogram histogram;
  histogram.Record(20'123'457);
  for (double p : {0.0, 50.0, 99.0, 100.0}) EXPECT_EQ(histogram.Percentile(p), 20'123'457);
}

TEST(LatencyHistogramTest, SmallValuesAreExact) {
  std::vector<int64_t> values;
  for (int64_t v = 0; v < 256; ++v) values.push_back(v);
  LatencyHistogram histogram;
  for (int64_t v : values) histogram.Record(v);
  for (int p = 1; p <= 100; ++p) {
    EXPECT_EQ(histogram.Percentile(p), ExactPercentile(values, p)) << p;
  }
}

TEST(LatencyHistogramTest, NegativeIsRecordedAsZero) {
  LatencyHistogram histogram;
  histogram.Record(-5);
  EXPECT_EQ(histogram.min(), 0);
  EXPECT_EQ(histogram.count(), 1);
}

TEST(LatencyHistogramTest, BucketsTileTheLineAndStayNarrow) {
  // Consecutive buckets meet exactly, and each is at most 1/256 of its lower
  // bound wide (past the exact region).
  for (int index = 0; index < 256 * 40; ++index) {
    const LatencyHistogram::Bucket bucket = LatencyHistogram::BucketBounds(index);
    const LatencyHistogram::Bucket next = LatencyHistogram::BucketBounds(index + 1);
    ASSERT_EQ(bucket.upper, next.lower) << index;
    ASSERT_EQ(LatencyHistogram::BucketIndex(bucket.lower), index);
    ASSERT_EQ(LatencyHistogram::BucketIndex(bucket.upper - 1), index);
    if (bucket.lower >= 256) {
      ASSERT_LE((bucket.upper - bucket.lower) * 256, bucket.lower) << index;
    }
  }
}

TEST(LatencyHistogramTest, UniformMillisecondsMatchSortedPercentiles) {
  std::mt19937_64 rng(1);
  std::uniform_int_distribution<int64_t> latency(19'000'000, 23'000'000);
  std::vector<int64_t> values(10'000);
  for (int64_t& v : values) v = latency(rng);
  ExpectPercentilesMatch(values);
}

TEST(LatencyHistogramTest, HeavyTailMatchesSortedPercentiles) {
  // Log-normal over six decades: refusals in µs and slow plans in seconds.
  std::mt19937_64 rng(2);
  std::lognormal_distribution<double> latency(std::log(2e6), 2.0);
  std::vector<int64_t> values(50'000);
  for (int64_t& v : values) v = static_cast<int64_t>(latency(rng));
  ExpectPercentilesMatch(values);
}

TEST(LatencyHistogramTest, FewSamplesMatchSortedPercentiles) {
  for (int n : {1, 2, 3, 7, 99, 100, 101, 1000}) {
    std::mt19937_64 rng(static_cast<uint64_t>(n));
    std::exponential_distribution<double> latency(1.0 / 5e6);
    std::vector<int64_t> values(static_cast<size_t>(n));
    for (int64_t& v : values) v = static_cast<int64_t>(latency(rng)) + 1000;
    SCOPED_TRACE(n);
    ExpectPercentilesMatch(values);
  }
}

TEST(LatencyHistogramTest, BucketEdgesMatchSortedPercentiles) {
  // Values on and around bucket boundaries, where an off-by-one would show.
  std::vector<int64_t> values;
  for (int index = 256; index < 256 * 30; index += 37) {
    const LatencyHistogram::Bucket bucket = LatencyHistogram::BucketBounds(index);
    values.push_back(bucket.lower);
    values.push_back(bucket.upper - 1);
    values.push_back(bucket.upper);
  }
  ExpectPercentilesMatch(values);
}

TEST(LatencyHistogramTest, MergeEqualsRecordingEverythingInOne) {
  std::mt19937_64 rng(3);
  std::lognormal_distribution<double> latency(std::log(1e6), 1.0);
  LatencyHistogram all, a, b, empty;
  for (int i = 0; i < 5000; ++i) {
    const auto v = static_cast<int64_t>(latency(rng));
    all.Record(v);
    (i % 3 == 0 ? a : b).Record(v);
  }
  a.Merge(b);
  a.Merge(empty);
  EXPECT_EQ(a.count(), all.count());
  EXPECT_EQ(a.min(), all.min());
  EXPECT_EQ(a.max(), all.max());
  EXPECT_DOUBLE_EQ(a.mean(), all.mean());
  for (double p : {1.0, 50.0, 99.0, 99.9}) EXPECT_EQ(a.Percentile(p), all.Percentile(p));
  empty.Merge(all);
  EXPECT_EQ(empty.Percentile(50), all.Percentile(50));
}

TEST(LatencyHistogramTest, LinearBinsHoldEveryCall) {
  LatencyHistogram histogram;
  for (int i = 0; i < 1000; ++i) histogram.Record(20'000'000 + i * 1000);
  const auto bins = report_internal::LinearBins(histogram, 10);
  ASSERT_EQ(bins.size(), 10u);
  int64_t total = 0;
  for (const auto& bin : bins) total += bin.count;
  EXPECT_EQ(total, 1000);
  EXPECT_EQ(bins.back().upper_nanos, histogram.max());
  for (size_t i = 1; i < bins.size(); ++i) EXPECT_GT(bins[i].upper_nanos, bins[i - 1].upper_nanos);
  // Uniform values fill the bins evenly (to a bucket's width).
  for (const auto& bin : bins) EXPECT_NEAR(bin.count, 100, 10);
}

TEST(LoadOptionsTest, WarmupIsACountOrADuration) {
  EXPECT_TRUE(ParseWarmup("")->none());
  EXPECT_EQ(ParseWarmup("100")->calls, 100);
  EXPECT_EQ(ParseWarmup("2s")->duration, absl::Seconds(2));
  EXPECT_EQ(ParseWarmup("250ms")->duration, absl::Milliseconds(250));
  EXPECT_FALSE(ParseWarmup("-3").ok());
  EXPECT_FALSE(ParseWarmup("soon").ok());
  EXPECT_FALSE(ParseWarmup("inf").ok());
}

TEST(LoadOptionsTest, ModesAndFormats) {
  EXPECT_EQ(*ParseLoadMode("Plan"), LoadMode::kPlan);
  EXPECT_EQ(*ParseLoadMode("step"), LoadMode::kStep);
  EXPECT_EQ(*ParseLoadMode("run"), LoadMode::kRun);
  EXPECT_FALSE(ParseLoadMode("walk").ok());
  EXPECT_EQ(*ParseReportFormat("json"), ReportFormat::kJson);
  EXPECT_FALSE(ParseReportFormat("xml").ok());
}

TEST(LoadOptionsTest, ValidateNamesTheBadOption) {
  LoadOptions options;
  options.calls = 10;
  EXPECT_TRUE(options.Validate().ok());

  LoadOptions both = options;
  both.duration = absl::Seconds(1);
  EXPECT_THAT(both.Validate().message(), testing::HasSubstr("exactly one"));

  LoadOptions few_sessions = options;
  few_sessions.concurrency = 4;
  few_sessions.connections = 1;
  few_sessions.sessions = 2;
  EXPECT_THAT(few_sessions.Validate().message(), testing::HasSubstr("sessions"));

  LoadOptions budget = options;
  budget.budget = absl::ZeroDuration();
  EXPECT_THAT(budget.Validate().message(), testing::HasSubstr("budget"));

  LoadOptions slo = options;
  slo.max_p99_ms = -1;
  EXPECT_THAT(slo.Validate().message(), testing::HasSubstr("max_p99"));

  LoadOptions connections = options;
  connections.connections = 2;  // more than the one thread
  EXPECT_THAT(connections.Validate().message(), testing::HasSubstr("connections"));

  LoadOptions particles = options;
  particles.session.particles = 0;  // SessionSettings' own validation
  EXPECT_THAT(particles.Validate().message(), testing::HasSubstr("particles"));

  EXPECT_EQ(options.effective_sessions(), 1);
  EXPECT_EQ(options.call_deadline(), absl::Milliseconds(30));
}

TEST(ProcStatusTest, ParsesVmRss) {
  EXPECT_EQ(*ParseVmRssKib("Name:\tx\nVmPeak:\t  9 kB\nVmRSS:\t  123456 kB\nThreads: 3\n"), 123456);
  EXPECT_FALSE(ParseVmRssKib("Name:\tx\n").ok());
  // Our own process certainly has some resident memory.
  absl::StatusOr<int64_t> self = ReadVmRssKib(getpid());
  ASSERT_TRUE(self.ok()) << self.status();
  EXPECT_GT(*self, 0);
}

}  // namespace
}  // namespace rbplan::load
