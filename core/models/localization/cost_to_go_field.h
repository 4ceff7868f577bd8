#ifndef RBPLAN_CORE_MODELS_LOCALIZATION_COST_TO_GO_FIELD_H_
#define RBPLAN_CORE_MODELS_LOCALIZATION_COST_TO_GO_FIELD_H_

// The length of the shortest way from any point of the plane to the goal
// disc around the obstacle discs, on a grid solved once per model by fast
// marching (Sethian's first-order upwind scheme for the eikonal equation
// |∇T| = w). The heuristic leaf value of the localization model reads it
// (docs/ARCHITECTURE.md, Planners: the leaf value).
//
// Why a field and not a polyline guide: the value of a leaf must be one
// continuous function of the position. The tangent-point guide gave, inside
// the clearance zone of a disc, the straight distance to the goal, as if the
// rest of a wall were not there, and went around a whole cluster of grown
// discs from just outside it; so at a narrow gap the value jumped by 10-25
// between neighbouring points, the zone between two discs looked like a short
// way home that no action sequence could take, and the search circled in
// front of it. Here the clearance is a cost, not a wall: travel within
// `clearance` of an obstacle costs up to 1 + kClearanceCostFactor times the
// metre, so a narrow gap is a short but dear way and going around is the
// long cheap one, and every point gets the same kind of answer.

#include <cstdint>
#include <memory>
#include <vector>

#include "Eigen/Core"

namespace rbplan {

struct FieldDisc {
  Eigen::Vector2d center;
  double radius = 0.0;
};

class CostToGoField {
 public:
  // What one metre costs at the surface of an obstacle, over free space's 1
  // (the cost falls off quadratically to 1 at `clearance`).
  static constexpr double kClearanceCostFactor = 3.0;
  // The finest grid step (m), and the bound on the grid's cells that coarsens
  // it for large maps (the solve is O(cells log cells) at model creation).
  static constexpr double kFinestSpacing = 0.1;
  static constexpr int kMaxCells = 160000;

  // The field over the box holding `must_cover` (points: the start, the
  // goal), the goal and every obstacle (grown by the clearance), with
  // `margin` metres around it. Outside the box a point is taken to the box's
  // nearest point in a straight line.
  static std::shared_ptr<const CostToGoField> Build(const FieldDisc& goal,
                                                    const std::vector<FieldDisc>& obstacles,
                                                    double clearance,
                                                    const std::vector<Eigen::Vector2d>& must_cover,
                                                    double margin);

  // What Build's field holds in bytes (its node arrays), without solving it.
  static int64_t Bytes(const FieldDisc& goal, const std::vector<FieldDisc>& obstacles,
                       double clearance, const std::vector<Eigen::Vector2d>& must_cover,
                       double margin);

  struct Reading {
    double cost = 0.0;           // metre-equivalents from the point to the goal disc
    Eigen::Vector2d direction;   // unit: the way the cost falls fastest
    // |interpolated gradient| / interpolated |gradient| of the four nodes:
    // 1 where the ways of the nodes agree, falling to 0 on a ridge where the
    // way home divides (left or right of a disc, through a gap or around),
    // where `direction` is not worth turning to.
    double agreement = 0.0;
  };
  // Bilinear in the grid's nodes: continuous in the position.
  Reading Read(const Eigen::Vector2d& position) const;

  double spacing() const { return spacing_; }
  int columns() const { return columns_; }
  int rows() const { return rows_; }

 private:
  CostToGoField() = default;
  // The grid over the box of Build's arguments: origin_, spacing_, columns_, rows_.
  void Lay(const FieldDisc& goal, const std::vector<FieldDisc>& obstacles, double clearance,
           const std::vector<Eigen::Vector2d>& must_cover, double margin);
  double Node(int column, int row) const { return cost_[static_cast<size_t>(row) * columns_ + column]; }

  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d goal_center_ = Eigen::Vector2d::Zero();
  double goal_radius_ = 0.0;
  bool open_ = false;  // no obstacle: Read is the straight distance, no grid
  double spacing_ = kFinestSpacing;
  int columns_ = 0;
  int rows_ = 0;
  std::vector<double> cost_;  // row-major; inside obstacles: the largest finite cost + a wall
  std::vector<double> gradient_x_, gradient_y_;  // at the nodes (0 inside obstacles)
  std::vector<double> gradient_norm_;
};

}  // namespace rbplan

#endif  // RBPLAN_CORE_MODELS_LOCALIZATION_COST_TO_GO_FIELD_H_
