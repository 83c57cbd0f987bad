// vantage::planner::NavigatorNode: navigation as a component (what move_base was for the seeds).
//
// Goals: service ~/navigate_to (vantage_msgs/srv/NavigateTo, answers accepted/refused with a
// goal id) and topic goal_pose (geometry_msgs/PoseStamped, as RViz sends it); ~/cancel
// (vantage_msgs/srv/CancelNavigation). Inputs: the map (nav_msgs/OccupancyGrid on map_topic,
// latched; default map: SLAM's), the latest scan (scan) and the robot pose from TF (map <-
// odom <- base_link). Outputs: cmd_vel (geometry_msgs/Twist) at control_rate while a goal is
// under way and until the robot has braked to a stop afterwards, never while idle (so that
// another node, the panorama capture, may own cmd_vel then); plan (nav_msgs/Path) whenever a
// path is planned; ~/status (vantage_msgs/NavigationStatus, latched) on every change and at
// status_rate while driving. A terminal status (succeeded, failed, idle after a cancel) is
// published once the robot stands still.
//
// Parameters: the navigator's options (vantage/planner/navigator.hpp: costmap.*,
// global_planner.*, controller.*, max_replans) with one robot_radius for the costmap and the
// controller, and the node's topics, frames and rates. The navigation options may be changed at
// run time (`vantage param set`); a change applies from the next goal that starts with the robot
// idle (a goal replacing one under way keeps the options it drives with). Topics, frames and
// rates are read-only.

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <fmt/format.h>

#include <vantage/base/options.hpp>
#include <vantage/component.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/convert/laser_scan.hpp>
#include <vantage/convert/occupancy_grid.hpp>
#include <vantage/option_binding.hpp>
#include <vantage/planner/navigator.hpp>
#include <vantage/tf/transform_buffer.hpp>
#include <vantage/tf/transform_listener.hpp>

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
namespace {

/// The node's own parameters: topics, frames, rates. Read-only.
struct Options {
  std::string map_topic = "map";
  std::string scan_topic = "scan";
  std::string cmd_vel_topic = "cmd_vel";
  std::string plan_topic = "plan";
  std::string goal_topic = "goal_pose";
  std::string status_topic = "~/status";
  components::RobotFrames frames;
  double control_rate = 20.0;  ///< Hz
  double status_rate = 2.0;    ///< Hz

  static const options::Schema<Options>& schema() {
    static const options::Schema<Options> schema = [] {
      options::Schema<Options> s;
      s.add("map_topic", &Options::map_topic,
            "Occupancy grid to plan on (nav_msgs/OccupancyGrid, latched): SLAM's laser map, or "
            "angle_grid/flat")
          .add("scan_topic", &Options::scan_topic, "Laser scan for obstacles")
          .add("cmd_vel_topic", &Options::cmd_vel_topic, "Velocity commands out")
          .add("plan_topic", &Options::plan_topic, "Planned path out (nav_msgs/Path)")
          .add("goal_topic", &Options::goal_topic,
               "Goals as geometry_msgs/PoseStamped (\"\" = none)")
          .add("status_topic", &Options::status_topic, "Navigation status out (latched)")
          .nest("", &Options::frames, components::RobotFrames::schema())
          .add("control_rate", &Options::control_rate, {1.0, 200.0}, "Hz",
               "Rate of cmd_vel while driving")
          .add("status_rate", &Options::status_rate, {0.1, 100.0}, "Hz",
               "Rate of status messages while driving");
      return s;
    }();
    return schema;
  }
};

/// The navigator's options (vantage/planner/navigator.hpp) as parameters: one robot_radius for
/// the costmap and the controller, the costmap's unknown space as a flag. Settable at run time.
struct NavigationOptions {
  double robot_radius = CostmapOptions{}.robot_radius;
  bool unknown_is_obstacle = CostmapOptions{}.unknown == UnknownSpace::kObstacle;
  /// All but the robot radius and the unknown space, which navigator() fills in.
  NavigatorOptions navigation;

  static const options::Schema<NavigationOptions>& schema() {
    static const options::Schema<NavigationOptions> schema = [] {
      using N = NavigationOptions;
      // One radius for the costmap and the controller, described as the costmap describes it.
      const options::Field& radius = *CostmapOptions::schema().find("robot_radius");
      options::Schema<N> s;
      s.add("robot_radius", &N::robot_radius, *radius.real_range, radius.unit, radius.description)
          .add("costmap.unknown_is_obstacle", &N::unknown_is_obstacle,
               "Never plan through unknown cells")
          .nest("", &N::navigation, NavigatorOptions::schema())
          .without("costmap.robot_radius")
          .without("controller.robot_radius")
          .check_with([](const N& o) { return o.navigator().validate(); });
      return s;
    }();
    return schema;
  }

  NavigatorOptions navigator() const {
    NavigatorOptions o = navigation;
    o.costmap.robot_radius = robot_radius;
    o.follower.robot_radius = robot_radius;
    o.costmap.unknown = unknown_is_obstacle ? UnknownSpace::kObstacle : UnknownSpace::kFree;
    return o;
  }
};

}  // namespace

class NavigatorNode : public Node {
 public:
  explicit NavigatorNode(const NodeOptions& options);

 private:
  enum class Phase {
    kIdle,      ///< no goal: silent on cmd_vel
    kActive,    ///< driving to the goal
    kStopping,  ///< the goal ended (or was canceled): braking, then the terminal status
  };

  /// Takes the options changed since the last goal, if any (between goals only).
  void take_new_options();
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

  std::mutex changed_mutex_;
  std::optional<NavigatorOptions> changed_;  ///< set at run time, not taken yet
  std::optional<BoundOptions<NavigationOptions>> navigation_options_;
  std::optional<Navigator> navigator_;
  std::optional<grid::OccupancyGrid> map_;  ///< the latest, for a navigator with new options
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
  const auto own = vantage::bind(*this, "", Options::schema());
  navigation_options_ =
      vantage::bind(*this, "", NavigationOptions::schema(), {}, [this](const NavigationOptions& n) {
        const std::lock_guard lock(changed_mutex_);
        changed_ = n.navigator();
      });
  if (!own || !navigation_options_) return;
  const Options o = own->get();
  auto navigator = Navigator::create(navigation_options_->get().navigator());
  if (!navigator) {  // the binder has checked the options: not expected
    report_configuration_error(navigator.error().message);
    return;
  }
  navigator_.emplace(std::move(*navigator));
  frames_ = o.frames;
  map_frame_ = frames_.map;
  control_period_ = 1.0 / o.control_rate;
  status_period_ = 1.0 / o.status_rate;
  const FollowerOptions& f = navigator_->options().follower;
  stop_speed_ = 0.5 * std::min(f.max_linear_accel, f.max_angular_accel) * control_period_;

  buffer_ = std::make_unique<tf::TransformBuffer>();
  listener_ = std::make_unique<tf::TransformListener>(*this, *buffer_);
  cmd_pub_ = create_publisher<geometry_msgs::msg::Twist>(o.cmd_vel_topic);
  plan_pub_ = create_publisher<nav_msgs::msg::Path>(o.plan_topic);
  status_pub_ =
      create_publisher<vantage_msgs::msg::NavigationStatus>(o.status_topic, QoS::latched());
  map_sub_ = create_subscription<nav_msgs::msg::OccupancyGrid>(
      o.map_topic, QoS::latched(), [this](const nav_msgs::msg::OccupancyGrid& m) { on_map(m); });
  scan_sub_ = create_subscription<sensor_msgs::msg::LaserScan>(
      o.scan_topic, QoS::sensor_data(),
      [this](const sensor_msgs::msg::LaserScan& m) { on_scan(m); });
  if (!o.goal_topic.empty()) {
    goal_sub_ = create_subscription<geometry_msgs::msg::PoseStamped>(
        o.goal_topic, QoS::default_qos(),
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

void NavigatorNode::take_new_options() {
  std::optional<NavigatorOptions> next;
  {
    const std::lock_guard lock(changed_mutex_);
    next.swap(changed_);
  }
  if (!next) return;
  auto navigator = Navigator::create(*next);
  if (!navigator) {  // the binder has checked them: not expected
    logger().warn("new navigation options not taken: {}", navigator.error().message);
    return;
  }
  if (map_) navigator->update_map(*map_, now());
  navigator_.emplace(std::move(*navigator));
  const FollowerOptions& f = next->follower;
  stop_speed_ = 0.5 * std::min(f.max_linear_accel, f.max_angular_accel) * control_period_;
  logger().info("new navigation options taken");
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
  map_ = std::move(*map);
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
  // Options changed at run time apply between goals; a goal under way is replaced (the new one
  // starts from the current velocity) with the options it drives with.
  if (phase_ == Phase::kIdle) take_new_options();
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
    const bool newly_lost = pose_problem_.empty();
    if (newly_lost) logger().warn("holding still: {}", why);
    pose_problem_ = why;
    detail_ = "waiting_for_pose";
    last_cmd_ = {};
    publish_cmd(last_cmd_);
    if (newly_lost || to_seconds(t - last_status_) >= status_period_ - 1e-9) publish_status();
    if (phase_ == Phase::kStopping) {
      phase_ = Phase::kIdle;
      state_ = terminal_state_;
      reason_ = terminal_reason_;
      detail_ = "idle";
      publish_status();
    }
    return;
  }
  if (!pose_problem_.empty()) logger().info("the robot pose is back");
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
