#pragma once
// The seed paper's "near frontier" baseline: frontiers (free cells next to unknown space) found
// by wavefront frontier detection (Keidar & Kaminka: a breadth-first search over the free space
// reachable from the robot, and a second search along each frontier it meets), frontiers
// shorter than a minimum dropped, and the goal is the frontier the robot reaches by the
// shortest path. (The seed takes the centroid nearest in Euclidean distance to the last capture
// point; behind a wall that sends the robot around the building and back.)
//
// Cell classes of the flattened grid: free when 0 <= value <= free_threshold, occupied when
// value >= occupied_threshold, unknown otherwise (-1 and the undecided middle).

#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include <vantage/base/options_fwd.hpp>
#include <vantage/grid/occupancy_grid.hpp>
#include <vantage/planner/goal_selector.hpp>

namespace vantage::planner {

struct FrontierOptions {
  int free_threshold = 25;
  int occupied_threshold = 65;
  double obstacle_inflation = 0.3;    ///< metres; the search keeps this far from occupied cells
  double min_frontier_length = 0.75;  ///< metres (cells x resolution); shorter ones are dropped
  /// Metres: the goal is the reached cell nearest the frontier's centroid that is at least this
  /// far from it (a depth camera sees nothing nearer than its depth_min); 0 = the nearest.
  double view_distance = 0.0;
  /// Metres the goal keeps from every cell not known free (the robot's radius: a wall the
  /// camera was too near to see is not in the map). Set from PlannerCommon.
  double clearance = 0.0;
  ExclusionOptions exclusion;

  PlannerResult<void> validate() const;
  /// Names, ranges, units and descriptions of the options above (parameters of a planner).
  static const options::Schema<FrontierOptions>& schema();
};

struct Frontier {
  std::vector<grid::CellIndex> cells;  ///< free cells with an unknown 4-neighbour, connected
  Eigen::Vector2d centroid{0.0, 0.0};  ///< metres
  double length = 0.0;                 ///< metres
  /// A cell of the searched free space next to the frontier, nearest the centroid: where the
  /// robot goes to look at it.
  grid::CellIndex goal;
};

/// Frontiers reachable from `start` (metres), in the order the wavefront meets them. Frontiers
/// shorter than min_frontier_length are dropped. Empty when `start` is not in or next to the
/// searchable free space.
std::vector<Frontier> detect_frontiers(const grid::OccupancyGrid& map, const Eigen::Vector2d& start,
                                       const FrontierOptions& options);

class FrontierGoalSelector final : public GoalSelector {
 public:
  static PlannerResult<std::unique_ptr<FrontierGoalSelector>> create(
      const FrontierOptions& options);

  std::string_view name() const override { return "frontier"; }
  /// Candidates are the frontiers (gain = length in metres); the score prefers the one whose
  /// goal cell the robot reaches by the shortest path: score = -travel. No frontier left:
  /// outcome kNoCandidates (the map is complete).
  PlannerResult<GoalDecision> select(const PlanningRequest& request) override;

 private:
  explicit FrontierGoalSelector(const FrontierOptions& options) : options_(options) {}
  FrontierOptions options_;
};

}  // namespace vantage::planner
