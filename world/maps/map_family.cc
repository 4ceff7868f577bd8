#include "world/maps/map_family.h"

#include <cmath>
#include <string>
#include <utility>

#include "world/maps/map_selection.h"

namespace rbplan::sim {
namespace {

Disc MakeDisc(double x, double y, double radius) { return Disc{Eigen::Vector2d(x, y), radius}; }

NamedMap Map(std::string name, std::string description, bool tuning) {
  NamedMap map;
  map.name = std::move(name);
  map.description = std::move(description);
  map.tuning = tuning;
  return map;
}

}  // namespace

std::vector<NamedMap> MapFamily() {
  std::vector<NamedMap> maps;

  // Held out: the scenario of the paper's Section IV as docs/ARCHITECTURE.md, The
  // canonical scenario, fixes it.
  maps.push_back(
      Map("canonical", "the canonical scenario: one obstacle on the start-goal line", false));

  NamedMap off_line = Map("off-line", "one obstacle beside the start-goal line", true);
  off_line.scenario.obstacles = {MakeDisc(-7.0, -3.0, 2.0)};
  maps.push_back(off_line);

  NamedMap two = Map("two-obstacles", "two obstacles, one on the line, one near it", true);
  two.scenario.obstacles = {MakeDisc(-6.5, -6.0, 1.5), MakeDisc(-2.5, -3.5, 1.2)};
  maps.push_back(two);

  // Three discs across the line (centres 2.55 m apart, radius 1.2): a wall
  // with gaps too narrow to drive through with any confidence.
  NamedMap wall = Map("wall", "three obstacles across the line: go around the wall", false);
  wall.scenario.obstacles = {MakeDisc(-5.0, -5.0, 1.2), MakeDisc(-3.2, -6.8, 1.2),
                             MakeDisc(-6.8, -3.2, 1.2)};
  maps.push_back(wall);

  NamedMap east = Map("east-start", "start in the south-east, obstacle on its line", true);
  east.scenario.initial_position_mean = Eigen::Vector2d(8.0, -9.0);
  east.scenario.initial_heading_mean = 3.0 * 0.78539816339744830962;  // 3π/4
  east.scenario.obstacles = {MakeDisc(4.0, -4.5, 2.0)};
  maps.push_back(east);

  NamedMap sparse = Map("sparse-landmarks", "three distant landmarks, canonical obstacle", true);
  sparse.scenario.landmarks = {Eigen::Vector2d(-15.0, 5.0), Eigen::Vector2d(10.0, -15.0),
                               Eigen::Vector2d(10.0, 10.0)};
  maps.push_back(sparse);

  // A landmark about one prior standard deviation from the start: the first
  // observation is strongly nonlinear over the prior (issue 10, item 8).
  NamedMap near = Map("near-landmark", "a landmark 1.1 m from the start mean", false);
  near.scenario.landmarks = {Eigen::Vector2d(-10.5, -9.0), Eigen::Vector2d(0.0, -10.0),
                             Eigen::Vector2d(5.0, 5.0), Eigen::Vector2d(-5.0, 5.0)};
  maps.push_back(near);

  // Two obstacles leaving a 1.1 m gap on the line: through it (short, risky
  // under uncertainty) or around (long, safe).
  NamedMap gap = Map("gap", "two obstacles with a 1.1 m gap on the line", false);
  gap.scenario.obstacles = {MakeDisc(-6.0, -3.5, 1.2), MakeDisc(-3.5, -6.0, 1.2)};
  maps.push_back(gap);

  // The harder maps (issue 25): ones where the planners differ, because
  // POMCPOW at 20 ms does not solve them every time.

  // Three discs across the line, leaving one 1.0 m gap on it (centres 1.7 m
  // either side of (-5, -5), radius 1.2, the third touching the left one):
  // through the gap (short, risky) or around the long wall.
  NamedMap slit = Map("slit", "three obstacles leaving a 1.0 m gap on the line", true);
  slit.scenario.obstacles = {MakeDisc(-6.202, -3.798, 1.2), MakeDisc(-3.798, -6.202, 1.2),
                             MakeDisc(-7.899, -2.101, 1.2)};
  maps.push_back(slit);

  // Two landmarks on one side, a wide heading prior (0.8 rad) and two discs:
  // the heading is learned late, from few bearings.
  NamedMap few = Map("two-landmarks-wide", "two landmarks, a 0.8 rad heading prior, two obstacles",
                     true);
  few.scenario.landmarks = {Eigen::Vector2d(-10.0, 0.0), Eigen::Vector2d(0.0, -10.0)};
  few.scenario.initial_heading_stddev = 0.8;
  few.scenario.obstacles = {MakeDisc(-6.0, -4.5, 1.5), MakeDisc(-3.0, -6.5, 1.2)};
  maps.push_back(few);

  // Held out: a 1.0 m passage nearer the goal, the third disc on the right.
  NamedMap passage = Map("passage", "three obstacles leaving a 1.0 m passage near the goal", false);
  passage.scenario.obstacles = {MakeDisc(-4.631, -2.369, 1.1), MakeDisc(-2.369, -4.631, 1.1),
                                MakeDisc(-0.813, -6.187, 1.1)};
  maps.push_back(passage);

  // Held out: five small discs scattered over the way, two landmarks far
  // off, a 0.6 rad heading prior.
  NamedMap clutter = Map("clutter", "five obstacles over the way, two far landmarks, 0.6 rad prior",
                         false);
  clutter.scenario.landmarks = {Eigen::Vector2d(-5.0, 5.0), Eigen::Vector2d(5.0, -5.0)};
  clutter.scenario.initial_heading_stddev = 0.6;
  clutter.scenario.obstacles = {MakeDisc(-7.0, -6.0, 0.9), MakeDisc(-5.0, -8.0, 0.9),
                                MakeDisc(-4.0, -4.5, 0.9), MakeDisc(-6.5, -2.5, 0.9),
                                MakeDisc(-2.0, -6.5, 0.9)};
  maps.push_back(clutter);

  // Two discs of radius 2 leaving a 1.0 m gap on the line (centres 2.5 m
  // either side of (-5, -5)), a third touching the left one: the way around
  // the wall is long.
  NamedMap long_wall = Map("long-wall-gap", "three 2 m obstacles, a 1.0 m gap on the line", true);
  long_wall.scenario.obstacles = {MakeDisc(-6.768, -3.232, 2.0), MakeDisc(-3.232, -6.768, 2.0),
                                  MakeDisc(-9.596, -0.404, 2.0)};
  maps.push_back(long_wall);

  // Four 1 m discs in a row across the line through (-6, -6), centres 3 m
  // apart: 1.0 m gaps, the middle one on the line.
  NamedMap gaps = Map("gaps", "four obstacles across the line with 1.0 m gaps", true);
  gaps.scenario.obstacles = {MakeDisc(-7.061, -4.939, 1.0), MakeDisc(-4.939, -7.061, 1.0),
                             MakeDisc(-2.818, -9.182, 1.0), MakeDisc(-9.182, -2.818, 1.0)};
  maps.push_back(gaps);

  // Held out: the slit's wall with the three distant landmarks of
  // sparse-landmarks: the gap is approached with a wide belief.
  NamedMap slit_sparse = Map("slit-sparse", "the slit with three distant landmarks", false);
  slit_sparse.scenario.obstacles = slit.scenario.obstacles;
  slit_sparse.scenario.landmarks = sparse.scenario.landmarks;
  maps.push_back(slit_sparse);

  // Held out: the row of gaps with the distant landmarks.
  NamedMap gaps_sparse = Map("gaps-sparse", "four obstacles with 1.0 m gaps, three distant landmarks",
                             false);
  gaps_sparse.scenario.obstacles = gaps.scenario.obstacles;
  gaps_sparse.scenario.landmarks = sparse.scenario.landmarks;
  maps.push_back(gaps_sparse);

  return maps;
}

absl::StatusOr<std::vector<NamedMap>> SelectMaps(const std::string& names) {
  return SelectFromFamily(MapFamily(), names);
}

}  // namespace rbplan::sim
