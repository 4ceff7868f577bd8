#ifndef RBPLAN_CLIENT_LOAD_LATENCY_HISTOGRAM_H_
#define RBPLAN_CLIENT_LOAD_LATENCY_HISTOGRAM_H_

// A log-bucketed latency histogram in the manner of HdrHistogram: every
// power-of-two range [2^k, 2^(k+1)) is split into 256 equal sub-buckets, so a
// bucket is never wider than 1/256 of its lower bound (65 µs at 20 ms).
// Percentiles are answered from the buckets (the bucket's midpoint, clamped
// to the exact minimum and maximum), which bounds their relative error by
// 1/512 < 0.2%; count, minimum, maximum and mean are exact. Values below
// 256 ns have a bucket each and are exact.
//
// Fixed memory per histogram whatever the number of samples, and cheap to
// merge, so each load thread keeps its own and they are added up at the end
// (no locks on the hot path).

#include <cstdint>
#include <vector>

namespace rbplan::load {

class LatencyHistogram {
 public:
  // Worst relative error of Percentile() against the exact nearest-rank
  // percentile of the recorded values (plus at most 1 ns of rounding).
  static constexpr double kMaxRelativeError = 1.0 / 512.0;

  struct Bucket {
    int64_t lower = 0;  // inclusive, in ns
    int64_t upper = 0;  // exclusive, in ns
    int64_t count = 0;
  };

  // Negative values (a clock that went backwards) are recorded as 0.
  void Record(int64_t nanos);
  void Merge(const LatencyHistogram& other);

  int64_t count() const { return count_; }
  // 0 when empty.
  int64_t min() const { return count_ == 0 ? 0 : min_; }
  int64_t max() const { return count_ == 0 ? 0 : max_; }
  double mean() const;

  // The nearest-rank percentile: the smallest recorded value v such that at
  // least p% of the values are <= v, approximated by its bucket as above.
  // p is clamped to [0, 100]; 0 gives min(), 100 gives max(), empty gives 0.
  int64_t Percentile(double p) const;

  // The non-empty buckets in increasing order.
  std::vector<Bucket> NonEmptyBuckets() const;

  // Index of the bucket holding `nanos` and that bucket's bounds (exposed for
  // tests of the layout).
  static int BucketIndex(int64_t nanos);
  static Bucket BucketBounds(int index);

 private:
  std::vector<int64_t> counts_;  // grown on demand up to the largest index seen
  int64_t count_ = 0;
  int64_t min_ = 0;
  int64_t max_ = 0;
  // Sum in long double: 1e9 samples of 1e10 ns still add up exactly enough.
  long double sum_ = 0;
};

}  // namespace rbplan::load

#endif  // RBPLAN_CLIENT_LOAD_LATENCY_HISTOGRAM_H_
