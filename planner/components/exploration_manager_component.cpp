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
// named by `planner` (csqmi, frontier, nbv_lines, or a plugin another module's library
// registers: the library that lists the name in its .planners index is opened when no loaded
// one provides it) runs on the angle grid rebuilt from angle_grid_full_topic +
// angle_grid_topic (vantage_msgs/AngleGrid, AngleGridFollower) and its flattening; without an
// angle-grid stream (angle_grid_topic "") the flat map of map_topic is used, which serves every
// selector but csqmi. label_uncertainty_topic (nav_msgs/OccupancyGrid, percent) goes to the
// selector when set. Every decision is published on decisions_topic
// (vantage_msgs/ExplorationDecision) and logged.
// Navigate: calls navigate_service (vantage_msgs/srv/NavigateTo) and waits for the navigator's
// status (vantage_msgs/NavigationStatus) with the goal id: succeeded -> capture; failed, refused
// or navigation_timeout -> the goal is blacklisted and the next one chosen. A service that does
// not answer within reply_timeout (a request or reply lost on a cut link) counts as refused:
// the capture is asked again, the goal abandoned.
// Start: start_delay after the node starts, once the robot pose and the capture service are
// there; with autostart false only after a message on ~/start (std_msgs/Empty).
// Stop: when the selector finds nothing worth a panorama, a budget (time, distance, panoramas)
// is spent, too many navigations failed in a row, or a message arrives on ~/stop
// (std_msgs/Empty). The mission state is
// published, latched, on status_topic (vantage_msgs/ExplorationStatus) at every change and once
// a second, the stop reason in the last one.
// Parameters: the manager's own (below), those every planner shares (goal_separation,
// blacklist_radius, robot_radius, and the camera the planners predict panoramas of:
// camera.hfov, camera.depth_min, camera.depth_max, given once for the whole composition) and the
// chosen planner's own under "<planner>." (e.g. csqmi.beams), declared from the planner's schema.
// The planner's and the shared ones can be set at run time: the selector is rebuilt with them
// before the next decision.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

#include <vantage/base/depth_camera.hpp>
#include <vantage/base/options.hpp>
#include <vantage/component.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/convert/occupancy_grid.hpp>
#include <vantage/mapping/angle_grid_follower.hpp>
#include <vantage/mapping/convert/angle_grid.hpp>
#include <vantage/option_binding.hpp>
#include <vantage/planner/exploration_manager.hpp>
#include <vantage/planner/planners.hpp>
#include <vantage/plugin_index.hpp>
#include <vantage/tf/transform_buffer.hpp>
#include <vantage/tf/transform_listener.hpp>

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

/// The manager's own parameters.
struct ManagerOptions {
  std::string planner = "csqmi";
  components::RobotFrames frames;
  bool autostart = true;
  double start_delay = 1.0;
  double tick_rate = 5.0;
  double settle_time = 1.0;
  double capture_speed = 0.25;
  double capture_timeout = 120.0;
  double capture_retry = 2.0;
  int capture_max_attempts = 3;
  double navigation_timeout = 0.0;
  double reply_timeout = 10.0;
  int max_published_candidates = 200;
  double budget_time = 0.0;
  double budget_distance = 0.0;
  int budget_panoramas = 0;
  ExplorationOptions mission;
  std::string capture_service = "panorama_capture/capture";
  std::string capture_status_topic = "panorama/status";
  std::string navigate_service = "navigator/navigate_to";
  std::string cancel_service = "navigator/cancel";
  std::string navigation_status_topic = "navigator/status";
  std::string angle_grid_topic = "angle_grid";
  std::string angle_grid_full_topic = "angle_grid/full";
  std::string map_topic = "angle_grid/flat";
  std::string label_uncertainty_topic = "label_uncertainty";
  std::string decisions_topic = "exploration/decisions";
  std::string status_topic = "exploration/status";

  static const options::Schema<ManagerOptions>& schema() {
    static const options::Schema<ManagerOptions> s = [] {
      using M = ManagerOptions;
      options::Schema<M> o;
      o.add("planner", &M::planner,
            "Goal selector: csqmi, frontier, nbv_lines or one another module's library "
            "registers (nbv_labels, nbv_combined)")
          .nest("", &M::frames, components::RobotFrames::schema())
          .add("autostart", &M::autostart,
               "Start the mission once the robot pose and the capture service are there (else "
               "it waits for a message on ~/start)")
          .add("start_delay", &M::start_delay, {0.0, 3600.0}, "s",
               "Time after the node starts before the mission may start")
          .add("tick_rate", &M::tick_rate, {0.1, 100.0}, "Hz",
               "Rate at which budgets, time-outs and waits are checked")
          .add("settle_time", &M::settle_time, {0.0, 60.0}, "s",
               "Time after a panorama before planning (the mapper folds it into the grid)")
          .add("capture.angular_speed", &M::capture_speed, {0.0, 3.0}, "rad/s",
               "Speed of the panorama turn (0 = the capture node's default)")
          .add("capture.timeout", &M::capture_timeout, {1.0, 3600.0}, "s",
               "Time a capture may take before it counts as failed")
          .add("capture.retry_delay", &M::capture_retry, {0.0, 600.0}, "s",
               "Time before a refused or failed capture is asked again")
          .add("capture.max_attempts", &M::capture_max_attempts, {1, 100}, "",
               "Attempts per panorama before the mission stops")
          .add("navigation_timeout", &M::navigation_timeout, {0.0, 1e6}, "s",
               "Time a goal may take before it is abandoned and blacklisted (0 = the navigator "
               "decides alone)")
          .add("reply_timeout", &M::reply_timeout, {0.1, 3600.0}, "s",
               "Time the capture and navigation services may take to answer; a request or a "
               "reply lost on the way (a cut link) counts as no reply after it")
          .add("max_published_candidates", &M::max_published_candidates, {0, 100000}, "",
               "Candidates per decision message (the best ones; all are logged in count)")
          .add("budget.time", &M::budget_time, {0.0, 1e9}, "s", "Mission time budget (0 = none)")
          .add("budget.distance", &M::budget_distance, {0.0, 1e9}, "m",
               "Mission distance budget (0 = none)")
          .add("budget.panoramas", &M::budget_panoramas, {0, 1000000}, "",
               "Panorama budget (0 = none)")
          .nest("", &M::mission, ExplorationOptions::schema())
          .add("capture_service", &M::capture_service,
               "Panorama capture service (vantage_msgs/srv/CapturePanorama)")
          .add("capture_status_topic", &M::capture_status_topic,
               "Capture progress (vantage_msgs/PanoramaStatus, latched)")
          .add("navigate_service", &M::navigate_service, "Navigator goal service")
          .add("cancel_service", &M::cancel_service, "Navigator cancel service")
          .add("navigation_status_topic", &M::navigation_status_topic,
               "Navigator status (vantage_msgs/NavigationStatus, latched)")
          .add("angle_grid_topic", &M::angle_grid_topic,
               "Incremental angle-grid updates (vantage_msgs/AngleGrid); \"\" = plan on "
               "map_topic only")
          .add("angle_grid_full_topic", &M::angle_grid_full_topic,
               "Full angle-grid snapshots (vantage_msgs/AngleGrid, latched)")
          .add("map_topic", &M::map_topic,
               "Flat occupancy grid used when there is no angle-grid stream "
               "(nav_msgs/OccupancyGrid)")
          .add("label_uncertainty_topic", &M::label_uncertainty_topic,
               "Label uncertainty in percent (nav_msgs/OccupancyGrid) for label planners; \"\" "
               "= none")
          .add("decisions_topic", &M::decisions_topic,
               "Every planning decision (vantage_msgs/ExplorationDecision)")
          .add("status_topic", &M::status_topic,
               "Mission state and stop reason (vantage_msgs/ExplorationStatus, latched)");
      return o;
    }();
    return s;
  }
};

/// What every planner shares: the exclusion radii and the robot's clearance.
struct SharedPlannerOptions {
  ExclusionOptions exclusion;
  double robot_radius = 0.2;
  DepthCameraSpec camera;

  static const options::Schema<SharedPlannerOptions>& schema() {
    static const options::Schema<SharedPlannerOptions> s = [] {
      options::Schema<SharedPlannerOptions> o;
      o.nest("", &SharedPlannerOptions::exclusion, ExclusionOptions::schema())
          .add("robot_radius", &SharedPlannerOptions::robot_radius, {0.0, 5.0}, "m",
               "Clearance of goals from non-free cells")
          .nest("camera", &SharedPlannerOptions::camera, DepthCameraSpec::schema());
      return o;
    }();
    return s;
  }
  PlannerCommon common() const { return {exclusion, robot_radius, camera}; }
};

/// The planners of the process and those the .planners indexes of the search path offer.
std::vector<std::string> known_planners() {
  std::vector<std::string> known = GoalSelectorRegistry::instance().names();
  for (const auto& [n, library] : PluginIndex("planners").entries()) {
    if (std::find(known.begin(), known.end(), n) == known.end()) known.push_back(n);
  }
  return known;
}

/// The plugin registered as `name`, opening the library whose .planners index lists it when
/// no library loaded so far provides it.
PlannerResult<GoalSelectorPlugin> find_planner(const std::string& name) {
  if (auto p = GoalSelectorRegistry::instance().find(name)) return p;
  const PluginIndex index("planners");
  if (auto opened = index.open_provider(name); !opened) {
    if (opened.error().code == PluginError::kLibraryLoad) {
      return fail(PlannerError::kUnknownPlanner, "planner '{}': {}", name, opened.error().message);
    }
    return fail(PlannerError::kUnknownPlanner, "unknown planner '{}' (known: {})", name,
                fmt::join(known_planners(), ", "));
  }
  auto p = GoalSelectorRegistry::instance().find(name);
  if (!p) {
    return fail(PlannerError::kUnknownPlanner,
                "planner '{}': its library is listed but does not register it "
                "(VANTAGE_REGISTER_GOAL_SELECTORS)",
                name);
  }
  return p;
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
    kCapturePose,     ///< the capture is done; its pose waits for the robot's transforms
    kSettle,          ///< planning at plan_at_
    kMaps,            ///< planning as soon as the maps it needs arrive
    kNavigateReply,   ///< the navigator has not answered yet
    kNavigationDone,  ///< driving: a terminal status with goal_id_
    kNone,            ///< finished
  };

  bool bind_options();
  /// Ends a done capture at the robot's pose; false while the pose is unknown.
  bool capture_pose_ready();
  /// The selector made from the current planner options, or the reason it cannot be.
  PlannerResult<std::unique_ptr<GoalSelector>> make_selector();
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
  ManagerOptions options_;
  components::RobotFrames& frames_ = options_.frames;
  std::string& planner_name_ = options_.planner;
  double tick_period_ = 0.2;
  double status_period_ = 1.0;
  bool start_requested_ = false;
  std::optional<GoalSelectorPlugin> plugin_;
  std::optional<BoundOptions<SharedPlannerOptions>> shared_;
  std::shared_ptr<OptionBinding> planner_options_;
  std::atomic<bool> rebuild_selector_{false};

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
  Time reply_deadline_{};  ///< of the capture or navigation request under way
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

ExplorationManagerNode::ExplorationManagerNode(const NodeOptions& options)
    : Node("exploration_manager", options) {
  if (!bind_options()) return;
  if (manager_->selector().needs_angle_grid() && options_.angle_grid_topic.empty()) {
    report_configuration_error(fmt::format(
        "planner '{}' needs the angle grid: angle_grid_topic must not be empty", planner_name_));
    return;
  }
  use_angle_grid_ = !options_.angle_grid_topic.empty();

  buffer_ = std::make_unique<tf::TransformBuffer>();
  listener_ = std::make_unique<tf::TransformListener>(*this, *buffer_);
  decision_pub_ = create_publisher<vantage_msgs::msg::ExplorationDecision>(
      options_.decisions_topic, QoS{}.reliable().keep_last(100));
  status_pub_ =
      create_publisher<vantage_msgs::msg::ExplorationStatus>(options_.status_topic, QoS::latched());
  if (use_angle_grid_) {
    follower_.emplace(std::move(*mapping::AngleGridFollower::create()));
    // As the mapper offers them: updates with a history for late joiners, snapshots latched.
    grid_sub_ = create_subscription<vantage_msgs::msg::AngleGrid>(
        options_.angle_grid_topic, QoS{}.reliable().transient_local().keep_last(1000),
        [this](const vantage_msgs::msg::AngleGrid& m) { on_angle_grid(m); });
    full_sub_ = create_subscription<vantage_msgs::msg::AngleGrid>(
        options_.angle_grid_full_topic, QoS::latched(),
        [this](const vantage_msgs::msg::AngleGrid& m) { on_angle_grid(m); });
  }
  flat_sub_ = create_subscription<nav_msgs::msg::OccupancyGrid>(
      options_.map_topic, QoS::latched(), [this](const nav_msgs::msg::OccupancyGrid& m) {
        auto map = convert::from_message(m);
        if (!map) {
          logger().warn("map on {} ignored: {}", flat_sub_->topic(), map.error().message);
          return;
        }
        flat_map_ = std::move(*map);
      });
  if (!options_.label_uncertainty_topic.empty()) {
    label_sub_ = create_subscription<nav_msgs::msg::OccupancyGrid>(
        options_.label_uncertainty_topic, QoS::latched(),
        [this](const nav_msgs::msg::OccupancyGrid& m) {
          auto labels = convert::from_message(m);
          if (!labels) {
            logger().warn("label uncertainty ignored: {}", labels.error().message);
            return;
          }
          labels_ = std::move(*labels);
        });
  }
  capture_status_sub_ = create_subscription<PanoramaStatus>(
      options_.capture_status_topic, QoS{}.reliable().transient_local().keep_last(10),
      [this](const PanoramaStatus& m) { on_capture_status(m); });
  nav_status_sub_ = create_subscription<vantage_msgs::msg::NavigationStatus>(
      options_.navigation_status_topic, QoS{}.reliable().transient_local().keep_last(10),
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
  capture_client_ = create_client<vantage_msgs::srv::CapturePanorama>(options_.capture_service);
  navigate_client_ = create_client<vantage_msgs::srv::NavigateTo>(options_.navigate_service);
  cancel_client_ = create_client<vantage_msgs::srv::CancelNavigation>(options_.cancel_service);
  timer_ = create_timer(from_seconds(tick_period_), [this] { tick(); });
  publish_status();
  logger().info("exploration with planner '{}' (known: {}); maps from {}", planner_name_,
                fmt::join(known_planners(), ", "),
                use_angle_grid_ ? fmt::format("{} + {}", full_sub_->topic(), grid_sub_->topic())
                                : flat_sub_->topic());
}

bool ExplorationManagerNode::bind_options() {
  auto own = bind(*this, "", ManagerOptions::schema());
  auto shared = bind(*this, "", SharedPlannerOptions::schema(), SharedPlannerOptions{},
                     [this](const SharedPlannerOptions&) { rebuild_selector_ = true; });
  if (!own || !shared) return false;
  options_ = own->get();
  shared_ = std::move(shared);
  tick_period_ = 1.0 / options_.tick_rate;

  auto plugin = find_planner(options_.planner);
  if (!plugin) {
    report_configuration_error(plugin.error().message);
    return false;
  }
  plugin_ = std::move(*plugin);
  planner_options_ =
      OptionBinding::bind(*this, options_.planner, plugin_->default_options(),
                          [this](const options::OptionSet&) { rebuild_selector_ = true; });
  if (!planner_options_) return false;
  // A composition may carry the options of several planners and choose one by `planner`.
  for (const std::string& other : known_planners()) {
    if (other == options_.planner) continue;
    for (const auto& o : parameters().take_overrides(other + ".")) {
      logger().debug("{}: {} is for planner '{}', not the chosen '{}'", o.source, o.name, other,
                     options_.planner);
    }
  }

  ExplorationOptions mission = options_.mission;
  mission.budget.time = budget_or_inf(options_.budget_time);
  mission.budget.distance = budget_or_inf(options_.budget_distance);
  mission.budget.panoramas =
      options_.budget_panoramas > 0 ? options_.budget_panoramas : std::numeric_limits<int>::max();
  auto selector = make_selector();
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

PlannerResult<std::unique_ptr<GoalSelector>> ExplorationManagerNode::make_selector() {
  PlannerCommon common = shared_->get().common();
  // A panorama: the turn, then the wait for the mapper to fold it in.
  common.capture_time =
      2.0 * std::numbers::pi / std::max(options_.capture_speed, 1e-3) + options_.settle_time;
  return plugin_->make(planner_options_->values(), common);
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
    if ((options_.autostart || start_requested_) &&
        to_seconds(t - *first_tick_) >= options_.start_delay && pose) {
      if (capture_client_->service_is_ready()) {
        waiting_for_.clear();
        handle(manager_->start(t, *pose));
        return;
      }
      waiting_for_ = fmt::format("the capture service {}", capture_client_->name());
    } else if (!options_.autostart && !start_requested_) {
      waiting_for_ = fmt::format("a message on {} (autostart is off)", start_sub_->topic());
    }
    if (to_seconds(t - last_status_) >= status_period_) publish_status();
    return;
  }
  if (pose) handle(manager_->update(t, *pose));
  if (manager_->state() == MissionState::kFinished) return;
  switch (wait_) {
    case Wait::kCaptureReply:
      if (t >= reply_deadline_) {
        capture_problem(fmt::format("capture {}: no reply from {} within {} s", capture_id_,
                                    capture_client_->name(), options_.reply_timeout));
      }
      break;
    case Wait::kNavigateReply:
      if (t >= reply_deadline_) {
        navigation_done(false, fmt::format("no reply from {} within {} s",
                                           navigate_client_->name(), options_.reply_timeout));
      }
      break;
    case Wait::kCaptureDone:
      if (t >= deadline_) {
        capture_problem(
            fmt::format("capture {} took more than {} s", capture_id_, options_.capture_timeout));
      }
      break;
    case Wait::kCaptureRetry:
      if (t >= retry_at_) request_capture();
      break;
    case Wait::kCapturePose:
      if (!capture_pose_ready() && t >= deadline_) {
        capture_problem(fmt::format("panorama {} done, but {} for {} s", capture_id_,
                                    waiting_for_, options_.reply_timeout));
      }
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
        navigation_done(false, fmt::format("not reached within {} s", options_.navigation_timeout));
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
      plan_at_ = now() + from_seconds(options_.settle_time);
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
  reply_deadline_ = now() + from_seconds(options_.reply_timeout);
  vantage_msgs::srv::CapturePanorama::Request request;
  request.capture_id(capture_id_);
  request.angular_speed(options_.capture_speed);
  const std::uint64_t id = capture_id_;
  const bool sent = capture_client_->async_send_request(
      request, [this, id](std::shared_ptr<const vantage_msgs::srv::CapturePanorama::Response> r) {
        if (wait_ != Wait::kCaptureReply || id != capture_id_) return;
        if (!r || !r->accepted()) {
          capture_problem(fmt::format("capture {} refused: {}", id, r ? r->message() : "no reply"));
          return;
        }
        wait_ = Wait::kCaptureDone;
        deadline_ = now() + from_seconds(options_.capture_timeout);
        logger().info("capturing panorama {} (attempt {})", id, capture_attempts_);
      });
  if (!sent) {
    capture_problem(fmt::format("capture service {} is not available", capture_client_->name()));
  }
}

void ExplorationManagerNode::capture_problem(const std::string& why) {
  if (capture_attempts_ >= options_.capture_max_attempts) {
    logger().error("{}; giving up after {} attempts", why, capture_attempts_);
    handle(manager_->capture_failed(now(), why));
    return;
  }
  logger().warn("{}; asking again in {} s", why, options_.capture_retry);
  wait_ = Wait::kCaptureRetry;
  retry_at_ = now() + from_seconds(options_.capture_retry);
}

void ExplorationManagerNode::on_capture_status(const PanoramaStatus& msg) {
  // A capture asked again (its reply was lost) may still have run: its DONE counts.
  if (msg.capture_id() != capture_id_ ||
      (wait_ != Wait::kCaptureDone && wait_ != Wait::kCaptureReply &&
       wait_ != Wait::kCaptureRetry)) {
    return;
  }
  if (msg.state() == panorama_state::DONE) {
    // The robot stands where it turned: its pose is the panorama's, once the transforms are
    // here (after a cut link they come a moment after the status).
    wait_ = Wait::kCapturePose;
    deadline_ = now() + from_seconds(options_.reply_timeout);
    capture_pose_ready();
  } else if (msg.state() == panorama_state::FAILED && wait_ != Wait::kCaptureRetry) {
    capture_problem(fmt::format("capture {} failed: {}", capture_id_, msg.message()));
  }
}

bool ExplorationManagerNode::capture_pose_ready() {
  const std::optional<Pose2> pose = robot_pose();
  if (!pose) return false;
  capture_poses_.push_back(*pose);
  handle(manager_->capture_finished(now(), *pose));
  return true;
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
  if (rebuild_selector_.exchange(false)) {
    if (auto selector = make_selector()) {
      manager_->replace_selector(std::move(*selector));
      logger().info("planner '{}' rebuilt with its new parameters", planner_name_);
    } else {
      logger().error("planner '{}' keeps its options: {}", planner_name_, selector.error().message);
    }
  }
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
  reply_deadline_ = now() + from_seconds(options_.reply_timeout);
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
        deadline_ = options_.navigation_timeout > 0.0
                        ? now() + from_seconds(options_.navigation_timeout)
                        : Time();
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
        std::min(d.candidates.size(), static_cast<std::size_t>(options_.max_published_candidates));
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
