#pragma once
// The global planner: A* on the costmap, 8-connected, no corner cutting. Entering a cell of cost
// c over a step of length l (metres) costs l * (1 + cost_weight * c / 252); the octile distance
// is the (admissible) heuristic, so paths are optimal for that cost.

#include <optional>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include <vantage/base/options_fwd.hpp>
#include <vantage/planner/costmap.hpp>

namespace vantage::planner {

struct GlobalPlannerOptions {
  double cost_weight = 3.0;      ///< how much inflation costs lengthen a step (0 = pure length)
  double goal_tolerance = 0.5;   ///< metres; an impassable goal moves to a passable cell this near
  double escape_distance = 1.0;  ///< metres; an impassable start leaves through non-lethal cells

  static const options::Schema<GlobalPlannerOptions>& schema();
  PlannerResult<void> validate() const;
};

/// A path of cells, start first, and its cost (the A* objective) and length (metres).
struct CellPath {
  std::vector<grid::CellIndex> cells;
  double cost = 0.0;
  double length = 0.0;
};

/// A* between two passable cells; empty when the goal cannot be reached.
std::optional<CellPath> astar(const Costmap& costmap, grid::CellIndex start, grid::CellIndex goal,
                              double cost_weight);

/// Cost of entering a cell of cost `cell_cost` over a step of `length` metres.
inline double step_cost(double length, std::uint8_t cell_cost, double cost_weight) {
  return length * (1.0 + cost_weight * cell_cost / static_cast<double>(kMaxFreeCost));
}

enum class PlanStatus {
  kOk,
  kStartOutside,  ///< the start is off the map
  kStartBlocked,  ///< no passable cell within escape_distance of the start
  kGoalBlocked,   ///< no passable cell within goal_tolerance of the goal (or off the map)
  kNoPath,        ///< start and goal are in different passable regions
};
std::string_view to_string(PlanStatus status);

struct Path {
  PlanStatus status = PlanStatus::kNoPath;
  std::vector<grid::CellIndex> cells;
  std::vector<Eigen::Vector2d> points;  ///< cell centres, metres; the exact start first
  double cost = 0.0;
  double length = 0.0;  ///< metres
  bool ok() const { return status == PlanStatus::kOk; }
};

class GlobalPlanner {
 public:
  static PlannerResult<GlobalPlanner> create(const GlobalPlannerOptions& options);
  const GlobalPlannerOptions& options() const { return options_; }

  /// A path from `start` to `goal` (metres), moving an impassable start or goal first. A goal
  /// whose cell costs more than `goal_max_cost` moves to the nearest cell within
  /// goal_tolerance that costs no more (where the robot can stop with the clearance that cost
  /// stands for); when there is none, to the nearest passable cell.
  Path plan(const Costmap& costmap, const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
            std::uint8_t goal_max_cost = kMaxFreeCost) const;

 private:
  explicit GlobalPlanner(const GlobalPlannerOptions& options) : options_(options) {}
  GlobalPlannerOptions options_;
};

/// True when a cell of `path` from index `from` on is no longer passable in `costmap` (the map
/// changed along the path: replan).
bool path_blocked(const Costmap& costmap, const Path& path, std::size_t from = 0);

}  // namespace vantage::planner
