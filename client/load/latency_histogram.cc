#include "client/load/latency_histogram.h"

#include <algorithm>
#include <cmath>

namespace rbplan::load {
namespace {

// 2^8 sub-buckets per power of two: a bucket spans at most 1/256 of its lower
// bound, so its midpoint is within 1/512 of any value inside it. (2^7 made
// 20 ms plans fall into 131 µs buckets, coarse next to a 2 ms SLO margin;
// 2^8 costs at most ~60 KB per histogram.)
constexpr int kSubBucketBits = 8;
constexpr int64_t kSubBuckets = int64_t{1} << kSubBucketBits;

// Position of the highest set bit (v > 0).
int HighestBit(uint64_t v) { return 63 - __builtin_clzll(v); }

}  // namespace

int LatencyHistogram::BucketIndex(int64_t nanos) {
  if (nanos < kSubBuckets) return static_cast<int>(std::max<int64_t>(nanos, 0));
  const int shift = HighestBit(static_cast<uint64_t>(nanos)) - kSubBucketBits;
  const int64_t mantissa = nanos >> shift;  // in [256, 512)
  return static_cast<int>(kSubBuckets + shift * kSubBuckets + (mantissa - kSubBuckets));
}

LatencyHistogram::Bucket LatencyHistogram::BucketBounds(int index) {
  Bucket bucket;
  if (index < kSubBuckets) {
    bucket.lower = index;
    bucket.upper = index + 1;
    return bucket;
  }
  const int shift = static_cast<int>((index - kSubBuckets) / kSubBuckets);
  const int64_t mantissa = kSubBuckets + (index - kSubBuckets) % kSubBuckets;
  bucket.lower = mantissa << shift;
  bucket.upper = (mantissa + 1) << shift;
  return bucket;
}

void LatencyHistogram::Record(int64_t nanos) {
  nanos = std::max<int64_t>(nanos, 0);
  const size_t index = static_cast<size_t>(BucketIndex(nanos));
  if (index >= counts_.size()) counts_.resize(index + 1, 0);
  ++counts_[index];
  if (count_ == 0) {
    min_ = max_ = nanos;
  } else {
    min_ = std::min(min_, nanos);
    max_ = std::max(max_, nanos);
  }
  ++count_;
  sum_ += static_cast<long double>(nanos);
}

void LatencyHistogram::Merge(const LatencyHistogram& other) {
  if (other.count_ == 0) return;
  if (other.counts_.size() > counts_.size()) counts_.resize(other.counts_.size(), 0);
  for (size_t i = 0; i < other.counts_.size(); ++i) counts_[i] += other.counts_[i];
  if (count_ == 0) {
    min_ = other.min_;
    max_ = other.max_;
  } else {
    min_ = std::min(min_, other.min_);
    max_ = std::max(max_, other.max_);
  }
  count_ += other.count_;
  sum_ += other.sum_;
}

double LatencyHistogram::mean() const {
  return count_ == 0 ? 0.0 : static_cast<double>(sum_ / static_cast<long double>(count_));
}

int64_t LatencyHistogram::Percentile(double p) const {
  if (count_ == 0) return 0;
  if (!(p > 0.0)) return min_;  // also catches NaN
  if (p >= 100.0) return max_;
  // Nearest rank: the ceil(p/100 · n)-th smallest value (1-based).
  const int64_t rank = std::max<int64_t>(
      1, static_cast<int64_t>(std::ceil(p / 100.0 * static_cast<double>(count_))));
  int64_t seen = 0;
  for (size_t i = 0; i < counts_.size(); ++i) {
    seen += counts_[i];
    if (seen >= rank) {
      const Bucket bucket = BucketBounds(static_cast<int>(i));
      // The bucket's midpoint, but never outside what was actually recorded
      // (so a one-value bucket at the extremes answers exactly).
      const int64_t middle = bucket.lower + (bucket.upper - 1 - bucket.lower) / 2;
      return std::clamp(middle, min_, max_);
    }
  }
  return max_;
}

std::vector<LatencyHistogram::Bucket> LatencyHistogram::NonEmptyBuckets() const {
  std::vector<Bucket> buckets;
  for (size_t i = 0; i < counts_.size(); ++i) {
    if (counts_[i] == 0) continue;
    Bucket bucket = BucketBounds(static_cast<int>(i));
    bucket.count = counts_[i];
    buckets.push_back(bucket);
  }
  return buckets;
}

}  // namespace rbplan::load
