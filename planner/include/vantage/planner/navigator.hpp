#pragma once
// Navigation as one object (what move_base did for the seeds): the costmap of the latest map,
// a global path by A*, replanned when the map changes along it or after a recovery, and the
// local controller following it. Pure: the caller passes maps, poses, scans and times in and
// sends the twist out (/cmd_vel) and the path (/plan).
//
// Planner and follower agree on where the robot can go: the costmap paths are planned on keeps
// the robot's centre at least the follower's robot_radius + safety_margin / 2 from obstacles
// (the width the follower keeps clear beside it; costmap.robot_radius when that is larger),
// and a goal moves to the nearest cell at least robot_radius + safety_margin from obstacles
// (what the follower keeps clear ahead), so the robot neither enters a gap it then refuses to
// drive through nor stops short of a goal for ever.

#include <optional>
#include <string>
#include <string_view>

#include <vantage/base/options_fwd.hpp>
#include <vantage/planner/costmap.hpp>
#include <vantage/planner/global_planner.hpp>
#include <vantage/planner/path_follower.hpp>

namespace vantage::planner {

struct NavigatorOptions {
  CostmapOptions costmap;
  GlobalPlannerOptions planner;
  FollowerOptions follower;
  int max_replans = 20;  ///< replans per goal (map changes, recoveries) before giving up

  /// The parts under "costmap.", "global_planner." and "controller." (the follower), and
  /// max_replans: the navigator component's names.
  static const options::Schema<NavigatorOptions>& schema();
  PlannerResult<void> validate() const;
};

enum class NavigationState {
  kIdle,       ///< no goal
  kActive,     ///< driving to the goal
  kSucceeded,  ///< reached it
  kFailed,     ///< could not (see failure())
};
std::string_view to_string(NavigationState state);

struct NavigatorOutput {
  Twist cmd;
  NavigationState state = NavigationState::kIdle;
  FollowerState follower = FollowerState::kIdle;
  bool path_changed = false;  ///< a new path was planned in this step (publish /plan)
};

class Navigator {
 public:
  static PlannerResult<Navigator> create(const NavigatorOptions& options);
  const NavigatorOptions& options() const { return options_; }

  /// New map: rebuilds the costmap; the path is planned again when the map now blocks it.
  void update_map(const grid::OccupancyGrid& map, Time now);
  /// Drives to `goal` (metres, frame of the map) from `pose`. Needs a map. Returns the state:
  /// kActive with a path, kFailed when no path exists.
  NavigationState set_goal(const Eigen::Vector2d& goal, const Pose2& pose, Time now);
  /// Abandons the goal (Idle).
  void cancel();
  /// One control step.
  NavigatorOutput step(Time now, const Pose2& pose, const PlanarScan* scan,
                       const Pose2& laser_in_base);

  NavigationState state() const { return state_; }
  /// The goal being driven to (or last driven to); empty after cancel().
  const std::optional<Eigen::Vector2d>& goal() const { return goal_; }
  const Path& path() const { return path_; }
  const std::optional<Costmap>& costmap() const { return costmap_; }
  /// Why the last goal failed ("" otherwise).
  const std::string& failure() const { return failure_; }
  int replans() const { return replans_; }
  /// Recoveries (turn in place, back off) spent on the current goal.
  int recoveries() const { return follower_.recoveries(); }

 private:
  Navigator(const NavigatorOptions& options, CostmapBuilder costmaps, GlobalPlanner planner,
            PathFollower follower)
      : options_(options),
        costmaps_(std::move(costmaps)),
        planner_(std::move(planner)),
        follower_(std::move(follower)) {}
  bool replan(const Pose2& pose, Time now, std::string_view why);

  NavigatorOptions options_;
  CostmapBuilder costmaps_;
  GlobalPlanner planner_;
  PathFollower follower_;
  std::optional<Costmap> costmap_;
  std::optional<Eigen::Vector2d> goal_;
  std::optional<Pose2> last_pose_;
  Path path_;
  NavigationState state_ = NavigationState::kIdle;
  std::string failure_;
  int replans_ = 0;
  bool replan_pending_ = false;
  bool path_changed_ = false;
};

}  // namespace vantage::planner
