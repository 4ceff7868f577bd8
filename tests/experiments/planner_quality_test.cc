// A planner-quality test that can fail (issue 25, item 7): closed-loop
// episodes on the held-out maps of the map family (world/maps/map_family.h:
// canonical, wall, near-landmark, gap and the harder passage, clutter,
// slit-sparse, gaps-sparse; the defaults were tuned on the others), fixed
// world seeds and fixed iteration caps (no wall-clock budget),
// so that what a run computes does not depend on the machine's speed.
//
// The check: over paired episodes (the same world seed for both planners on
// each map; sim/experiments/closed_loop.h, PlayOnMaps, the tuning sweep's own
// episode loop), the mean paired difference in discounted return of the
// planner under test minus a reference must exceed kMinStandardErrors
// standard errors of that mean. The reference is RB-POMCPOW with a
// deliberately broken value estimate: a new leaf's value (Algorithm 2,
// line 40) from a uniformly random rollout policy (lines 12–20 with
// π_rollout uniform) instead of the heuristic value, everything else at the
// defaults.
//
// Why 4 s.e. Measured on this design (rbplan_planner_sweep, held-out maps,
// 100 iterations): the defaults beat the random-rollout leaf by 32.1 ± 0.9
// over 120 paired episodes (a paired s.d. of about 10) on the first four
// maps; with the cost-to-go leaf value on all eight, +36.9 ± 2.1 over 32
// (z ≈ 17). The episodes are deterministic given the seeds, but
// the exact numbers may move on another machine (glibc picks sincos, exp and
// atan2 variants by CPU, and one last bit that differs changes an episode
// from there on), so the threshold must hold with room: 4 s.e. (about 12
// return points here) fails a planner that has lost two thirds of the
// defaults' advantage, and a noise difference of 4 s.e. has probability
// below 1e-4. Four episodes per map and planner keep both tests near 20 s
// in Release (the random-rollout leaves are most of it).
//
// What the check detects and what it does not (docs/RESULTS.md, "A planner
// test that can fail"): it fails for a planner whose value estimate is as
// broken as the reference's (BrokenPlannersFailTheCheck) and for one that
// does not search. It does not detect a broken quadrature: with the
// one-point (mean) rule in Simulate and Rollout where the defaults integrate
// with Gauss–Hermite, RB-POMCPOW still passes (+31.6 ± 3.4 over the random
// leaf here); against the defaults the mean rule costs −3.2 ± 2.8 at 20
// iterations, −0.77 ± 0.56 at 100 (120 episodes) and +0.06 ± 0.48 at 300
// (40 episodes each otherwise), so no paired test of this size separates it.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "core/quadrature/rule_cache.h"
#include "sim/experiments/closed_loop.h"
#include "sim/experiments/planner_spec.h"
#include "world/maps/map_family.h"

namespace rbplan::sim::experiments {
namespace {

constexpr int kEpisodesPerMap = 4;
constexpr int kIterations = 100;
constexpr uint64_t kFirstWorldSeed = 1;
constexpr double kMinStandardErrors = 4.0;
// The reference: RB-POMCPOW at the defaults with a random-rollout leaf.
constexpr const char* kBrokenValueEstimate = "random-leaf:leaf=rollout;policy=random";

PlannerPoint Point(const std::string& spec) {
  absl::StatusOr<PlannerPoint> point = ParsePlannerPoint(spec);
  EXPECT_TRUE(point.ok()) << point.status();
  PlannerPoint result = point.ok() ? *point : PlannerPoint();
  // A fixed cap per plan, as the configuration's own max_iterations (a
  // spec's iterations= key) or kIterations; never a time budget.
  result.budget.max_iterations = spec.find("iterations=") != std::string::npos
                                     ? result.agent.planner.max_iterations
                                     : kIterations;
  result.budget.time_budget_nanos = 0;
  return result;
}

struct Separation {
  double difference = 0.0;  // mean of (candidate − reference) over the pairs
  double standard_error = 0.0;
  int pairs = 0;
  bool passes = false;  // difference > kMinStandardErrors × standard_error
};

// The check: each candidate against the broken value estimate on every
// held-out map, paired by world seed (the reference is played once for all).
std::vector<Separation> CheckAgainstBrokenValueEstimate(
    const std::vector<std::string>& candidates) {
  absl::StatusOr<std::vector<NamedMap>> maps = SelectMaps("held-out");
  EXPECT_TRUE(maps.ok()) << maps.status();
  if (!maps.ok()) return std::vector<Separation>(candidates.size());
  std::vector<PlannerPoint> points = {Point(kBrokenValueEstimate)};
  for (const std::string& candidate : candidates) points.push_back(Point(candidate));
  absl::StatusOr<MapPointRecords> records =
      PlayOnMaps(points, *maps, kEpisodesPerMap, kFirstWorldSeed, /*threads=*/2,
                 std::make_shared<QuadratureRuleCache>());
  EXPECT_TRUE(records.ok()) << records.status();
  if (!records.ok()) return std::vector<Separation>(candidates.size());
  std::vector<Separation> separations;
  for (size_t c = 0; c < candidates.size(); ++c) {
    std::vector<EpisodeRecord> reference, tested;
    for (size_t m = 0; m < maps->size(); ++m) {
      const std::vector<EpisodeRecord>& r = (*records)[m][0];
      const std::vector<EpisodeRecord>& t = (*records)[m][c + 1];
      reference.insert(reference.end(), r.begin(), r.end());
      tested.insert(tested.end(), t.begin(), t.end());
      const auto [diff, se] = PairedReturnDifference(t, r);
      std::printf("  %-14s %s: %+7.2f ± %.2f\n", (*maps)[m].name.c_str(), candidates[c].c_str(),
                  diff, se);
    }
    Separation separation;
    const auto [diff, se] = PairedReturnDifference(tested, reference);
    separation.difference = diff;
    separation.standard_error = se;
    separation.pairs = static_cast<int>(tested.size());
    separation.passes = std::isfinite(diff) && std::isfinite(se) &&
                        diff > kMinStandardErrors * se && diff > 0.0;
    std::printf("  %s against %s, %d pairs: %+.2f ± %.2f (%.1f s.e.): %s\n",
                candidates[c].c_str(), kBrokenValueEstimate, separation.pairs, diff, se,
                se > 0.0 ? diff / se : 0.0, separation.passes ? "passes" : "fails");
    separations.push_back(separation);
  }
  return separations;
}

TEST(PlannerQualityTest, DefaultsBeatABrokenValueEstimateOnHeldOutMaps) {
  const Separation s = CheckAgainstBrokenValueEstimate({"defaults:algo=rb-pomcpow"})[0];
  EXPECT_EQ(s.pairs, static_cast<int>(SelectMaps("held-out")->size()) * kEpisodesPerMap);
  EXPECT_TRUE(s.passes) << "the defaults beat a random-rollout leaf by " << s.difference << " ± "
                        << s.standard_error << ", not by " << kMinStandardErrors << " s.e.";
}

// The same check on deliberately broken planners must report failure:
// a planner whose value estimate is broken like the reference's (a random
// rollout with the one-point rule, which differs from the reference in every
// episode but is no better), and one that does not search (one iteration a
// plan: the first action tried, uniformly among the untried ones).
TEST(PlannerQualityTest, BrokenPlannersFailTheCheck) {
  const std::vector<Separation> broken = CheckAgainstBrokenValueEstimate(
      {"random-leaf-mean:leaf=rollout;policy=random;rollout_rule=mean",
       "one-iteration:iterations=1"});
  ASSERT_EQ(broken.size(), 2u);
  EXPECT_FALSE(broken[0].passes) << broken[0].difference << " ± " << broken[0].standard_error;
  EXPECT_FALSE(broken[1].passes) << broken[1].difference << " ± " << broken[1].standard_error;
}

}  // namespace
}  // namespace rbplan::sim::experiments
