#include "core/models/localization/cost_to_go_field.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

namespace rbplan {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// The cost of one metre at `position`: infinite inside an obstacle, 1 beyond
// `clearance` from every obstacle, rising quadratically to
// 1 + kClearanceCostFactor at an obstacle's surface.
double MetreCost(const Eigen::Vector2d& position, const std::vector<FieldDisc>& obstacles,
                 double clearance) {
  double surface_distance = kInfinity;
  for (const FieldDisc& obstacle : obstacles) {
    surface_distance = std::min(surface_distance, (position - obstacle.center).norm() - obstacle.radius);
  }
  if (surface_distance <= 0.0) return kInfinity;
  if (!(clearance > 0.0) || surface_distance >= clearance) return 1.0;
  const double closeness = 1.0 - surface_distance / clearance;
  return 1.0 + CostToGoField::kClearanceCostFactor * closeness * closeness;
}

}  // namespace

void CostToGoField::Lay(const FieldDisc& goal, const std::vector<FieldDisc>& obstacles,
                        double clearance, const std::vector<Eigen::Vector2d>& must_cover,
                        double margin) {
  Eigen::Vector2d low = goal.center - Eigen::Vector2d::Constant(goal.radius);
  Eigen::Vector2d high = goal.center + Eigen::Vector2d::Constant(goal.radius);
  for (const Eigen::Vector2d& point : must_cover) {
    low = low.cwiseMin(point);
    high = high.cwiseMax(point);
  }
  for (const FieldDisc& obstacle : obstacles) {
    const Eigen::Vector2d reach = Eigen::Vector2d::Constant(obstacle.radius + clearance);
    low = low.cwiseMin(obstacle.center - reach);
    high = high.cwiseMax(obstacle.center + reach);
  }
  low -= Eigen::Vector2d::Constant(margin);
  high += Eigen::Vector2d::Constant(margin);
  const Eigen::Vector2d extent = high - low;
  spacing_ = std::max(kFinestSpacing, std::sqrt(extent(0) * extent(1) / kMaxCells));
  columns_ = static_cast<int>(std::ceil(extent(0) / spacing_)) + 1;
  rows_ = static_cast<int>(std::ceil(extent(1) / spacing_)) + 1;
  origin_ = low;
  goal_center_ = goal.center;
  goal_radius_ = goal.radius;
  open_ = obstacles.empty();
}

int64_t CostToGoField::Bytes(const FieldDisc& goal, const std::vector<FieldDisc>& obstacles,
                             double clearance, const std::vector<Eigen::Vector2d>& must_cover,
                             double margin) {
  if (obstacles.empty()) return 0;
  CostToGoField layout;
  layout.Lay(goal, obstacles, clearance, must_cover, margin);
  // The cost, the two gradient components and the gradient's norm per node.
  return static_cast<int64_t>(layout.columns_) * layout.rows_ * 4 *
         static_cast<int64_t>(sizeof(double));
}

std::shared_ptr<const CostToGoField> CostToGoField::Build(
    const FieldDisc& goal, const std::vector<FieldDisc>& obstacles, double clearance,
    const std::vector<Eigen::Vector2d>& must_cover, double margin) {
  std::shared_ptr<CostToGoField> field(new CostToGoField());
  field->Lay(goal, obstacles, clearance, must_cover, margin);
  if (field->open_) return field;
  const double h = field->spacing_;
  const Eigen::Vector2d low = field->origin_;
  const int columns = field->columns_;
  const int rows = field->rows_;
  const size_t cells = static_cast<size_t>(columns) * rows;

  std::vector<double> metre_cost(cells);
  std::vector<double>& cost = field->cost_;
  cost.assign(cells, kInfinity);
  // 0: far, 1: trial (in the heap), 2: known.
  std::vector<uint8_t> state(cells, 0);
  using Entry = std::pair<double, size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> trial;
  for (int row = 0; row < rows; ++row) {
    for (int column = 0; column < columns; ++column) {
      const size_t index = static_cast<size_t>(row) * columns + column;
      const Eigen::Vector2d position = low + h * Eigen::Vector2d(column, row);
      metre_cost[index] = MetreCost(position, obstacles, clearance);
      if (std::isinf(metre_cost[index])) continue;
      // The goal disc is the front at time 0; the nodes just outside it start
      // at their exact distance, so that the front leaves the disc round.
      const double to_goal = (position - goal.center).norm() - goal.radius;
      if (to_goal <= 0.0) {
        cost[index] = 0.0;
        state[index] = 2;
      } else if (to_goal <= 1.5 * h) {
        cost[index] = to_goal * metre_cost[index];
        state[index] = 1;
        trial.push({cost[index], index});
      }
    }
  }

  // The upwind update of one node from its known neighbours (first order):
  // the solution T of (T − a)² + (T − b)² = (h w)² with a, b the smaller
  // known neighbour along each axis, or a + h w when only one axis helps.
  const auto upwind = [&](int column, int row) {
    const size_t index = static_cast<size_t>(row) * columns + column;
    const auto known = [&](int c, int r) {
      if (c < 0 || r < 0 || c >= columns || r >= rows) return kInfinity;
      const size_t i = static_cast<size_t>(r) * columns + c;
      return state[i] == 2 ? cost[i] : kInfinity;
    };
    const double a = std::min(known(column - 1, row), known(column + 1, row));
    const double b = std::min(known(column, row - 1), known(column, row + 1));
    const double step = h * metre_cost[index];
    if (std::isinf(a) && std::isinf(b)) return kInfinity;
    if (std::isinf(a) || std::isinf(b) || std::abs(a - b) >= step) return std::min(a, b) + step;
    return 0.5 * (a + b + std::sqrt(2.0 * step * step - (a - b) * (a - b)));
  };

  double largest = 0.0;
  while (!trial.empty()) {
    const auto [value, index] = trial.top();
    trial.pop();
    if (state[index] == 2 || value > cost[index]) continue;  // a stale entry
    state[index] = 2;
    largest = std::max(largest, value);
    const int column = static_cast<int>(index % columns);
    const int row = static_cast<int>(index / columns);
    const int neighbours[4][2] = {{column - 1, row}, {column + 1, row}, {column, row - 1},
                                  {column, row + 1}};
    for (const auto& [c, r] : neighbours) {
      if (c < 0 || r < 0 || c >= columns || r >= rows) continue;
      const size_t next = static_cast<size_t>(r) * columns + c;
      if (state[next] == 2 || std::isinf(metre_cost[next])) continue;
      const double candidate = upwind(c, r);
      if (candidate < cost[next]) {
        cost[next] = candidate;
        state[next] = 1;
        trial.push({candidate, next});
      }
    }
  }
  // Inside an obstacle (and anywhere the goal cannot be reached from) the
  // cost is the largest reachable one plus a wall's worth, finite so that
  // the bilinear reading near an obstacle falls steeply instead of breaking.
  const double wall = largest + 10.0 * (1.0 + kClearanceCostFactor);
  std::vector<uint8_t> reachable(cells);
  for (size_t i = 0; i < cells; ++i) {
    reachable[i] = std::isinf(cost[i]) ? 0 : 1;
    if (!reachable[i]) cost[i] = wall;
  }
  // The gradient at each node by central differences (one-sided next to a
  // wall node or the edge), read bilinearly like the cost: the direction of
  // the way is then continuous in the position too (the bilinear cost's own
  // gradient jumps at every cell edge, by up to 0.3 rad behind a disc).
  field->gradient_x_.assign(cells, 0.0);
  field->gradient_y_.assign(cells, 0.0);
  field->gradient_norm_.assign(cells, 0.0);
  const auto difference = [&](size_t index, int dc, int dr, int limit, int position) {
    const size_t before = index - static_cast<size_t>(dc + dr * columns);
    const size_t after = index + static_cast<size_t>(dc + dr * columns);
    const bool has_before = position > 0 && reachable[before];
    const bool has_after = position < limit - 1 && reachable[after];
    if (has_before && has_after) return (cost[after] - cost[before]) / (2.0 * h);
    if (has_after) return (cost[after] - cost[index]) / h;
    if (has_before) return (cost[index] - cost[before]) / h;
    return 0.0;
  };
  for (int row = 0; row < rows; ++row) {
    for (int column = 0; column < columns; ++column) {
      const size_t index = static_cast<size_t>(row) * columns + column;
      if (!reachable[index]) continue;
      field->gradient_x_[index] = difference(index, 1, 0, columns, column);
      field->gradient_y_[index] = difference(index, 0, 1, rows, row);
      field->gradient_norm_[index] =
          std::hypot(field->gradient_x_[index], field->gradient_y_[index]);
    }
  }
  return field;
}

CostToGoField::Reading CostToGoField::Read(const Eigen::Vector2d& position) const {
  if (open_) {
    // No obstacle: the straight way, exactly.
    const Eigen::Vector2d to_goal = goal_center_ - position;
    const double distance = to_goal.norm();
    Reading reading;
    reading.cost = std::max(0.0, distance - goal_radius_);
    reading.direction = distance > 0.0 ? Eigen::Vector2d(to_goal / distance) : Eigen::Vector2d(1.0, 0.0);
    reading.agreement = distance > 0.0 ? 1.0 : 0.0;
    return reading;
  }
  const double h = spacing_;
  const Eigen::Vector2d high = origin_ + h * Eigen::Vector2d(columns_ - 1, rows_ - 1);
  const Eigen::Vector2d inside = position.cwiseMax(origin_).cwiseMin(high);
  const Eigen::Vector2d grid = (inside - origin_) / h;
  const int column = std::min(static_cast<int>(grid(0)), columns_ - 2);
  const int row = std::min(static_cast<int>(grid(1)), rows_ - 2);
  const double u = grid(0) - column;
  const double v = grid(1) - row;
  const double c00 = Node(column, row), c10 = Node(column + 1, row);
  const double c01 = Node(column, row + 1), c11 = Node(column + 1, row + 1);
  Reading reading;
  reading.cost = (1 - u) * (1 - v) * c00 + u * (1 - v) * c10 + (1 - u) * v * c01 + u * v * c11;
  const auto bilinear = [&](const std::vector<double>& node) {
    const size_t i00 = static_cast<size_t>(row) * columns_ + column;
    const size_t i01 = i00 + static_cast<size_t>(columns_);
    return (1 - u) * (1 - v) * node[i00] + u * (1 - v) * node[i00 + 1] + (1 - u) * v * node[i01] +
           u * v * node[i01 + 1];
  };
  const Eigen::Vector2d gradient(bilinear(gradient_x_), bilinear(gradient_y_));
  const Eigen::Vector2d outside = position - inside;
  const double outside_distance = outside.norm();
  reading.cost += outside_distance;
  const double norms = bilinear(gradient_norm_);
  if (outside_distance > 0.0) {
    reading.direction = -outside / outside_distance;
    reading.agreement = 1.0;
  } else if (gradient.squaredNorm() > 0.0) {
    reading.direction = -gradient.normalized();
    reading.agreement = norms > 0.0 ? std::min(1.0, gradient.norm() / norms) : 0.0;
  } else {
    const Eigen::Vector2d to_goal = goal_center_ - position;
    reading.direction = to_goal.squaredNorm() > 0.0 ? Eigen::Vector2d(to_goal.normalized())
                                                    : Eigen::Vector2d(1.0, 0.0);
  }
  return reading;
}

}  // namespace rbplan
