#pragma once
// The local controller: follows a path (pure pursuit on a look-ahead point) with velocity and
// acceleration limits, stops for obstacles in the latest scan, recovers (rotate in place, then
// back off) and reports its state. Inputs: pose in the path's frame (`map`), the latest scan with
// the laser's pose in `base_link`, and the time; output: a twist in `base_link` (x forward, yaw
// rate counter-clockwise), what /cmd_vel carries.

#include <optional>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include <vantage/base/options_fwd.hpp>
#include <vantage/base/planar_scan.hpp>
#include <vantage/base/pose2.hpp>
#include <vantage/base/time.hpp>
#include <vantage/planner/planner_error.hpp>

namespace vantage::planner {

struct Twist {
  double linear = 0.0;   ///< m/s along x of base_link
  double angular = 0.0;  ///< rad/s about z
};

struct FollowerOptions {
  double max_linear = 0.5;         ///< m/s
  double max_angular = 1.5;        ///< rad/s
  double max_linear_accel = 0.5;   ///< m/s^2
  double max_angular_accel = 3.0;  ///< rad/s^2
  double lookahead = 0.5;          ///< metres along the path
  double heading_gain = 2.0;       ///< rad/s per rad of heading error
  double rotate_in_place = 0.8;    ///< rad; larger heading errors turn on the spot
  double goal_tolerance = 0.15;    ///< metres
  double robot_radius = 0.2;       ///< metres
  double safety_margin = 0.1;      ///< metres kept between the robot and what the scan sees
  double blocked_timeout = 2.0;    ///< s blocked before recovering
  double recovery_rotation = 6.283185307179586;  ///< rad turned in place by a recovery
  double backoff_distance = 0.3;                 ///< metres reversed by a recovery
  double backoff_speed = 0.1;                    ///< m/s
  int max_recoveries = 3;                        ///< recoveries before failing
  double progress_distance = 0.2;  ///< metres the robot must gain towards the goal ...
  double progress_timeout = 20.0;  ///< ... within this many seconds, or it recovers
  double scan_timeout = 1.0;       ///< s; an older scan stops the robot (cannot see)

  static const options::Schema<FollowerOptions>& schema();
  PlannerResult<void> validate() const;
};

enum class FollowerState {
  kIdle,        ///< no path
  kFollowing,   ///< driving along the path
  kBlocked,     ///< stopped: an obstacle ahead (or no recent scan)
  kRotating,    ///< recovery, turning in place
  kBackingOff,  ///< recovery, reversing
  kSucceeded,   ///< at the goal
  kFailed,      ///< recoveries exhausted
};
std::string_view to_string(FollowerState state);

struct FollowerOutput {
  Twist cmd;
  FollowerState state = FollowerState::kIdle;
  /// Set once after a recovery: the path should be planned again from here.
  bool replan = false;
};

class PathFollower {
 public:
  static PlannerResult<PathFollower> create(const FollowerOptions& options);
  const FollowerOptions& options() const { return options_; }

  /// Starts following `points` (metres, at least one; the last is the goal); keeps the current
  /// velocity, so a new path mid-motion does not jerk. Resets recoveries unless `keep_recoveries`.
  void set_path(std::vector<Eigen::Vector2d> points, Time now, bool keep_recoveries = false);
  /// Stops: the next update commands zero velocity (within the deceleration limits) and Idle.
  void clear();

  /// One control step. `scan` may be null (no scan yet).
  FollowerOutput update(Time now, const Pose2& pose, const PlanarScan* scan,
                        const Pose2& laser_in_base);

  FollowerState state() const { return state_; }
  int recoveries() const { return recoveries_; }
  /// Index of the path point nearest the robot so far.
  std::size_t progress_index() const { return closest_; }

 private:
  explicit PathFollower(const FollowerOptions& options) : options_(options) {}
  /// Free distance ahead (+x) within the robot's width, and whether anything is within the
  /// robot's radius plus the margin behind it.
  struct Clearance {
    double ahead = 1e9;
    bool behind_clear = true;
  };
  Clearance clearance(const PlanarScan& scan, const Pose2& laser_in_base) const;
  Twist limit(Twist target, double dt) const;

  FollowerOptions options_;
  std::vector<Eigen::Vector2d> path_;
  FollowerState state_ = FollowerState::kIdle;
  std::size_t closest_ = 0;
  Twist last_{};
  std::optional<Time> last_time_;
  Time blocked_since_{};
  Time progress_time_{};
  double progress_best_ = 0.0;  ///< smallest distance to the goal so far
  int recoveries_ = 0;
  double rotated_ = 0.0;
  double last_yaw_ = 0.0;
  Eigen::Vector2d backoff_start_{0.0, 0.0};
};

}  // namespace vantage::planner
