#pragma once
// The seed paper's third method, teleoperation, as a planner: a person who knows the building
// drives a route through all of it and the camera records at regular intervals. Here the route
// is derived from the building's own map (not from what the robot has seen): the skeleton of
// its free space, covered by waypoints `spacing` metres apart; each decision goes to the
// unvisited waypoint nearest by path on that map, where a panorama is taken (so the camera
// faces all the scene geometry around each waypoint). The route is done when every waypoint
// is visited (within the shared revisit_radius of a capture) or excluded.
// Positions in metres, frame `map` (the building map's frame).

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <vantage/base/options_fwd.hpp>
#include <vantage/grid/occupancy_grid.hpp>
#include <vantage/planner/goal_selector.hpp>
#include <vantage/planner/skeleton.hpp>

namespace vantage::planner {

struct TeleopOptions {
  /// The building's map (map_server YAML); required.
  std::string world_map;
  double spacing = 3.0;  ///< metres between waypoints along the route
  SkeletonOptions skeleton;
  ExclusionOptions exclusion;

  PlannerResult<void> validate() const;
  /// world_map, spacing and the skeleton's free_threshold and min_branch_length (clearance and
  /// exclusion come from PlannerCommon).
  static const options::Schema<TeleopOptions>& schema();
};

/// Waypoints covering the skeleton of `map`'s free region around `start`: skeleton cells in
/// breadth-first order from the start, each taken when it is at least `spacing` from every
/// waypoint taken before (so every skeleton cell lies within `spacing` of one).
std::vector<Eigen::Vector2d> route_waypoints(const Skeleton& skeleton, double spacing);

class TeleopGoalSelector final : public GoalSelector {
 public:
  /// Reads the map of options.world_map; kInvalidOptions naming the file when it cannot.
  static PlannerResult<std::unique_ptr<TeleopGoalSelector>> create(const TeleopOptions& options);
  /// With the building's map given (tests, tools).
  static PlannerResult<std::unique_ptr<TeleopGoalSelector>> create(const TeleopOptions& options,
                                                                   grid::OccupancyGrid map);

  std::string_view name() const override { return "teleop"; }
  /// Candidates are the route's waypoints (gain 1); the nearest by path on the building's map
  /// that is eligible is the goal (score = -travel), those in free space of the request's map
  /// (what the robot has mapped) before those beyond it; a waypoint beyond it is approached by
  /// the cell where the path to it leaves the mapped free space. The waypoints are laid out on the first
  /// call, from the robot's position then. Every waypoint visited or excluded: outcome
  /// information_exhausted ("route complete").
  PlannerResult<GoalDecision> select(const PlanningRequest& request) override;

  const std::vector<Eigen::Vector2d>& waypoints() const { return waypoints_; }

 private:
  TeleopGoalSelector(const TeleopOptions& options, grid::OccupancyGrid map,
                     SkeletonBuilder builder);

  TeleopOptions options_;
  grid::OccupancyGrid map_;
  SkeletonBuilder builder_;
  Skeleton skeleton_;
  std::vector<Eigen::Vector2d> waypoints_;
};

}  // namespace vantage::planner
