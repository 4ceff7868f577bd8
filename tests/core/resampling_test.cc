#include "core/filters/resampling.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <ostream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/math/rng.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace rbplan {

// Readable test names in failure messages (found by argument-dependent
// lookup, so it lives in the enum's namespace).
static void PrintTo(ResamplingScheme scheme, std::ostream* os) {
  *os << ResamplingSchemeName(scheme);
}

namespace {

using ::testing::HasSubstr;

const ResamplingScheme kAllSchemes[] = {ResamplingScheme::kSystematic,
                                        ResamplingScheme::kStratified,
                                        ResamplingScheme::kMultinomial,
                                        ResamplingScheme::kResidual};

// Weights chosen so that count · w_i is never an integer (except for the zero
// weight), for both counts used below: that makes every offspring count
// genuinely random and the floor/ceil bounds non-trivial.
const std::vector<double> kWeights = {0.31, 0.0, 0.04, 0.16, 0.13, 0.19, 0.11, 0.06};

std::vector<int> OffspringCounts(const std::vector<int>& ancestors, int n) {
  std::vector<int> counts(n, 0);
  for (int a : ancestors) ++counts[a];
  return counts;
}

// The offspring count of particle i under every scheme here is a constant
// plus a sum of independent Bernoulli variables; this is the reference model
// the statistics are checked against, computed from theory, not from the
// implementation.
struct BernoulliSum {
  double offset = 0.0;
  std::vector<double> probabilities;

  double Mean() const {
    return offset + std::accumulate(probabilities.begin(), probabilities.end(), 0.0);
  }
  double Variance() const {
    double v = 0.0;
    for (double p : probabilities) v += p * (1.0 - p);
    return v;
  }
  // Fourth central moment via cumulants: κ4 of a Bernoulli(p) is
  // p(1-p)(1-6p(1-p)), cumulants add, and μ4 = κ4 + 3κ2².
  double FourthCentralMoment() const {
    double k4 = 0.0;
    for (double p : probabilities) {
      const double v = p * (1.0 - p);
      k4 += v * (1.0 - 6.0 * v);
    }
    const double k2 = Variance();
    return k4 + 3.0 * k2 * k2;
  }
};

// Theoretical offspring-count distribution of particle i when drawing `count`
// ancestors from normalized weights `w` with `scheme`.
BernoulliSum TheoreticalCount(ResamplingScheme scheme, const std::vector<double>& w, int count,
                              int i) {
  BernoulliSum model;
  const double expected = count * w[i];
  switch (scheme) {
    case ResamplingScheme::kMultinomial:
      // Binomial(count, w_i).
      model.probabilities.assign(count, w[i]);
      break;
    case ResamplingScheme::kSystematic: {
      // floor(count w_i) + Bernoulli(frac(count w_i)): a single shared
      // uniform offset hits an interval of length L either floor(L) or
      // ceil(L) times, and the mean must be L.
      const double whole = std::floor(expected);
      model.offset = whole;
      model.probabilities = {expected - whole};
      break;
    }
    case ResamplingScheme::kStratified: {
      // One independent uniform per stratum [k, k+1) (in units of 1/count of
      // the total mass); it lands in particle i's interval [B_{i-1}, B_i)
      // with probability equal to the overlap length.
      double lower = 0.0;
      for (int j = 0; j < i; ++j) lower += count * w[j];
      const double upper = lower + expected;
      for (int k = 0; k < count; ++k) {
        const double overlap = std::max(0.0, std::min(upper, k + 1.0) - std::max(lower, 1.0 * k));
        if (overlap > 0.0) model.probabilities.push_back(overlap);
      }
      break;
    }
    case ResamplingScheme::kResidual: {
      // floor(count w_i) + Binomial(R, r_i / R), R = Σ_j r_j.
      double remaining = 0.0;
      for (double wj : w) remaining += count * wj - std::floor(count * wj);
      const int r_total = static_cast<int>(std::lround(remaining));
      const double whole = std::floor(expected);
      model.offset = whole;
      if (r_total > 0) model.probabilities.assign(r_total, (expected - whole) / r_total);
      break;
    }
  }
  return model;
}

class ResampleSchemeTest : public ::testing::TestWithParam<ResamplingScheme> {};

TEST_P(ResampleSchemeTest, ReturnsRequestedCountOfValidIndices) {
  Rng rng(7);
  std::vector<int> ancestors;
  for (int count : {1, 2, 8, 13, 1000}) {
    Resample(GetParam(), kWeights, count, rng, &ancestors);
    ASSERT_EQ(ancestors.size(), static_cast<size_t>(count));
    for (int a : ancestors) {
      EXPECT_GE(a, 0);
      EXPECT_LT(a, static_cast<int>(kWeights.size()));
    }
  }
}

TEST_P(ResampleSchemeTest, OffspringCountsMatchTheoreticalMeanAndVariance) {
  // For each particle, the sample mean of its offspring count over M seeds
  // must be within 5 standard errors (σ/√M, σ from the reference model) of
  // count · w_i, and the sample variance within 5 standard errors
  // (√((μ4 - σ⁴)/M)) of the model's variance. Both are approximately normal
  // at M = 20000; the chance of a false failure over all checks is < 1e-4.
  // The variance check is what tells the schemes apart (they share the mean).
  constexpr int kTrials = 20000;
  const int n = static_cast<int>(kWeights.size());
  for (int count : {8, 13}) {
    std::vector<double> sum(n, 0.0), sum_squares(n, 0.0);
    std::vector<int> ancestors;
    for (int trial = 0; trial < kTrials; ++trial) {
      Rng rng(static_cast<uint64_t>(trial) * 7919u + 11u);
      Resample(GetParam(), kWeights, count, rng, &ancestors);
      const std::vector<int> counts = OffspringCounts(ancestors, n);
      for (int i = 0; i < n; ++i) {
        sum[i] += counts[i];
        sum_squares[i] += static_cast<double>(counts[i]) * counts[i];
      }
    }
    for (int i = 0; i < n; ++i) {
      const BernoulliSum model = TheoreticalCount(GetParam(), kWeights, count, i);
      ASSERT_NEAR(model.Mean(), count * kWeights[i], 1e-12);  // reference sanity
      const double mean = sum[i] / kTrials;
      const double variance = sum_squares[i] / kTrials - mean * mean;
      const double sigma2 = model.Variance();
      const double mean_tolerance = 5.0 * std::sqrt(sigma2 / kTrials) + 1e-12;
      EXPECT_NEAR(mean, count * kWeights[i], mean_tolerance)
          << "scheme " << ResamplingSchemeName(GetParam()) << " count " << count << " particle "
          << i;
      const double variance_tolerance =
          5.0 * std::sqrt((model.FourthCentralMoment() - sigma2 * sigma2) / kTrials) + 1e-12;
      EXPECT_NEAR(variance, sigma2, variance_tolerance)
          << "scheme " << ResamplingSchemeName(GetParam()) << " count " << count << " particle "
          << i;
    }
  }
}

TEST_P(ResampleSchemeTest, ZeroWeightParticlesAreNeverChosen) {
  // Zeros at the start, in the middle and at the end (the end is where a
  // cumulative sum that rounds short would otherwise send the last positions).
  const std::vector<double> weights = {0.0, 0.1, 0.1, 0.0, 0.1, 0.1, 0.1,
                                       0.1, 0.1, 0.1, 0.1, 0.1, 0.0, 0.0};
  std::vector<int> ancestors;
  for (uint64_t seed = 0; seed < 2000; ++seed) {
    Rng rng(seed);
    Resample(GetParam(), weights, 1 + static_cast<int>(seed % 50), rng, &ancestors);
    for (int a : ancestors) {
      ASSERT_GT(weights[a], 0.0) << "seed " << seed << " chose zero-weight particle " << a;
    }
  }
  // Many ancestors push (k + u) / count as close to 1 as it gets.
  Rng rng(99);
  Resample(GetParam(), weights, 1000003, rng, &ancestors);
  for (int a : ancestors) ASSERT_GT(weights[a], 0.0);
}

TEST_P(ResampleSchemeTest, NeverIndexesPastTheEndWhenWeightsSumAboveOrBelowOne) {
  // Σ 0.1 (ten times) is 0.9999999999999999 in floating point; 0.1 + 0.2 +
  // 0.7000000000000001 sums to 1.0000000000000002.
  const std::vector<std::vector<double>> cases = {
      std::vector<double>(10, 0.1), {0.1, 0.2, 0.7000000000000001}, {1.0 - 1e-12, 0.0}};
  std::vector<int> ancestors;
  for (const auto& weights : cases) {
    for (uint64_t seed = 0; seed < 500; ++seed) {
      Rng rng(seed);
      Resample(GetParam(), weights, 1 + static_cast<int>(seed % 97), rng, &ancestors);
      for (int a : ancestors) {
        ASSERT_GE(a, 0);
        ASSERT_LT(a, static_cast<int>(weights.size()));
        ASSERT_GT(weights[a], 0.0);
      }
    }
  }
}

TEST_P(ResampleSchemeTest, UnnormalizedWeightsAreTreatedAsProportional) {
  // Σ w = 0.9 with a trailing zero: a scheme that placed its positions on
  // [0, 1) instead of [0, Σ w) would send about 10% of them past the last
  // positive weight. The documented behaviour is sampling ∝ w: the mean count
  // of particle i is count · w_i / Σ w, checked within 5 standard errors of a
  // multinomial draw (the largest variance of the four schemes here).
  const std::vector<double> weights = {0.3, 0.0, 0.6, 0.0};
  constexpr int kCount = 10;
  constexpr int kTrials = 4000;
  std::vector<double> sum(weights.size(), 0.0);
  std::vector<int> ancestors;
  for (int trial = 0; trial < kTrials; ++trial) {
    Rng rng(static_cast<uint64_t>(trial) + 1000u);
    Resample(GetParam(), weights, kCount, rng, &ancestors);
    ASSERT_EQ(ancestors.size(), static_cast<size_t>(kCount));
    for (int a : ancestors) {
      ASSERT_GE(a, 0);
      ASSERT_LT(a, static_cast<int>(weights.size()));
      ASSERT_GT(weights[a], 0.0) << "trial " << trial;
      sum[a] += 1.0;
    }
  }
  for (size_t i = 0; i < weights.size(); ++i) {
    const double p = weights[i] / 0.9;
    const double tolerance = 5.0 * std::sqrt(kCount * p * (1.0 - p) / kTrials) + 1e-12;
    EXPECT_NEAR(sum[i] / kTrials, kCount * p, tolerance) << "particle " << i;
  }
}

TEST_P(ResampleSchemeTest, DegenerateWeightsGiveAllCopiesOfTheSurvivor) {
  std::vector<double> weights(20, 0.0);
  weights[13] = 1.0;
  std::vector<int> ancestors;
  for (uint64_t seed = 0; seed < 100; ++seed) {
    Rng rng(seed);
    Resample(GetParam(), weights, 20, rng, &ancestors);
    ASSERT_EQ(ancestors.size(), 20u);
    for (int a : ancestors) ASSERT_EQ(a, 13);
  }
}

TEST_P(ResampleSchemeTest, DeterministicForASeed) {
  std::vector<int> first, second, other;
  Rng rng_a(12345), rng_b(12345), rng_c(54321);
  Resample(GetParam(), kWeights, 203, rng_a, &first);
  Resample(GetParam(), kWeights, 203, rng_b, &second);
  Resample(GetParam(), kWeights, 203, rng_c, &other);
  EXPECT_EQ(first, second);
  // 203 · w_i is never an integer, so every scheme is random here and two
  // seeds give different ancestors (200 · w_i would make systematic exact).
  EXPECT_NE(first, other);
  // The generator was advanced identically, too.
  EXPECT_EQ(rng_a.NextU64(), rng_b.NextU64());
}

TEST_P(ResampleSchemeTest, EmptyRequestOrNoParticlesGivesNoAncestors) {
  Rng rng(1);
  std::vector<int> ancestors = {1, 2, 3};
  Resample(GetParam(), kWeights, 0, rng, &ancestors);
  EXPECT_TRUE(ancestors.empty());
  ancestors = {1, 2, 3};
  Resample(GetParam(), std::vector<double>{}, 5, rng, &ancestors);
  EXPECT_TRUE(ancestors.empty());
}

TEST_P(ResampleSchemeTest, AllZeroWeightsFallBackToValidIndices) {
  // Documented rule: no mass at all means equal weights; it must not crash
  // or return out-of-range indices.
  const std::vector<double> weights(5, 0.0);
  Rng rng(3);
  std::vector<int> ancestors;
  Resample(GetParam(), weights, 5, rng, &ancestors);
  ASSERT_EQ(ancestors.size(), 5u);
  EXPECT_EQ(OffspringCounts(ancestors, 5), std::vector<int>(5, 1));
}

INSTANTIATE_TEST_SUITE_P(AllSchemes, ResampleSchemeTest, ::testing::ValuesIn(kAllSchemes),
                         [](const ::testing::TestParamInfo<ResamplingScheme>& param_info) {
                           return ResamplingSchemeName(param_info.param);
                         });

// Systematic: every offspring count is floor or ceil of count · w_i, i.e.
// |count_i - count · w_i| < 1, in every single draw.
TEST(ResampleTest, SystematicCountsWithinOneOfExpectation) {
  std::vector<int> ancestors;
  for (uint64_t seed = 0; seed < 5000; ++seed) {
    Rng rng(seed);
    const int count = 8 + static_cast<int>(seed % 17);
    Resample(ResamplingScheme::kSystematic, kWeights, count, rng, &ancestors);
    const std::vector<int> counts = OffspringCounts(ancestors, static_cast<int>(kWeights.size()));
    for (size_t i = 0; i < kWeights.size(); ++i) {
      ASSERT_LT(std::fabs(counts[i] - count * kWeights[i]), 1.0)
          << "seed " << seed << " particle " << i;
    }
  }
}

// Stratified: an interval of length L overlaps at most ceil(L) + 1 strata and
// fully covers at least ceil(L) - 1 of them, so |count_i - L| < 2 (and not
// < 1 in general, unlike systematic).
TEST(ResampleTest, StratifiedCountsWithinTwoOfExpectation) {
  std::vector<int> ancestors;
  bool saw_deviation_above_one = false;
  for (uint64_t seed = 0; seed < 5000; ++seed) {
    Rng rng(seed);
    const int count = 8 + static_cast<int>(seed % 17);
    Resample(ResamplingScheme::kStratified, kWeights, count, rng, &ancestors);
    const std::vector<int> counts = OffspringCounts(ancestors, static_cast<int>(kWeights.size()));
    for (size_t i = 0; i < kWeights.size(); ++i) {
      const double deviation = std::fabs(counts[i] - count * kWeights[i]);
      ASSERT_LT(deviation, 2.0) << "seed " << seed << " particle " << i;
      saw_deviation_above_one |= deviation >= 1.0;
    }
  }
  // Sanity of the reference: stratified really is looser than systematic.
  EXPECT_TRUE(saw_deviation_above_one);
}

// Residual: the deterministic part guarantees at least floor(count · w_i).
TEST(ResampleTest, ResidualCountsAtLeastFloorOfExpectation) {
  std::vector<int> ancestors;
  for (uint64_t seed = 0; seed < 5000; ++seed) {
    Rng rng(seed);
    const int count = 8 + static_cast<int>(seed % 17);
    Resample(ResamplingScheme::kResidual, kWeights, count, rng, &ancestors);
    const std::vector<int> counts = OffspringCounts(ancestors, static_cast<int>(kWeights.size()));
    for (size_t i = 0; i < kWeights.size(); ++i) {
      ASSERT_GE(counts[i], std::floor(count * kWeights[i])) << "seed " << seed << " particle " << i;
    }
  }
}

TEST(ResampleTest, SystematicAndStratifiedAncestorsAreSorted) {
  std::vector<int> ancestors;
  for (ResamplingScheme scheme : {ResamplingScheme::kSystematic, ResamplingScheme::kStratified}) {
    for (uint64_t seed = 0; seed < 200; ++seed) {
      Rng rng(seed);
      Resample(scheme, kWeights, 50, rng, &ancestors);
      EXPECT_TRUE(std::is_sorted(ancestors.begin(), ancestors.end()));
    }
  }
}

TEST(ResampleTest, SchemeNamesRoundTrip) {
  EXPECT_EQ(ResamplingSchemeName(ResamplingScheme::kSystematic), "systematic");
  EXPECT_EQ(ResamplingSchemeName(ResamplingScheme::kStratified), "stratified");
  EXPECT_EQ(ResamplingSchemeName(ResamplingScheme::kMultinomial), "multinomial");
  EXPECT_EQ(ResamplingSchemeName(ResamplingScheme::kResidual), "residual");
  for (ResamplingScheme scheme : kAllSchemes) {
    const absl::StatusOr<ResamplingScheme> parsed =
        ParseResamplingScheme(ResamplingSchemeName(scheme));
    ASSERT_TRUE(parsed.ok()) << parsed.status();
    EXPECT_EQ(*parsed, scheme);
  }
}

TEST(ResampleTest, ParseRejectsUnknownNamesListingTheAllowedOnes) {
  for (const std::string bad : {"", "bogus", "Systematic", "systematic "}) {
    const absl::StatusOr<ResamplingScheme> parsed = ParseResamplingScheme(bad);
    ASSERT_FALSE(parsed.ok()) << "accepted \"" << bad << "\"";
    EXPECT_EQ(parsed.status().code(), absl::StatusCode::kInvalidArgument);
    const std::string message(parsed.status().message());
    EXPECT_THAT(message, HasSubstr("systematic"));
    EXPECT_THAT(message, HasSubstr("stratified"));
    EXPECT_THAT(message, HasSubstr("multinomial"));
    EXPECT_THAT(message, HasSubstr("residual"));
  }
}

}  // namespace
}  // namespace rbplan
