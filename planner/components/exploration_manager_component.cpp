// vantage::planner::ExplorationManagerNode: the exploration loop of Mox et al. as a component.
//
//   capture a panorama -> choose a goal -> navigate there -> capture -> ... -> stop
//
// Capture: calls capture_service (vantage_msgs/srv/CapturePanorama, served by
// vantage::mapping::PanoramaCapture, which turns the base itself) and waits for DONE or FAILED
// with the same capture_id on capture_status_topic (vantage_msgs/PanoramaStatus). A refused or
// failed capture is retried capture.max_attempts times, then the mission stops
// (capture_failed). Only the capture node drives while it turns: the manager asks for a capture
// only when the navigator has reported its goal finished, which it does once the robot stands
// still, and the navigator publishes no cmd_vel while it has no goal.
// Choose: settle_time after the panorama (for the mapper to fold it in), the goal selector
// named by `planner` (csqmi, frontier, nbv_lines, or any added to
// GoalSelectorRegistry) runs on the angle grid rebuilt from angle_grid_full_topic +
// angle_grid_topic (vantage_msgs/AngleGrid, AngleGridFollower) and its flattening; without an
// angle-grid stream (angle_grid_topic "") the flat map of map_topic is used, which serves every
// selector but csqmi. label_uncertainty_topic (nav_msgs/OccupancyGrid, percent) goes to the
// selector when set. Every decision is published on decisions_topic
// (vantage_msgs/ExplorationDecision) and logged.
// Navigate: calls navigate_service (vantage_msgs/srv/NavigateTo) and waits for the navigator's
// status (vantage_msgs/NavigationStatus) with the goal id: succeeded -> capture; failed, refused
// or navigation_timeout -> the goal is blacklisted and the next one chosen.
// Start: start_delay after the node starts, once the robot pose and the capture service are
// there; with autostart false only after a message on ~/start (std_msgs/Empty).
// Stop: when the selector finds nothing worth a panorama, a budget (time, distance, panoramas)
// is spent, too many navigations failed in a row, or a message arrives on ~/stop
// (std_msgs/Empty). The mission state is
// published, latched, on status_topic (vantage_msgs/ExplorationStatus) at every change and once
// a second, the stop reason in the last one.

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include <vantage/component.hpp>
#include <vantage/convert/angle_grid.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/convert/occupancy_grid.hpp>
#include <vantage/mapping/angle_grid_follower.hpp>
#ifdef VANTAGE_WITH_LABEL_PLANNERS
#include <vantage/perception/label_planners.hpp>
#endif
#include <vantage/planner/exploration_manager.hpp>
#include <vantage/planner/planners.hpp>
#include <vantage/tf/transform_buffer.hpp>
#include <vantage/tf/transform_listener.hpp>

#include "parameter_helpers.hpp"
#include "robot_pose.hpp"
#include <geometry_msgs/msg/pose_stamped.hpp>
#include <nav_msgs/msg/occupancy_grid.hpp>
#include <std_msgs/msg/empty.hpp>
#include <vantage_msgs/msg/angle_grid.hpp>
#include <vantage_msgs/msg/exploration_decision.hpp>
#include <vantage_msgs/msg/exploration_status.hpp>
#include <vantage_msgs/msg/navigation_status.hpp>
#include <vantage_msgs/msg/panorama_status.hpp>
#include <vantage_msgs/srv/cancel_navigation.hpp>
#include <vantage_msgs/srv/capture_panorama.hpp>
#include <vantage_msgs/srv/navigate_to.hpp>

namespace vantage::planner {

namespace {

using PanoramaStatus = vantage_msgs::msg::PanoramaStatus;
namespace panorama_state = vantage_msgs::msg::PanoramaStatus_Constants;

double budget_or_inf(double v) {
  return v > 0.0 ? v : std::numeric_limits<double>::infinity();
}

}  // namespace

class ExplorationManagerNode : public Node {
 public:
  explicit ExplorationManagerNode(const NodeOptions& options);

 private:
  /// What the node waits for within the manager's state.
  enum class Wait {
    kStart,           ///< the mission has not started
    kCaptureReply,    ///< the capture service has not answered yet
    kCaptureDone,     ///< the capture runs: DONE / FAILED on the status topic
    kCaptureRetry,    ///< a refused or failed capture is asked again at retry_at_
    kSettle,          ///< planning at plan_at_
    kMaps,            ///< planning as soon as the maps it needs arrive
    kNavigateReply,   ///< the navigator has not answered yet
    kNavigationDone,  ///< driving: a terminal status with goal_id_
    kNone,            ///< finished
  };

  bool declare_options();
  void tick();
  void handle(const ManagerAction& action);
  void request_capture();
  void capture_problem(const std::string& why);
  void on_capture_status(const PanoramaStatus& msg);
  void plan();
  void send_goal(const ManagerAction& action);
  void on_navigation_status(const vantage_msgs::msg::NavigationStatus& msg);
  void navigation_done(bool reached, const std::string& why);
  void cancel_navigation();
  void on_stop_request();
  void on_angle_grid(const vantage_msgs::msg::AngleGrid& msg);
  void publish_new_records();
  void publish_status();
  std::optional<Pose2> robot_pose();

  // Options.
  components::RobotFrames frames_;
  std::string planner_name_;
  double tick_period_ = 0.2;
  double start_delay_ = 1.0;
  bool autostart_ = true;
  bool start_requested_ = false;
  double settle_time_ = 1.0;
  double capture_speed_ = 0.25;
  double capture_timeout_ = 120.0;
  double capture_retry_ = 2.0;
  int capture_attempts_max_ = 3;
  double navigation_timeout_ = 0.0;
  int max_published_candidates_ = 200;
  double status_period_ = 1.0;

  std::optional<ExplorationManager> manager_;
  std::optional<mapping::AngleGridFollower> follower_;
  bool use_angle_grid_ = true;
  std::optional<grid::OccupancyGrid> flat_map_;
  std::optional<grid::OccupancyGrid> labels_;
  std::unique_ptr<tf::TransformBuffer> buffer_;
  std::unique_ptr<tf::TransformListener> listener_;

  // Progress.
  Wait wait_ = Wait::kStart;
  std::optional<Time> first_tick_;
  Time deadline_{};  ///< of the capture, of the navigation (0: none)
  Time retry_at_{}, plan_at_{};
  std::uint64_t capture_id_ = 0;
  int capture_attempts_ = 0;
  std::uint64_t goal_id_ = 0;
  std::deque<vantage_msgs::msg::NavigationStatus> early_statuses_;
  std::size_t records_published_ = 0, events_logged_ = 0;
  int navigation_failures_ = 0;
  std::vector<Pose2> capture_poses_;
  std::string detail_;
  Time last_status_{};
  std::string waiting_for_;

  std::shared_ptr<Publisher<vantage_msgs::msg::ExplorationDecision>> decision_pub_;
  std::shared_ptr<Publisher<vantage_msgs::msg::ExplorationStatus>> status_pub_;
  std::shared_ptr<Subscription<vantage_msgs::msg::AngleGrid>> grid_sub_, full_sub_;
  std::shared_ptr<Subscription<nav_msgs::msg::OccupancyGrid>> flat_sub_, label_sub_;
  std::shared_ptr<Subscription<PanoramaStatus>> capture_status_sub_;
  std::shared_ptr<Subscription<vantage_msgs::msg::NavigationStatus>> nav_status_sub_;
  std::shared_ptr<Subscription<std_msgs::msg::Empty>> start_sub_, stop_sub_;
  std::shared_ptr<Client<vantage_msgs::srv::CapturePanorama>> capture_client_;
  std::shared_ptr<Client<vantage_msgs::srv::NavigateTo>> navigate_client_;
  std::shared_ptr<Client<vantage_msgs::srv::CancelNavigation>> cancel_client_;
  std::shared_ptr<Timer> timer_;
};

namespace {

// The object-discovery planners (nbv_labels, nbv_combined) live in the perception module; when
// it is built they are offered under their names like the planner's own.
void register_module_planners() {
#ifdef VANTAGE_WITH_LABEL_PLANNERS
  static const bool registered = [] {
    auto ok = perception::register_label_planners();
    if (!ok) throw std::logic_error("label planners: " + ok.error().message);
    return true;
  }();
  (void)registered;
#endif
}

}  // namespace

ExplorationManagerNode::ExplorationManagerNode(const NodeOptions& options)
    : Node("exploration_manager", options) {
  using components::declare_string;
  register_module_planners();
  if (!declare_options()) return;
  const std::string capture_service =
      declare_string(*this, "capture_service", "panorama_capture/capture",
                     "Panorama capture service (vantage_msgs/srv/CapturePanorama)");
  const std::string capture_status =
      declare_string(*this, "capture_status_topic", "panorama/status",
                     "Capture progress (vantage_msgs/PanoramaStatus, latched)");
  const std::string navigate_service =
      declare_string(*this, "navigate_service", "navigator/navigate_to", "Navigator goal service");
  const std::string cancel_service =
      declare_string(*this, "cancel_service", "navigator/cancel", "Navigator cancel service");
  const std::string navigation_status =
      declare_string(*this, "navigation_status_topic", "navigator/status",
                     "Navigator status (vantage_msgs/NavigationStatus, latched)");
  const std::string grid_topic = declare_string(
      *this, "angle_grid_topic", "angle_grid",
      "Incremental angle-grid updates (vantage_msgs/AngleGrid); \"\" = plan on map_topic only");
  const std::string full_topic =
      declare_string(*this, "angle_grid_full_topic", "angle_grid/full",
                     "Full angle-grid snapshots (vantage_msgs/AngleGrid, latched)");
  const std::string map_topic = declare_string(
      *this, "map_topic", "angle_grid/flat",
      "Flat occupancy grid used when there is no angle-grid stream (nav_msgs/OccupancyGrid)");
  const std::string label_topic = declare_string(
      *this, "label_uncertainty_topic", "label_uncertainty",
      "Label uncertainty in percent (nav_msgs/OccupancyGrid) for label planners; \"\" = none");
  const std::string decisions_topic =
      declare_string(*this, "decisions_topic", "exploration/decisions",
                     "Every planning decision (vantage_msgs/ExplorationDecision)");
  const std::string status_topic =
      declare_string(*this, "status_topic", "exploration/status",
                     "Mission state and stop reason (vantage_msgs/ExplorationStatus, latched)");
  if (!configuration_errors().empty()) return;
  if (manager_->selector().needs_angle_grid() && grid_topic.empty()) {
    report_configuration_error(fmt::format(
        "planner '{}' needs the angle grid: angle_grid_topic must not be empty", planner_name_));
    return;
  }
  use_angle_grid_ = !grid_topic.empty();

  buffer_ = std::make_unique<tf::TransformBuffer>();
  listener_ = std::make_unique<tf::TransformListener>(*this, *buffer_);
  decision_pub_ = create_publisher<vantage_msgs::msg::ExplorationDecision>(
      decisions_topic, QoS{}.reliable().keep_last(100));
  status_pub_ =
      create_publisher<vantage_msgs::msg::ExplorationStatus>(status_topic, QoS::latched());
  if (use_angle_grid_) {
    follower_.emplace(std::move(*mapping::AngleGridFollower::create()));
    // As the mapper offers them: updates with a history for late joiners, snapshots latched.
    grid_sub_ = create_subscription<vantage_msgs::msg::AngleGrid>(
        grid_topic, QoS{}.reliable().transient_local().keep_last(1000),
        [this](const vantage_msgs::msg::AngleGrid& m) { on_angle_grid(m); });
    full_sub_ = create_subscription<vantage_msgs::msg::AngleGrid>(
        full_topic, QoS::latched(),
        [this](const vantage_msgs::msg::AngleGrid& m) { on_angle_grid(m); });
  }
  flat_sub_ = create_subscription<nav_msgs::msg::OccupancyGrid>(
      map_topic, QoS::latched(), [this](const nav_msgs::msg::OccupancyGrid& m) {
        auto map = convert::from_message(m);
        if (!map) {
          logger().warn("map on {} ignored: {}", flat_sub_->topic(), map.error().message);
          return;
        }
        flat_map_ = std::move(*map);
      });
  if (!label_topic.empty()) {
    label_sub_ = create_subscription<nav_msgs::msg::OccupancyGrid>(
        label_topic, QoS::latched(), [this](const nav_msgs::msg::OccupancyGrid& m) {
          auto labels = convert::from_message(m);
          if (!labels) {
            logger().warn("label uncertainty ignored: {}", labels.error().message);
            return;
          }
          labels_ = std::move(*labels);
        });
  }
  capture_status_sub_ = create_subscription<PanoramaStatus>(
      capture_status, QoS{}.reliable().transient_local().keep_last(10),
      [this](const PanoramaStatus& m) { on_capture_status(m); });
  nav_status_sub_ = create_subscription<vantage_msgs::msg::NavigationStatus>(
      navigation_status, QoS{}.reliable().transient_local().keep_last(10),
      [this](const vantage_msgs::msg::NavigationStatus& m) { on_navigation_status(m); });
  start_sub_ = create_subscription<std_msgs::msg::Empty>(
      "~/start", QoS::default_qos(), [this](const std_msgs::msg::Empty&) {
        if (wait_ == Wait::kStart && !start_requested_) {
          logger().info("start requested on {}", start_sub_->topic());
        }
        start_requested_ = true;
      });
  stop_sub_ = create_subscription<std_msgs::msg::Empty>(
      "~/stop", QoS::default_qos(), [this](const std_msgs::msg::Empty&) { on_stop_request(); });
  capture_client_ = create_client<vantage_msgs::srv::CapturePanorama>(capture_service);
  navigate_client_ = create_client<vantage_msgs::srv::NavigateTo>(navigate_service);
  cancel_client_ = create_client<vantage_msgs::srv::CancelNavigation>(cancel_service);
  timer_ = create_timer(from_seconds(tick_period_), [this] { tick(); });
  publish_status();
  logger().info("exploration with planner '{}' (known: {}); maps from {}", planner_name_,
                fmt::join(GoalSelectorRegistry::instance().factory().names(), ", "),
                use_angle_grid_ ? fmt::format("{} + {}", full_sub_->topic(), grid_sub_->topic())
                                : flat_sub_->topic());
}

bool ExplorationManagerNode::declare_options() {
  using components::declare_bool;
  using components::declare_double;
  using components::declare_int;
  using components::declare_string;
  planner_name_ = declare_string(*this, "planner", "csqmi",
                                 "Goal selector: csqmi, frontier, nbv_lines or one registered "
                                 "by another module (nbv_labels, nbv_combined)");
  frames_.map = declare_string(*this, "map_frame", "map", "Frame of the maps and goals");
  frames_.odom = declare_string(*this, "odom_frame", "odom",
                                "Odometry frame between map and base (\"\" = none)");
  frames_.base = declare_string(*this, "base_frame", "base_link", "Frame of the robot");
  frames_.timeout = declare_double(*this, "pose_timeout", 1.0, 0.01, 60.0,
                                   "Seconds after which a transform is too old to use");
  autostart_ = declare_bool(*this, "autostart", true,
                            "Start the mission once the robot pose and the capture service are "
                            "there (else it waits for a message on ~/start)");
  start_delay_ = declare_double(*this, "start_delay", 1.0, 0.0, 3600.0,
                                "Seconds after the node starts before the mission may start");
  tick_period_ = 1.0 / declare_double(*this, "tick_rate", 5.0, 0.1, 100.0,
                                      "Hz at which budgets, time-outs and waits are checked");
  settle_time_ = declare_double(*this, "settle_time", 1.0, 0.0, 60.0,
                                "Seconds after a panorama before planning (the mapper folds it "
                                "into the grid)");
  capture_speed_ = declare_double(*this, "capture.angular_speed", 0.25, 0.0, 3.0,
                                  "rad/s of the panorama turn (0 = the capture node's default)");
  capture_timeout_ = declare_double(*this, "capture.timeout", 120.0, 1.0, 3600.0,
                                    "Seconds a capture may take before it counts as failed");
  capture_retry_ = declare_double(*this, "capture.retry_delay", 2.0, 0.0, 600.0,
                                  "Seconds before a refused or failed capture is asked again");
  capture_attempts_max_ = declare_int(*this, "capture.max_attempts", 3, 1, 100,
                                      "Attempts per panorama before the mission stops");
  navigation_timeout_ = declare_double(*this, "navigation_timeout", 0.0, 0.0, 1e6,
                                       "Seconds a goal may take before it is abandoned and "
                                       "blacklisted (0 = the navigator decides alone)");
  max_published_candidates_ =
      declare_int(*this, "max_published_candidates", 200, 0, 100000,
                  "Candidates per decision message (the best ones; all are logged in count)");

  ExplorationOptions mission;
  mission.budget.time = budget_or_inf(declare_double(*this, "budget.time", 0.0, 0.0, 1e9,
                                                     "Mission time budget, seconds (0 = none)"));
  mission.budget.distance = budget_or_inf(declare_double(
      *this, "budget.distance", 0.0, 0.0, 1e9, "Mission distance budget, metres (0 = none)"));
  const int panoramas =
      declare_int(*this, "budget.panoramas", 0, 0, 1000000, "Panorama budget (0 = none)");
  mission.budget.panoramas = panoramas > 0 ? panoramas : std::numeric_limits<int>::max();
  mission.max_consecutive_failures =
      declare_int(*this, "max_consecutive_failures", mission.max_consecutive_failures, 1, 1000,
                  "Navigation failures in a row that end the mission");
  mission.progress_distance = declare_double(
      *this, "failure_progress_distance", mission.progress_distance, 0.0, 1000.0,
      "Metres a failed navigation must have driven for the count of failures in a row to "
      "start afresh (the goal was lost to new map knowledge, not to a stuck robot)");

  GoalSelectorOptions o;
  const double goal_separation = declare_double(*this, "goal_separation", 0.5, 0.0, 100.0,
                                                "Metres a goal keeps from another robot's goal");
  const double blacklist_radius = declare_double(*this, "blacklist_radius", 0.5, 0.0, 100.0,
                                                 "Metres a goal keeps from unreachable goals");
  const double clearance = declare_double(*this, "robot_radius", 0.2, 0.0, 5.0,
                                          "Clearance of goals from non-free cells, metres");
  const ExclusionOptions exclusion{goal_separation, blacklist_radius};

  CsqmiSelectorOptions& c = o.csqmi;
  c.exclusion = exclusion;
  c.skeleton.clearance = clearance;
  c.csqmi.beams = declare_int(*this, "csqmi.beams", c.csqmi.beams, 1, 100000,
                              "Beams of a simulated panorama over 360 degrees");
  c.csqmi.min_range = declare_double(*this, "csqmi.min_range", c.csqmi.min_range, 0.0, 100.0,
                                     "Metres; nearer hits read as no return (depth camera)");
  c.csqmi.max_range = declare_double(*this, "csqmi.max_range", c.csqmi.max_range, 0.05, 100.0,
                                     "Metres of a simulated beam");
  c.csqmi.sigma = declare_double(*this, "csqmi.sigma", c.csqmi.sigma, 1e-4, 10.0,
                                 "Range noise std of the sensor model, metres");
  c.csqmi.independence_threshold =
      declare_double(*this, "csqmi.independence_threshold", c.csqmi.independence_threshold, 0.0,
                     1.0, "Beams overlapping an accepted beam more than this are skipped");
  c.min_information = declare_double(*this, "csqmi.min_information", c.min_information, 0.0, 1e9,
                                     "Bits; a goal below this ends the mission");
  c.travel_weight = declare_double(*this, "csqmi.travel_weight", c.travel_weight, 0.0, 100.0,
                                   "1/m; score = information * exp(-travel_weight * travel)");
  c.candidate_spacing =
      declare_double(*this, "csqmi.candidate_spacing", c.candidate_spacing, 0.0, 100.0,
                     "Metres along a skeleton segment between first-pass evaluations (0 = all)");
  c.skeleton.free_threshold = declare_int(*this, "csqmi.free_threshold", c.skeleton.free_threshold,
                                          0, 100, "Map values 0..this are free (percent)");
  c.skeleton.min_branch_length =
      declare_double(*this, "csqmi.min_branch_length", c.skeleton.min_branch_length, 0.0, 100.0,
                     "Metres; shorter skeleton spurs are pruned");
  c.partition.cut_radius = declare_double(*this, "csqmi.cut_radius", c.partition.cut_radius, 0.0,
                                          100.0, "Metres of skeleton cut at each capture point");

  FrontierOptions& f = o.frontier;
  f.exclusion = exclusion;
  f.free_threshold = declare_int(*this, "frontier.free_threshold", f.free_threshold, 0, 100,
                                 "Map values 0..this are free (percent)");
  f.occupied_threshold = declare_int(*this, "frontier.occupied_threshold", f.occupied_threshold, 0,
                                     100, "Map values this..100 are occupied (percent)");
  f.obstacle_inflation =
      declare_double(*this, "frontier.obstacle_inflation", f.obstacle_inflation, 0.0, 10.0,
                     "Metres the frontier search keeps from occupied cells");
  f.min_frontier_length =
      declare_double(*this, "frontier.min_frontier_length", f.min_frontier_length, 0.0, 1000.0,
                     "Metres; shorter frontiers are dropped");

  SampledViewOptions& s = o.nbv_lines.sampling;
  AssumedLinesOptions& l = o.nbv_lines.lines;
  s.exclusion = exclusion;
  s.clearance = clearance;
  s.samples = declare_int(*this, "nbv_lines.samples", s.samples, 1, 1000000,
                          "Candidate viewpoints per planning step");
  s.seed = static_cast<std::uint64_t>(declare_int(*this, "nbv_lines.seed", 1, 0,
                                                  std::numeric_limits<std::int64_t>::max(),
                                                  "Seed of the candidate sampler"));
  s.headings =
      declare_int(*this, "nbv_lines.headings", s.headings, 1, 360, "Headings tried per candidate");
  s.c1 =
      declare_double(*this, "nbv_lines.c1", s.c1, 0.0, 100.0, "1/m weight of the distance in S(p)");
  s.c2 =
      declare_double(*this, "nbv_lines.c2", s.c2, 0.0, 100.0, "1/rad weight of the turn in S(p)");
  s.min_gain = declare_double(*this, "nbv_lines.min_gain", s.min_gain, 0.0, 1e6,
                              "Metres of visible gap below which a view is not worth taking");
  l.sensor_range = declare_double(*this, "nbv_lines.sensor_range", l.sensor_range, 0.1, 100.0,
                                  "Metres a view sees");
  l.min_gap = declare_double(*this, "nbv_lines.min_gap", l.min_gap, 0.0, 100.0,
                             "Metres; shorter assumed lines are not gaps");
  l.min_line_length = declare_double(*this, "nbv_lines.min_line_length", l.min_line_length, 0.01,
                                     100.0, "Metres; shorter Hough lines are dropped");
  l.hough_votes = declare_int(*this, "nbv_lines.hough_votes", l.hough_votes, 1, 100000,
                              "Accumulator threshold of the Hough transform");
  if (!configuration_errors().empty()) return false;

  auto selector = GoalSelectorRegistry::instance().factory().make(planner_name_, o);
  if (!selector) {
    report_configuration_error(selector.error().message);
    return false;
  }
  auto manager = ExplorationManager::create(mission, std::move(*selector));
  if (!manager) {
    report_configuration_error(manager.error().message);
    return false;
  }
  manager_.emplace(std::move(*manager));
  return true;
}

std::optional<Pose2> ExplorationManagerNode::robot_pose() {
  auto pose = components::lookup_robot_pose(*buffer_, frames_, now());
  if (!pose) {
    waiting_for_ = fmt::format("the robot pose ({})", pose.error());
    return std::nullopt;
  }
  return *pose;
}

void ExplorationManagerNode::tick() {
  const Time t = now();
  if (!first_tick_) first_tick_ = t;
  if (manager_->state() == MissionState::kFinished) {
    if (to_seconds(t - last_status_) >= status_period_) publish_status();
    return;
  }
  const std::optional<Pose2> pose = robot_pose();
  if (wait_ == Wait::kStart) {
    if ((autostart_ || start_requested_) && to_seconds(t - *first_tick_) >= start_delay_ && pose) {
      if (capture_client_->service_is_ready()) {
        waiting_for_.clear();
        handle(manager_->start(t, *pose));
        return;
      }
      waiting_for_ = fmt::format("the capture service {}", capture_client_->name());
    } else if (!autostart_ && !start_requested_) {
      waiting_for_ = fmt::format("a message on {} (autostart is off)", start_sub_->topic());
    }
    if (to_seconds(t - last_status_) >= status_period_) publish_status();
    return;
  }
  if (pose) handle(manager_->update(t, *pose));
  if (manager_->state() == MissionState::kFinished) return;
  switch (wait_) {
    case Wait::kCaptureDone:
      if (t >= deadline_) {
        capture_problem(
            fmt::format("capture {} took more than {} s", capture_id_, capture_timeout_));
      }
      break;
    case Wait::kCaptureRetry:
      if (t >= retry_at_) request_capture();
      break;
    case Wait::kSettle:
      if (t >= plan_at_) plan();
      break;
    case Wait::kMaps:
      plan();
      break;
    case Wait::kNavigationDone:
      if (!deadline_.is_zero() && t >= deadline_) {
        cancel_navigation();
        navigation_done(false, fmt::format("not reached within {} s", navigation_timeout_));
      }
      break;
    default:
      break;
  }
  if (to_seconds(t - last_status_) >= status_period_) publish_status();
}

void ExplorationManagerNode::handle(const ManagerAction& action) {
  switch (action.kind) {
    case ActionKind::kNone:
      return;
    case ActionKind::kCapturePanorama:
      capture_attempts_ = 0;
      ++capture_id_;
      request_capture();
      break;
    case ActionKind::kPlan:
      wait_ = Wait::kSettle;
      plan_at_ = now() + from_seconds(settle_time_);
      break;
    case ActionKind::kNavigate:
      send_goal(action);
      break;
    case ActionKind::kStop:
      if (wait_ == Wait::kNavigationDone || wait_ == Wait::kNavigateReply) cancel_navigation();
      wait_ = Wait::kNone;
      break;
  }
  publish_new_records();
  publish_status();
}

void ExplorationManagerNode::request_capture() {
  ++capture_attempts_;
  wait_ = Wait::kCaptureReply;
  vantage_msgs::srv::CapturePanorama::Request request;
  request.capture_id(capture_id_);
  request.angular_speed(capture_speed_);
  const std::uint64_t id = capture_id_;
  const bool sent = capture_client_->async_send_request(
      request, [this, id](std::shared_ptr<const vantage_msgs::srv::CapturePanorama::Response> r) {
        if (wait_ != Wait::kCaptureReply || id != capture_id_) return;
        if (!r || !r->accepted()) {
          capture_problem(fmt::format("capture {} refused: {}", id, r ? r->message() : "no reply"));
          return;
        }
        wait_ = Wait::kCaptureDone;
        deadline_ = now() + from_seconds(capture_timeout_);
        logger().info("capturing panorama {} (attempt {})", id, capture_attempts_);
      });
  if (!sent) {
    capture_problem(fmt::format("capture service {} is not available", capture_client_->name()));
  }
}

void ExplorationManagerNode::capture_problem(const std::string& why) {
  if (capture_attempts_ >= capture_attempts_max_) {
    logger().error("{}; giving up after {} attempts", why, capture_attempts_);
    handle(manager_->capture_failed(now(), why));
    return;
  }
  logger().warn("{}; asking again in {} s", why, capture_retry_);
  wait_ = Wait::kCaptureRetry;
  retry_at_ = now() + from_seconds(capture_retry_);
}

void ExplorationManagerNode::on_capture_status(const PanoramaStatus& msg) {
  if (msg.capture_id() != capture_id_ ||
      (wait_ != Wait::kCaptureDone && wait_ != Wait::kCaptureReply)) {
    return;
  }
  if (msg.state() == panorama_state::DONE) {
    const std::optional<Pose2> pose = robot_pose();
    if (!pose) {
      capture_problem(fmt::format("panorama {} done, but {}", capture_id_, waiting_for_));
      return;
    }
    capture_poses_.push_back(*pose);
    handle(manager_->capture_finished(now(), *pose));
  } else if (msg.state() == panorama_state::FAILED) {
    capture_problem(fmt::format("capture {} failed: {}", capture_id_, msg.message()));
  }
}

void ExplorationManagerNode::on_angle_grid(const vantage_msgs::msg::AngleGrid& msg) {
  if (msg.header().frame_id() != frames_.map) {
    logger().warn("angle grid in frame '{}' ignored: the maps are in '{}'", msg.header().frame_id(),
                  frames_.map);
    return;
  }
  auto update = convert::from_message(msg);
  if (!update) {
    logger().warn("angle grid update {} ignored: {}", msg.update_number(), update.error().message);
    return;
  }
  if (auto r = follower_->receive(std::move(*update)); !r) {
    logger().warn("angle grid update {} rejected: {}", msg.update_number(), r.error().message);
  }
}

void ExplorationManagerNode::plan() {
  const Time t = now();
  const std::optional<Pose2> pose = robot_pose();
  std::optional<mapping::DenseAngleGrid> snapshot;
  std::optional<grid::OccupancyGrid> flat;
  const mapping::AngleGrid* grid = follower_ ? follower_->grid() : nullptr;
  if (grid != nullptr) {
    snapshot = grid->snapshot();
    flat = grid->flatten();
  } else if (!use_angle_grid_ && flat_map_) {
    flat = *flat_map_;
  }
  if (!pose || !flat || flat->geometry.cell_count() == 0) {
    if (!pose) {
      // waiting_for_ says why
    } else {
      waiting_for_ = use_angle_grid_ ? "an angle grid (a full snapshot on the angle grid topic)"
                                     : fmt::format("a map on {}", flat_sub_->topic());
    }
    if (wait_ != Wait::kMaps) logger().info("planning waits for {}", waiting_for_);
    wait_ = Wait::kMaps;
    return;
  }
  PlanningMaps maps;
  maps.map = &*flat;
  maps.angle_grid = snapshot ? &*snapshot : nullptr;
  maps.label_uncertainty = labels_ ? &*labels_ : nullptr;
  handle(manager_->plan(t, *pose, maps));
}

void ExplorationManagerNode::send_goal(const ManagerAction& action) {
  wait_ = Wait::kNavigateReply;
  goal_id_ = 0;
  early_statuses_.clear();
  vantage_msgs::srv::NavigateTo::Request request;
  request.goal().header().stamp(convert::to_time_msg(now()));
  request.goal().header().frame_id(frames_.map);
  request.goal().pose(convert::to_pose_msg(Pose2{action.goal.x(), action.goal.y(), action.yaw}));
  const bool sent = navigate_client_->async_send_request(
      request, [this](std::shared_ptr<const vantage_msgs::srv::NavigateTo::Response> r) {
        if (wait_ != Wait::kNavigateReply) return;
        if (!r || !r->accepted()) {
          navigation_done(false, r ? r->message() : "no reply from the navigator");
          return;
        }
        goal_id_ = r->goal_id();
        wait_ = Wait::kNavigationDone;
        deadline_ = navigation_timeout_ > 0.0 ? now() + from_seconds(navigation_timeout_) : Time();
        // A status that overtook the reply.
        for (const auto& s : early_statuses_) {
          if (s.goal_id() == goal_id_) on_navigation_status(s);
          if (wait_ != Wait::kNavigationDone) break;
        }
        early_statuses_.clear();
      });
  if (!sent) {
    navigation_done(false,
                    fmt::format("navigator service {} is not available", navigate_client_->name()));
  }
}

void ExplorationManagerNode::on_navigation_status(const vantage_msgs::msg::NavigationStatus& msg) {
  if (wait_ == Wait::kNavigateReply) {
    early_statuses_.push_back(msg);
    if (early_statuses_.size() > 20) early_statuses_.pop_front();
    return;
  }
  if (wait_ != Wait::kNavigationDone || msg.goal_id() != goal_id_) return;
  if (msg.state() == "succeeded") {
    navigation_done(true, "");
  } else if (msg.state() == "failed") {
    navigation_done(false, msg.reason());
  } else if (msg.state() == "idle") {
    navigation_done(false, msg.reason().empty() ? "the navigator dropped the goal" : msg.reason());
  }
}

void ExplorationManagerNode::navigation_done(bool reached, const std::string& why) {
  if (!reached) {
    ++navigation_failures_;
    logger().warn("goal not reached: {}", why);
  }
  const std::optional<Pose2> pose = robot_pose();
  const Pose2 at = pose.value_or(Pose2{});
  wait_ = Wait::kNone;
  goal_id_ = 0;
  handle(manager_->navigation_finished(now(), at, reached, why));
}

void ExplorationManagerNode::cancel_navigation() {
  vantage_msgs::srv::CancelNavigation::Request request;
  request.goal_id(goal_id_);
  cancel_client_->async_send_request(
      request, [this](std::shared_ptr<const vantage_msgs::srv::CancelNavigation::Response> r) {
        if (r && !r->canceled()) logger().info("cancel: {}", r->message());
      });
}

void ExplorationManagerNode::on_stop_request() {
  if (manager_->state() == MissionState::kFinished) return;
  logger().info("stop requested on {}", stop_sub_->topic());
  handle(manager_->cancel(now(), "stop requested"));
}

void ExplorationManagerNode::publish_new_records() {
  const auto& records = manager_->decisions();
  for (; records_published_ < records.size(); ++records_published_) {
    const DecisionRecord& r = records[records_published_];
    const GoalDecision& d = r.decision;
    vantage_msgs::msg::ExplorationDecision m;
    m.header().stamp(convert::to_time_msg(r.stamp));
    m.header().frame_id(frames_.map);
    m.planner(d.planner);
    m.step(static_cast<std::uint32_t>(r.index));
    const std::size_t n =
        std::min(d.candidates.size(), static_cast<std::size_t>(max_published_candidates_));
    for (std::size_t k = 0; k < n; ++k) {
      const Candidate& c = d.candidates[k];
      vantage_msgs::msg::GoalCandidate gc;
      gc.x(c.position.x());
      gc.y(c.position.y());
      gc.yaw(c.yaw);
      gc.information(c.gain);
      gc.travel_cost(c.travel);
      gc.score(c.score);
      gc.status(std::string(to_string(c.status)));
      m.candidates().push_back(std::move(gc));
    }
    m.has_goal(d.goal.has_value());
    if (d.goal)
      m.goal(convert::to_pose_msg(Pose2{d.goal->position.x(), d.goal->position.y(), d.goal->yaw}));
    m.outcome(std::string(to_string(d.outcome)));
    m.reason(r.stop == StopReason::kNone
                 ? d.reason
                 : fmt::format("{} (mission stops: {})", d.reason, to_string(r.stop)));
    decision_pub_->publish(std::move(m));
    if (d.goal) {
      logger().info(
          "decision {} ({}): goal ({:.2f}, {:.2f}) gain {:.3f} travel {:.2f} m of {} "
          "candidates: {}",
          r.index, d.planner, d.goal->position.x(), d.goal->position.y(), d.goal->gain,
          d.goal->travel, d.candidates.size(), d.reason);
    } else {
      logger().info("decision {} ({}): no goal among {} candidates: {}", r.index, d.planner,
                    d.candidates.size(), d.reason);
    }
  }
  const auto& events = manager_->events();
  for (; events_logged_ < events.size(); ++events_logged_) {
    logger().info("mission: {}", events[events_logged_].text);
    detail_ = events[events_logged_].text;
  }
}

void ExplorationManagerNode::publish_status() {
  const Time t = now();
  last_status_ = t;
  vantage_msgs::msg::ExplorationStatus m;
  m.header().stamp(convert::to_time_msg(t));
  m.header().frame_id(frames_.map);
  m.planner(planner_name_);
  m.state(std::string(to_string(manager_->state())));
  m.finished(manager_->state() == MissionState::kFinished);
  m.stop_reason(std::string(to_string(manager_->stop_reason())));
  m.detail(manager_->state() == MissionState::kIdle && !waiting_for_.empty()
               ? fmt::format("waiting for {}", waiting_for_)
               : detail_);
  m.panoramas(static_cast<std::uint32_t>(manager_->captures().size()));
  m.decisions(static_cast<std::uint32_t>(manager_->decisions().size()));
  m.navigation_failures(static_cast<std::uint32_t>(navigation_failures_));
  m.distance_driven(manager_->distance_driven());
  m.elapsed(manager_->elapsed(t));
  for (const Pose2& p : capture_poses_) m.captures().push_back(convert::to_pose_msg(p));
  status_pub_->publish(std::move(m));
}

}  // namespace vantage::planner

VANTAGE_REGISTER_COMPONENT(vantage::planner::ExplorationManagerNode)
