// The localization model's cost-to-go field against closed forms: the
// straight distance with no obstacle, the tangent-arc-tangent shortest path
// around one disc with no clearance, and what the clearance cost must do at
// a gap; and the heuristic leaf value read from it is continuous where the
// tangent-point guide it replaced jumped.

#include "core/models/localization/cost_to_go_field.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/models/localization/localization_model.h"

namespace rbplan {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The shortest way from `from` to the centre of a goal at `to` past one disc
// (centre c, radius r) whose interior the segment crosses: tangent, arc,
// tangent.
double AroundOneDisc(const Eigen::Vector2d& from, const Eigen::Vector2d& to,
                     const Eigen::Vector2d& c, double r) {
  const double a = (from - c).norm();
  const double b = (to - c).norm();
  const double angle = std::acos((from - c).normalized().dot((to - c).normalized()));
  const double arc = angle - std::acos(r / a) - std::acos(r / b);
  return std::sqrt(a * a - r * r) + std::sqrt(b * b - r * r) + r * arc;
}

TEST(CostToGoFieldTest, WithNoObstacleItIsTheStraightDistanceToTheGoalDisc) {
  const auto field = CostToGoField::Build({Eigen::Vector2d(0, 0), 1.0}, {}, 1.0,
                                          {Eigen::Vector2d(-10, -10)}, 5.0);
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(-5, 0), Eigen::Vector2d(-7, -3),
                                  Eigen::Vector2d(30, 40)}) {
    const CostToGoField::Reading reading = field->Read(p);
    EXPECT_DOUBLE_EQ(reading.cost, p.norm() - 1.0);
    EXPECT_NEAR(reading.direction.dot(-p.normalized()), 1.0, 1e-12);
  }
}

TEST(CostToGoFieldTest, AroundOneDiscItIsTheTangentArcTangentPathWithinTheSchemesError) {
  // A small goal (radius 0.3) behind a disc of radius 2, no clearance: the
  // shortest way to the goal disc is the way to its centre less 0.3. Fast
  // marching is first order, and where the front bends around an obstacle
  // (a point source's kink) its error is O(h ln(L / h)) for a way of length
  // L: the bound below is that term with constant 1 (0.49 m at 13 m;
  // measured 0.29-0.32 m, over the exact way, as the scheme errs).
  const Eigen::Vector2d goal(0, 0);
  const Eigen::Vector2d centre(-5, -5);
  const auto field = CostToGoField::Build({goal, 0.3}, {{centre, 2.0}}, 0.0,
                                          {Eigen::Vector2d(-10, -10)}, 5.0);
  for (const Eigen::Vector2d& from : {Eigen::Vector2d(-10, -10), Eigen::Vector2d(-9, -8),
                                     Eigen::Vector2d(-8.5, -9.5)}) {
    const double exact = AroundOneDisc(from, goal, centre, 2.0) - 0.3;
    const double h = field->spacing();
    EXPECT_GE(field->Read(from).cost, exact - h) << from.transpose();
    EXPECT_LE(field->Read(from).cost, exact + h * std::log(exact / h)) << from.transpose();
    // Longer than the straight line: the disc is in the way.
    EXPECT_GT(field->Read(from).cost, from.norm() - 0.3 + 0.2);
  }
  // Beside the disc, in clear view of the goal: straight.
  const Eigen::Vector2d clear(-2, -6);
  EXPECT_NEAR(field->Read(clear).cost, clear.norm() - 0.3,
              field->spacing() * std::log(clear.norm() / field->spacing()));
  // The way starts along a tangent: from a point off the line of symmetry
  // (where left and right tie) the direction leaves the line to the centre
  // by asin(r / |p - c|).
  const Eigen::Vector2d from(-9.0, -11.0);
  const double off_line =
      std::acos(field->Read(from).direction.dot((centre - from).normalized()));
  EXPECT_NEAR(off_line, std::asin(2.0 / (centre - from).norm()), 0.05);
}

TEST(CostToGoFieldTest, ANarrowGapIsADearShortWayAndAWallOfTouchingDiscsIsGoneAround) {
  // Two discs of radius 1.2 leave a 1.0 m gap on the line from (-10, -10).
  const double offset = 1.7 / std::sqrt(2.0);
  const std::vector<FieldDisc> gap = {{Eigen::Vector2d(-5 - offset, -5 + offset), 1.2},
                                      {Eigen::Vector2d(-5 + offset, -5 - offset), 1.2}};
  const Eigen::Vector2d start(-10, -10);
  const double straight = start.norm() - 1.0;
  const auto free_gap = CostToGoField::Build({Eigen::Vector2d(0, 0), 1.0}, gap, 0.0, {start}, 5.0);
  const auto dear_gap = CostToGoField::Build({Eigen::Vector2d(0, 0), 1.0}, gap, 1.0, {start}, 5.0);
  const double h = free_gap->spacing();
  // With no clearance cost the gap is the straight way (a plane front: the
  // scheme is exact up to the goal disc's discretization).
  EXPECT_NEAR(free_gap->Read(start).cost, straight, h * std::log(straight / h));
  // With it, the way through the gap costs more than the straight line...
  const double dear = dear_gap->Read(start).cost;
  EXPECT_GT(dear, straight + 0.5);
  // ...and less than when the gap is closed: the same two discs grown to
  // touch (radius 1.7) are a wall, gone around, at least the detour around
  // the disc of radius 1.7 centred on either (both are in the way).
  const std::vector<FieldDisc> wall = {{gap[0].center, 1.7}, {gap[1].center, 1.7}};
  const auto walled = CostToGoField::Build({Eigen::Vector2d(0, 0), 1.0}, wall, 1.0, {start}, 5.0);
  const double around = walled->Read(start).cost;
  EXPECT_LT(dear, around - 0.5);
  for (const FieldDisc& disc : wall) {
    EXPECT_GT(around, AroundOneDisc(start, Eigen::Vector2d(0, 0), disc.center, 1.7) - 1.0);
  }
}

TEST(CostToGoFieldTest, TheCostIsLipschitzAwayFromTheObstacles) {
  // Along a line across the gap map, points more than two grid steps from
  // every obstacle: the cost changes by at most (1 + factor) per metre (its
  // largest metre cost), up to the bilinear reading's O(h) slack.
  const double offset = 1.7 / std::sqrt(2.0);
  const std::vector<FieldDisc> gap = {{Eigen::Vector2d(-5 - offset, -5 + offset), 1.2},
                                      {Eigen::Vector2d(-5 + offset, -5 - offset), 1.2},
                                      {Eigen::Vector2d(-7.899, -2.101), 1.2}};
  const auto field =
      CostToGoField::Build({Eigen::Vector2d(0, 0), 1.0}, gap, 1.0, {Eigen::Vector2d(-10, -10)}, 5.0);
  const double step = 0.01;
  const auto clear_of_obstacles = [&](const Eigen::Vector2d& p) {
    return std::all_of(gap.begin(), gap.end(), [&](const FieldDisc& d) {
      return (p - d.center).norm() > d.radius + 2.0 * field->spacing();
    });
  };
  int compared = 0;
  for (double s = -4.0; s <= 4.0; s += step) {
    const Eigen::Vector2d p = Eigen::Vector2d(-6, -6) + s * Eigen::Vector2d(-1, 1).normalized();
    const Eigen::Vector2d q = p + step * Eigen::Vector2d(-1, 1).normalized();
    if (!clear_of_obstacles(p) || !clear_of_obstacles(q)) continue;
    EXPECT_LE(std::abs(field->Read(p).cost - field->Read(q).cost),
              (1.0 + CostToGoField::kClearanceCostFactor) * step * 1.5)
        << p.transpose();
    ++compared;
  }
  EXPECT_GT(compared, 400);
}

TEST(CostToGoFieldTest, TheHeuristicLeafValueIsContinuousAcrossANarrowGap) {
  // The tangent-point guide it replaced jumped by 10-25 between points 0.5 m
  // apart in front of this gap (the clearance zone read as open ground). At
  // a fixed heading, over 1 mm steps across the gap's approach, the value
  // may change by no more than a Lipschitz bound: each metre of travel at
  // the dearest metre cost (1 + factor) is worth at most one step's goal
  // discount plus its running cost (100 × 0.05 + 1); and the turn, in steps
  // |g| / N · φ / (π/4) for the interpolated gradient g, the nodes' mean
  // norm N and the heading error φ ≤ π, is Lipschitz in g / N with constant
  // (π + 1) / (π/4), while g / N can turn from one unit vector to its
  // opposite across one grid cell's diagonal: 2 / (h / √2) per metre.
  LocalizationOptions options;
  const double offset = 1.7 / std::sqrt(2.0);
  options.obstacles = {Disc{Eigen::Vector2d(-5 - offset, -5 + offset), 1.2},
                       Disc{Eigen::Vector2d(-5 + offset, -5 - offset), 1.2},
                       Disc{Eigen::Vector2d(-7.899, -2.101), 1.2}};
  const LocalizationModel model = *LocalizationModel::Create(options);
  const double h = model.cost_to_go().spacing();
  const double step = 0.001;
  const double per_step = 100.0 * 0.05 + 1.0;
  const double bound = ((1.0 + CostToGoField::kClearanceCostFactor) * per_step +
                        (kPi + 1.0) / (kPi / 4.0) * per_step * 2.0 * std::sqrt(2.0) / h) *
                       step;
  const auto near_an_obstacle = [&](const Eigen::Vector2d& x) {
    return std::any_of(options.obstacles.begin(), options.obstacles.end(), [&](const Disc& d) {
      return (x - d.center).norm() <= d.radius + 2.0 * h;
    });
  };
  int compared = 0;
  for (const double heading : {0.0, 0.785, 2.5, -2.0}) {
    const LocalizationModel::PiState facing(heading);
    for (double s = -3.0; s <= 3.0; s += step) {
      const Eigen::Vector2d p =
          Eigen::Vector2d(-6.5, -6.5) + s * Eigen::Vector2d(-1, 1).normalized();
      const Eigen::Vector2d q = p + step * Eigen::Vector2d(-1, 1).normalized();
      if (near_an_obstacle(p) || near_an_obstacle(q)) continue;
      EXPECT_LE(std::abs(model.HeuristicValue(facing, p) - model.HeuristicValue(facing, q)), bound)
          << p.transpose() << " heading " << heading;
      ++compared;
    }
  }
  EXPECT_GT(compared, 4 * 4000);
}

}  // namespace
}  // namespace rbplan
