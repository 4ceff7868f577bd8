// The map family (world/maps/map_family.h): every map is a valid scenario of
// the kind it says it is, and the model's obstacle-aware guided policy,
// given the true state, reaches the goal on every one of them while the
// goal-seeking heuristic does not (issue 10, item 3; the narrow gaps of
// issue 25's harder maps at a stated risk).

#include "world/maps/map_family.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "world/models/localization/localization_world.h"

namespace rbplan::sim {
namespace {

// The distance from `point` to the segment a–b.
double SegmentDistance(const Eigen::Vector2d& point, const Eigen::Vector2d& a,
                       const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((point - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - point).norm();
}

bool ObstacleOnStartGoalLine(const LocalizationOptions& s) {
  for (const Disc& d : s.obstacles) {
    if (SegmentDistance(d.center, s.initial_position_mean, s.goal.center) < d.radius) return true;
  }
  return false;
}

TEST(MapFamilyTest, CanonicalFirstThenAtLeastSixMoreValidDistinctMaps) {
  const std::vector<NamedMap> maps = MapFamily();
  ASSERT_GE(maps.size(), 7u);
  EXPECT_EQ(maps[0].name, "canonical");
  const LocalizationOptions canonical;
  ASSERT_EQ(maps[0].scenario.obstacles.size(), 1u);
  EXPECT_EQ(maps[0].scenario.obstacles[0].center, Eigen::Vector2d(-5.0, -5.0));
  EXPECT_EQ(maps[0].scenario.obstacles[0].radius, 2.0);
  EXPECT_EQ(maps[0].scenario.initial_position_mean, canonical.initial_position_mean);
  EXPECT_EQ(maps[0].scenario.landmarks, canonical.landmarks);
  std::set<std::string> names;
  int tuning = 0, on_line = 0, off_line = 0, several = 0, other_landmarks = 0, other_starts = 0;
  for (const NamedMap& map : maps) {
    SCOPED_TRACE(map.name);
    EXPECT_TRUE(map.scenario.Validate().ok()) << map.scenario.Validate();
    EXPECT_TRUE(names.insert(map.name).second) << "duplicate name";
    EXPECT_FALSE(map.description.empty());
    // Start and goal are free: an episode can be won.
    EXPECT_FALSE(map.scenario.InObstacle(map.scenario.initial_position_mean));
    EXPECT_FALSE(map.scenario.InObstacle(map.scenario.goal.center));
    tuning += map.tuning;
    (ObstacleOnStartGoalLine(map.scenario) ? on_line : off_line) += 1;
    several += map.scenario.obstacles.size() > 1;
    other_landmarks += map.scenario.landmarks != canonical.landmarks;
    other_starts += map.scenario.initial_position_mean != canonical.initial_position_mean;
  }
  // Both sets are non-empty, and the family covers what the issue lists.
  EXPECT_GT(tuning, 0);
  EXPECT_LT(tuning, static_cast<int>(maps.size()));
  EXPECT_FALSE(maps[0].tuning) << "the canonical scenario is reported, not tuned on";
  EXPECT_GE(on_line, 2);
  EXPECT_GE(off_line, 1);
  EXPECT_GE(several, 2);
  EXPECT_GE(other_landmarks, 2);
  EXPECT_GE(other_starts, 1);
}

TEST(MapFamilyTest, SelectMapsBySetAndNameAndRefusesUnknownNames) {
  const size_t all = MapFamily().size();
  ASSERT_TRUE(SelectMaps("all").ok());
  EXPECT_EQ(SelectMaps("all")->size(), all);
  EXPECT_EQ(SelectMaps("")->size(), all);
  EXPECT_EQ(SelectMaps("tuning")->size() + SelectMaps("held-out")->size(), all);
  const absl::StatusOr<std::vector<NamedMap>> two = SelectMaps("canonical, wall");
  ASSERT_TRUE(two.ok()) << two.status();
  ASSERT_EQ(two->size(), 2u);
  EXPECT_EQ((*two)[1].name, "wall");
  const absl::StatusOr<std::vector<NamedMap>> unknown = SelectMaps("canonical,atlantis");
  EXPECT_EQ(unknown.status().code(), absl::StatusCode::kNotFound);
  EXPECT_NE(unknown.status().message().find("atlantis"), std::string::npos);
}

enum class Policy { kGuided, kHeuristic };

// Episodes of the true world driven by a policy that reads the true state.
struct PolicyRates {
  int goals = 0;
  int collisions = 0;
  int episodes = 0;
};
PolicyRates PlayWithTrueState(const LocalizationOptions& scenario, Policy policy, int episodes) {
  PolicyRates rates;
  for (int e = 0; e < episodes; ++e) {
    absl::StatusOr<LocalizationWorld> world = LocalizationWorld::Create(scenario, 100 + e);
    EXPECT_TRUE(world.ok()) << world.status();
    if (!world.ok()) return rates;
    while (!world->done()) {
      const LocalizationModel::State& s = world->state();
      const LocalizationModel::PiState pi = LocalizationModel::PiPart(s);
      const LocalizationModel::AlphaState alpha = LocalizationModel::AlphaPart(s);
      const int action = policy == Policy::kGuided ? world->model().GuidedAction(pi, alpha)
                                                   : world->model().HeuristicAction(pi, alpha);
      EXPECT_TRUE(world->Step(action).ok());
    }
    rates.goals += world->outcome() == EpisodeOutcome::kGoal;
    rates.collisions += world->outcome() == EpisodeOutcome::kObstacle;
    ++rates.episodes;
  }
  return rates;
}

// True when two obstacles leave a gap narrower than twice the guidance
// clearance: a way the guided policy may take at a price (cost_to_go_field.h).
bool HasNarrowGap(const LocalizationOptions& s) {
  for (size_t i = 0; i < s.obstacles.size(); ++i) {
    for (size_t j = i + 1; j < s.obstacles.size(); ++j) {
      const double gap = (s.obstacles[i].center - s.obstacles[j].center).norm() -
                         s.obstacles[i].radius - s.obstacles[j].radius;
      if (gap > 0.0 && gap < 2.0 * s.guidance_clearance) return true;
    }
  }
  return false;
}

TEST(MapFamilyTest, GuidedPolicyReachesTheGoalFromTheTrueStateOnEveryMap) {
  constexpr int kEpisodes = 60;
  int narrow = 0;
  for (const NamedMap& map : MapFamily()) {
    SCOPED_TRACE(map.name);
    const PolicyRates guided = PlayWithTrueState(map.scenario, Policy::kGuided, kEpisodes);
    if (!HasNarrowGap(map.scenario)) {
      // With the true state and every way at least the clearance from the
      // obstacles, the only risk left is the control noise over one step
      // (σ = 0.32 m along the track), which the 1 m clearance covers.
      EXPECT_EQ(guided.collisions, 0);
      EXPECT_GE(guided.goals, kEpisodes - 1);
    } else {
      // Through a gap narrower than twice the clearance a turn's noise can
      // touch a disc: the policy must still get home in nine episodes of
      // ten and crash in fewer than one in ten (a rollout policy that does
      // worse makes rollout leaves worthless at a gap).
      ++narrow;
      EXPECT_LT(guided.collisions, kEpisodes / 10);
      EXPECT_GE(guided.goals, kEpisodes * 9 / 10);
    }
  }
  EXPECT_GE(narrow, 4);  // the harder maps of issue 25 are in the family
}

TEST(MapFamilyTest, GoalSeekingHeuristicCrashesWhereTheObstacleIsOnTheLine) {
  // The reason for the guided policy: the obstacle-blind heuristic drives
  // into the canonical obstacle from most starts even with the true state.
  const PolicyRates blind = PlayWithTrueState(MapFamily()[0].scenario, Policy::kHeuristic, 60);
  EXPECT_GE(blind.collisions, 40);
}

}  // namespace
}  // namespace rbplan::sim
