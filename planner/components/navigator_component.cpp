// vantage::planner::NavigatorNode: navigation as a component (what move_base was for the seeds).
//
// Goals: service ~/navigate_to (vantage_msgs/srv/NavigateTo, answers accepted/refused with a
// goal id) and topic goal_pose (geometry_msgs/PoseStamped, as RViz sends it); ~/cancel
// (vantage_msgs/srv/CancelNavigation). Inputs: the map (nav_msgs/OccupancyGrid on map_topic,
// latched; default angle_grid/flat), the latest scan (scan) and the robot pose from TF (map <-
// odom <- base_link). Outputs: cmd_vel (geometry_msgs/Twist) at control_rate while a goal is
// under way and until the robot has braked to a stop afterwards, never while idle (so that
// another node, the panorama capture, may own cmd_vel then); plan (nav_msgs/Path) whenever a
// path is planned; ~/status (vantage_msgs/NavigationStatus, latched) on every change and at
// status_rate while driving. A terminal status (succeeded, failed, idle after a cancel) is
// published once the robot stands still.

#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>

#include <vantage/component.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/convert/laser_scan.hpp>
#include <vantage/convert/occupancy_grid.hpp>
#include <vantage/planner/navigator.hpp>
#include <vantage/tf/transform_buffer.hpp>
#include <vantage/tf/transform_listener.hpp>

#include "parameter_helpers.hpp"
#include "robot_pose.hpp"
#include <geometry_msgs/msg/pose_stamped.hpp>
#include <geometry_msgs/msg/twist.hpp>
#include <nav_msgs/msg/occupancy_grid.hpp>
#include <nav_msgs/msg/path.hpp>
#include <sensor_msgs/msg/laser_scan.hpp>
#include <vantage_msgs/msg/navigation_status.hpp>
#include <vantage_msgs/srv/cancel_navigation.hpp>
#include <vantage_msgs/srv/navigate_to.hpp>

namespace vantage::planner {

class NavigatorNode : public Node {
 public:
  explicit NavigatorNode(const NodeOptions& options);

 private:
  enum class Phase {
    kIdle,      ///< no goal: silent on cmd_vel
    kActive,    ///< driving to the goal
    kStopping,  ///< the goal ended (or was canceled): braking, then the terminal status
  };

  bool declare_options();
  void on_map(const nav_msgs::msg::OccupancyGrid& msg);
  void on_scan(const sensor_msgs::msg::LaserScan& msg);
  void on_goal_pose(const geometry_msgs::msg::PoseStamped& msg);
  void on_navigate(const vantage_msgs::srv::NavigateTo::Request& request,
                   vantage_msgs::srv::NavigateTo::Response& response);
  void on_cancel(const vantage_msgs::srv::CancelNavigation::Request& request,
                 vantage_msgs::srv::CancelNavigation::Response& response);
  /// Takes a goal; returns "" when it was accepted, else why not. A goal refused for want of a
  /// map, a pose or a frame changes nothing; one without a path replaces the goal under way and
  /// fails (status failed).
  std::string start_goal(std::uint64_t id, const geometry_msgs::msg::PoseStamped& goal);
  void control();
  void begin_stopping(std::string state, std::string reason);
  void publish_cmd(const Twist& cmd);
  void publish_plan();
  void publish_status();
  std::optional<Pose2> robot_pose(std::string* why);

  std::string map_frame_;
  components::RobotFrames frames_;
  double control_period_ = 0.05;
  double status_period_ = 0.5;
  double stop_speed_ = 0.01;

  std::optional<Navigator> navigator_;
  std::unique_ptr<tf::TransformBuffer> buffer_;
  std::unique_ptr<tf::TransformListener> listener_;
  std::optional<PlanarScan> scan_;
  std::string scan_frame_;
  bool have_map_ = false;

  Phase phase_ = Phase::kIdle;
  std::uint64_t next_goal_id_ = 1;
  std::uint64_t goal_id_ = 0;
  std::optional<Eigen::Vector2d> goal_;
  std::string state_ = "idle";
  std::string detail_ = "idle";
  std::string reason_;
  std::string terminal_state_, terminal_reason_;
  std::optional<Pose2> last_pose_;
  Twist last_cmd_;
  Time last_status_{};
  std::string pose_problem_;

  std::shared_ptr<Publisher<geometry_msgs::msg::Twist>> cmd_pub_;
  std::shared_ptr<Publisher<nav_msgs::msg::Path>> plan_pub_;
  std::shared_ptr<Publisher<vantage_msgs::msg::NavigationStatus>> status_pub_;
  std::shared_ptr<Subscription<nav_msgs::msg::OccupancyGrid>> map_sub_;
  std::shared_ptr<Subscription<sensor_msgs::msg::LaserScan>> scan_sub_;
  std::shared_ptr<Subscription<geometry_msgs::msg::PoseStamped>> goal_sub_;
  std::shared_ptr<ServiceServer<vantage_msgs::srv::NavigateTo>> navigate_srv_;
  std::shared_ptr<ServiceServer<vantage_msgs::srv::CancelNavigation>> cancel_srv_;
  std::shared_ptr<Timer> timer_;
};

NavigatorNode::NavigatorNode(const NodeOptions& options) : Node("navigator", options) {
  if (!declare_options()) return;
  const std::string map_topic = components::declare_string(
      *this, "map_topic", "angle_grid/flat",
      "Occupancy grid to plan on (nav_msgs/OccupancyGrid, latched), e.g. angle_grid/flat or map");
  const std::string scan_topic =
      components::declare_string(*this, "scan_topic", "scan", "Laser scan for obstacles");
  const std::string cmd_topic =
      components::declare_string(*this, "cmd_vel_topic", "cmd_vel", "Velocity commands out");
  const std::string plan_topic =
      components::declare_string(*this, "plan_topic", "plan", "Planned path out (nav_msgs/Path)");
  const std::string goal_topic = components::declare_string(
      *this, "goal_topic", "goal_pose", "Goals as geometry_msgs/PoseStamped (\"\" = none)");
  const std::string status_topic = components::declare_string(*this, "status_topic", "~/status",
                                                              "Navigation status out (latched)");
  if (!configuration_errors().empty()) return;

  buffer_ = std::make_unique<tf::TransformBuffer>();
  listener_ = std::make_unique<tf::TransformListener>(*this, *buffer_);
  cmd_pub_ = create_publisher<geometry_msgs::msg::Twist>(cmd_topic);
  plan_pub_ = create_publisher<nav_msgs::msg::Path>(plan_topic);
  status_pub_ = create_publisher<vantage_msgs::msg::NavigationStatus>(status_topic, QoS::latched());
  map_sub_ = create_subscription<nav_msgs::msg::OccupancyGrid>(
      map_topic, QoS::latched(), [this](const nav_msgs::msg::OccupancyGrid& m) { on_map(m); });
  scan_sub_ = create_subscription<sensor_msgs::msg::LaserScan>(
      scan_topic, QoS::sensor_data(), [this](const sensor_msgs::msg::LaserScan& m) { on_scan(m); });
  if (!goal_topic.empty()) {
    goal_sub_ = create_subscription<geometry_msgs::msg::PoseStamped>(
        goal_topic, QoS::default_qos(),
        [this](const geometry_msgs::msg::PoseStamped& m) { on_goal_pose(m); });
  }
  navigate_srv_ = create_service<vantage_msgs::srv::NavigateTo>(
      "~/navigate_to", [this](const auto& req, auto& resp) { on_navigate(req, resp); });
  cancel_srv_ = create_service<vantage_msgs::srv::CancelNavigation>(
      "~/cancel", [this](const auto& req, auto& resp) { on_cancel(req, resp); });
  timer_ = create_timer(from_seconds(control_period_), [this] { control(); });
  publish_status();
  logger().info("navigator ready: map on {}, scan on {}, pose {} <- {}{}", map_sub_->topic(),
                scan_sub_->topic(), frames_.map, frames_.base,
                frames_.odom.empty() ? "" : fmt::format(" via {}", frames_.odom));
}

bool NavigatorNode::declare_options() {
  using components::declare_bool;
  using components::declare_double;
  using components::declare_int;
  using components::declare_string;
  NavigatorOptions o;
  frames_.map = declare_string(*this, "map_frame", "map", "Frame of the map, goals and the plan");
  frames_.odom = declare_string(*this, "odom_frame", "odom",
                                "Odometry frame between map and base (\"\" = none)");
  frames_.base = declare_string(*this, "base_frame", "base_link", "Frame of the robot");
  frames_.timeout = declare_double(*this, "pose_timeout", 1.0, 0.01, 60.0,
                                   "Seconds after which a transform is too old to drive on");
  map_frame_ = frames_.map;
  const double control_rate =
      declare_double(*this, "control_rate", 20.0, 1.0, 200.0, "Hz of cmd_vel while driving");
  const double status_rate =
      declare_double(*this, "status_rate", 2.0, 0.1, 100.0, "Hz of status messages while driving");
  control_period_ = 1.0 / control_rate;
  status_period_ = 1.0 / status_rate;
  const double robot_radius =
      declare_double(*this, "robot_radius", 0.2, 0.0, 5.0, "Radius of the robot's disc, metres");
  o.costmap.robot_radius = robot_radius;
  o.follower.robot_radius = robot_radius;
  o.costmap.free_threshold = declare_int(*this, "costmap.free_threshold", 25, 0, 100,
                                         "Map values 0..this are free (percent)");
  o.costmap.occupied_threshold = declare_int(*this, "costmap.occupied_threshold", 65, 0, 100,
                                             "Map values this..100 are obstacles (percent)");
  o.costmap.unknown =
      declare_bool(*this, "costmap.unknown_is_obstacle", true, "Never plan through unknown cells")
          ? UnknownSpace::kObstacle
          : UnknownSpace::kFree;
  o.costmap.inflation_radius =
      declare_double(*this, "costmap.inflation_radius", 0.55, 0.0, 20.0,
                     "Metres from an obstacle at which the inflation cost reaches 0");
  o.costmap.cost_scaling = declare_double(*this, "costmap.cost_scaling", 5.0, 0.0, 1000.0,
                                          "1/m decay of the inflation cost");
  o.planner.cost_weight = declare_double(*this, "global_planner.cost_weight", 3.0, 0.0, 1000.0,
                                         "How much inflation cost lengthens a step");
  o.planner.goal_tolerance =
      declare_double(*this, "global_planner.goal_tolerance", 0.5, 0.0, 10.0,
                     "Metres an impassable goal may move to a passable cell");
  o.planner.escape_distance =
      declare_double(*this, "global_planner.escape_distance", 1.0, 0.0, 10.0,
                     "Metres an impassable start may leave through non-lethal cells");
  FollowerOptions& f = o.follower;
  f.max_linear = declare_double(*this, "controller.max_linear", f.max_linear, 0.01, 5.0,
                                "Forward speed limit, m/s");
  f.max_angular = declare_double(*this, "controller.max_angular", f.max_angular, 0.01, 10.0,
                                 "Turn rate limit, rad/s");
  f.max_linear_accel = declare_double(*this, "controller.max_linear_accel", f.max_linear_accel,
                                      0.01, 20.0, "Linear acceleration limit, m/s^2");
  f.max_angular_accel = declare_double(*this, "controller.max_angular_accel", f.max_angular_accel,
                                       0.01, 50.0, "Angular acceleration limit, rad/s^2");
  f.lookahead = declare_double(*this, "controller.lookahead", f.lookahead, 0.05, 10.0,
                               "Pure-pursuit look-ahead along the path, metres");
  f.heading_gain = declare_double(*this, "controller.heading_gain", f.heading_gain, 0.01, 100.0,
                                  "rad/s of turn per rad of heading error");
  f.rotate_in_place = declare_double(*this, "controller.rotate_in_place", f.rotate_in_place, 0.01,
                                     3.15, "Heading errors above this turn on the spot, rad");
  f.goal_tolerance = declare_double(*this, "controller.goal_tolerance", f.goal_tolerance, 0.01, 5.0,
                                    "Metres from the goal that count as arrived");
  f.safety_margin = declare_double(*this, "controller.safety_margin", f.safety_margin, 0.0, 2.0,
                                   "Metres kept between the robot and what the scan sees");
  f.blocked_timeout = declare_double(*this, "controller.blocked_timeout", f.blocked_timeout, 0.0,
                                     600.0, "Seconds blocked before a recovery");
  f.recovery_rotation = declare_double(*this, "controller.recovery_rotation", f.recovery_rotation,
                                       0.0, 12.57, "Radians turned in place by a recovery");
  f.backoff_distance = declare_double(*this, "controller.backoff_distance", f.backoff_distance, 0.0,
                                      5.0, "Metres reversed by a recovery");
  f.backoff_speed = declare_double(*this, "controller.backoff_speed", f.backoff_speed, 0.01, 2.0,
                                   "Reversing speed of a recovery, m/s");
  f.max_recoveries = declare_int(*this, "controller.max_recoveries", f.max_recoveries, 0, 100,
                                 "Recoveries before the goal fails");
  f.progress_distance =
      declare_double(*this, "controller.progress_distance", f.progress_distance, 0.01, 100.0,
                     "Metres the robot must gain towards the goal ...");
  f.progress_timeout = declare_double(*this, "controller.progress_timeout", f.progress_timeout, 0.1,
                                      3600.0, "... within this many seconds, or it recovers");
  f.scan_timeout = declare_double(*this, "controller.scan_timeout", f.scan_timeout, 0.01, 60.0,
                                  "Seconds after which the robot stops for want of a scan");
  o.max_replans = declare_int(*this, "max_replans", o.max_replans, 0, 100000,
                              "Replans per goal (map changes, recoveries) before it fails");
  stop_speed_ = 0.5 * std::min(f.max_linear_accel, f.max_angular_accel) * control_period_;
  auto navigator = Navigator::create(o);
  if (!navigator) {
    report_configuration_error(navigator.error().message);
    return false;
  }
  navigator_.emplace(std::move(*navigator));
  return configuration_errors().empty();
}

void NavigatorNode::on_map(const nav_msgs::msg::OccupancyGrid& msg) {
  if (!msg.header().frame_id().empty() && msg.header().frame_id() != map_frame_) {
    logger().warn("map in frame '{}' ignored: the navigator plans in '{}'", msg.header().frame_id(),
                  map_frame_);
    return;
  }
  auto map = convert::from_message(msg);
  if (!map) {
    logger().warn("map ignored: {}", map.error().message);
    return;
  }
  const bool first = !have_map_;
  navigator_->update_map(*map, now());
  have_map_ = true;
  if (first) {
    logger().info("first map: {}x{} cells of {} m", map->geometry.width, map->geometry.height,
                  map->geometry.resolution);
  }
}

void NavigatorNode::on_scan(const sensor_msgs::msg::LaserScan& msg) {
  scan_ = convert::from_message(msg);
  scan_frame_ = msg.header().frame_id();
}

std::optional<Pose2> NavigatorNode::robot_pose(std::string* why) {
  auto pose = components::lookup_robot_pose(*buffer_, frames_, now());
  if (!pose) {
    if (why != nullptr) *why = pose.error();
    return std::nullopt;
  }
  return *pose;
}

std::string NavigatorNode::start_goal(std::uint64_t id,
                                      const geometry_msgs::msg::PoseStamped& goal) {
  const std::string& frame = goal.header().frame_id();
  Pose2 target = convert::to_pose2(goal.pose());
  if (!frame.empty() && frame != map_frame_) {
    auto t = buffer_->lookup_pose2(map_frame_, frame, Time());
    if (!t) return fmt::format("goal in frame '{}': {}", frame, t.error().message);
    target = *t * target;
  }
  if (!std::isfinite(target.x) || !std::isfinite(target.y)) return "goal is not finite";
  if (!have_map_) return "no map yet";
  std::string why;
  const auto pose = robot_pose(&why);
  if (!pose) return fmt::format("no robot pose: {}", why);
  // A goal under way is replaced; the new one starts from the current velocity.
  goal_id_ = id;
  goal_ = target.translation();
  reason_.clear();
  last_pose_ = pose;
  const NavigationState s = navigator_->set_goal(target.translation(), *pose, now());
  if (s == NavigationState::kFailed) {
    const std::string failure = navigator_->failure();
    if (phase_ == Phase::kIdle) {
      // Nothing was moving: the failure is final at once.
      state_ = "failed";
      detail_ = "idle";
      reason_ = failure;
      publish_status();
    } else {
      begin_stopping("failed", failure);
    }
    return failure;
  }
  phase_ = Phase::kActive;
  state_ = "following";
  detail_ = "following";
  publish_plan();
  publish_status();
  logger().info("goal {} ({:.2f}, {:.2f}): path of {:.2f} m", id, target.x, target.y,
                navigator_->path().length);
  return "";
}

void NavigatorNode::on_navigate(const vantage_msgs::srv::NavigateTo::Request& request,
                                vantage_msgs::srv::NavigateTo::Response& response) {
  const std::uint64_t id = next_goal_id_++;
  const std::string refused = start_goal(id, request.goal());
  response.goal_id(id);
  response.accepted(refused.empty());
  response.message(refused.empty() ? "accepted" : refused);
  if (!refused.empty()) logger().warn("goal {} refused: {}", id, refused);
}

void NavigatorNode::on_goal_pose(const geometry_msgs::msg::PoseStamped& msg) {
  const std::uint64_t id = next_goal_id_++;
  const std::string refused = start_goal(id, msg);
  if (!refused.empty())
    logger().warn("goal {} from {} refused: {}", id, goal_sub_->topic(), refused);
}

void NavigatorNode::on_cancel(const vantage_msgs::srv::CancelNavigation::Request& request,
                              vantage_msgs::srv::CancelNavigation::Response& response) {
  if (phase_ != Phase::kActive || (request.goal_id() != 0 && request.goal_id() != goal_id_)) {
    response.canceled(false);
    response.message(phase_ == Phase::kActive ? fmt::format("goal {} is not under way (goal {} is)",
                                                            request.goal_id(), goal_id_)
                                              : std::string("no goal under way"));
    return;
  }
  navigator_->cancel();
  begin_stopping("idle", "canceled");
  response.canceled(true);
  response.message(fmt::format("goal {} canceled", goal_id_));
  logger().info("goal {} canceled", goal_id_);
}

void NavigatorNode::begin_stopping(std::string state, std::string reason) {
  phase_ = Phase::kStopping;
  terminal_state_ = std::move(state);
  terminal_reason_ = std::move(reason);
  state_ = "stopping";
  detail_ = "stopping";
}

void NavigatorNode::control() {
  if (phase_ == Phase::kIdle) return;
  const Time t = now();
  std::string why;
  const auto pose = robot_pose(&why);
  if (!pose) {
    // Cannot see where the robot is: stand still until the transforms come back.
    if (why != pose_problem_) logger().warn("holding still: {}", why);
    pose_problem_ = why;
    detail_ = "waiting_for_pose";
    last_cmd_ = {};
    publish_cmd(last_cmd_);
    if (phase_ == Phase::kStopping) {
      phase_ = Phase::kIdle;
      state_ = terminal_state_;
      reason_ = terminal_reason_;
      detail_ = "idle";
      publish_status();
    }
    return;
  }
  pose_problem_.clear();
  last_pose_ = pose;
  Pose2 laser_in_base;
  const PlanarScan* scan = nullptr;
  if (scan_) {
    auto mount = buffer_->lookup_pose2(frames_.base, scan_frame_, Time());
    if (mount) {
      laser_in_base = *mount;
      scan = &*scan_;
    } else if (why != mount.error().message) {
      logger().warn("scan ignored: {}", mount.error().message);
    }
  }
  const NavigatorOutput out = navigator_->step(t, *pose, scan, laser_in_base);
  if (out.path_changed) publish_plan();
  last_cmd_ = out.cmd;
  if (phase_ == Phase::kActive) {
    if (out.state == NavigationState::kSucceeded) {
      logger().info("goal {} reached at ({:.2f}, {:.2f})", goal_id_, pose->x, pose->y);
      begin_stopping("succeeded", "");
    } else if (out.state == NavigationState::kFailed) {
      logger().warn("goal {} failed: {}", goal_id_, navigator_->failure());
      begin_stopping("failed", navigator_->failure());
    } else {
      const bool recovering =
          out.follower == FollowerState::kRotating || out.follower == FollowerState::kBackingOff;
      const std::string state = recovering ? "recovering" : "following";
      const std::string detail(to_string(out.follower));
      if (state != state_ || detail != detail_) {
        if (recovering && state_ != "recovering") {
          logger().warn("goal {}: blocked, recovering ({})", goal_id_, detail);
        }
        state_ = state;
        detail_ = detail;
        publish_status();
      }
    }
  }
  if (phase_ == Phase::kStopping && std::abs(out.cmd.linear) < stop_speed_ &&
      std::abs(out.cmd.angular) < stop_speed_) {
    last_cmd_ = {};
    publish_cmd(last_cmd_);
    phase_ = Phase::kIdle;
    state_ = terminal_state_;
    reason_ = terminal_reason_;
    detail_ = "idle";
    publish_status();
    return;
  }
  publish_cmd(out.cmd);
  if (to_seconds(t - last_status_) >= status_period_ - 1e-9) publish_status();
}

void NavigatorNode::publish_cmd(const Twist& cmd) {
  geometry_msgs::msg::Twist m;
  m.linear().x(cmd.linear);
  m.angular().z(cmd.angular);
  cmd_pub_->publish(std::move(m));
}

void NavigatorNode::publish_plan() {
  const Path& path = navigator_->path();
  nav_msgs::msg::Path m;
  const Time t = now();
  m.header().stamp(convert::to_time_msg(t));
  m.header().frame_id(map_frame_);
  for (std::size_t k = 0; k < path.points.size(); ++k) {
    const Eigen::Vector2d& p = path.points[k];
    const Eigen::Vector2d d = k + 1 < path.points.size() ? Eigen::Vector2d(path.points[k + 1] - p)
                              : k > 0                    ? Eigen::Vector2d(p - path.points[k - 1])
                                                         : Eigen::Vector2d(1.0, 0.0);
    geometry_msgs::msg::PoseStamped ps;
    ps.header(m.header());
    ps.pose(convert::to_pose_msg(Pose2{p.x(), p.y(), std::atan2(d.y(), d.x())}));
    m.poses().push_back(std::move(ps));
  }
  plan_pub_->publish(std::move(m));
}

void NavigatorNode::publish_status() {
  const Time t = now();
  last_status_ = t;
  vantage_msgs::msg::NavigationStatus m;
  m.header().stamp(convert::to_time_msg(t));
  m.header().frame_id(map_frame_);
  m.goal_id(goal_id_);
  m.state(state_);
  m.detail(detail_);
  m.reason(reason_);
  if (goal_) m.goal(convert::to_pose_msg(Pose2{goal_->x(), goal_->y(), 0.0}));
  if (last_pose_) m.robot(convert::to_pose_msg(*last_pose_));
  double remaining = 0.0;
  const Path& path = navigator_->path();
  if (phase_ == Phase::kActive && last_pose_ && !path.points.empty()) {
    // Straight to the nearest path point, then along the path.
    std::size_t nearest = 0;
    double best = 1e300;
    for (std::size_t k = 0; k < path.points.size(); ++k) {
      const double d = (path.points[k] - last_pose_->translation()).squaredNorm();
      if (d < best) {
        best = d;
        nearest = k;
      }
    }
    remaining = std::sqrt(best);
    for (std::size_t k = nearest + 1; k < path.points.size(); ++k) {
      remaining += (path.points[k] - path.points[k - 1]).norm();
    }
  }
  m.distance_remaining(remaining);
  m.replans(static_cast<std::uint32_t>(navigator_->replans()));
  m.recoveries(static_cast<std::uint32_t>(navigator_->recoveries()));
  status_pub_->publish(std::move(m));
}

}  // namespace vantage::planner

VANTAGE_REGISTER_COMPONENT(vantage::planner::NavigatorNode)
