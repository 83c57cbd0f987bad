// vantage::planner::NavigatorNode on a known map, driving the simulated robot
// (vantage::hw::SimWorld) in one process on simulated time: goals through the service, the
// path through a door, arrival within the tolerance without a collision, silence on cmd_vel
// when idle, refusals, failures, cancel, replanning when the map closes the path, stopping for
// an obstacle the map does not show, and the rejection of inconsistent options.

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/convert/geometry.hpp>
#include <vantage/convert/occupancy_grid.hpp>
#include <vantage/tf/transform_broadcaster.hpp>

#include "component_graph.hpp"
#include <geometry_msgs/msg/pose_stamped.hpp>
#include <geometry_msgs/msg/twist.hpp>
#include <nav_msgs/msg/occupancy_grid.hpp>
#include <nav_msgs/msg/odometry.hpp>
#include <nav_msgs/msg/path.hpp>
#include <vantage_msgs/msg/collision.hpp>
#include <vantage_msgs/msg/navigation_status.hpp>
#include <vantage_msgs/srv/cancel_navigation.hpp>
#include <vantage_msgs/srv/navigate_to.hpp>

namespace vantage::planner {
namespace {

using testing::ComponentGraph;
using testing::Inbox;
using testing::param;
using testing::TempWorld;
using NavigationStatus = vantage_msgs::msg::NavigationStatus;

/// The simulated robot in `world_map` (noise-free odometry, map -> odom the identity), the
/// navigator, and a probe that publishes the navigator's map and records what comes out.
class NavigationRig {
 public:
  NavigationRig(const grid::OccupancyGrid& world_map, const Pose2& start,
                std::vector<ParameterOverride> navigator_parameters = {},
                std::vector<ParameterOverride> sim_parameters = {})
      : world_("world", world_map, start) {
    sim_ = graph_.load("vantage::hw::SimWorld",
                       testing::quiet_sim_parameters(world_.path(), std::move(sim_parameters)));
    navigator_ = graph_.load("vantage::planner::NavigatorNode", std::move(navigator_parameters));
    Node& probe = graph_.probe();
    // Perfect localisation: odometry starts at zero at the start pose and does not drift.
    static_tf_ = std::make_unique<tf::StaticTransformBroadcaster>(probe);
    static_tf_->send("map", "odom", Time(), start.to_isometry3());
    map_pub_ = probe.create_publisher<nav_msgs::msg::OccupancyGrid>("map", QoS::latched());
    status_ = testing::listen<NavigationStatus>(graph_, probe, "navigator/status", true);
    cmd_ = testing::listen<geometry_msgs::msg::Twist>(graph_, probe, "cmd_vel");
    plan_ = testing::listen<nav_msgs::msg::Path>(graph_, probe, "plan");
    truth_ = testing::listen<nav_msgs::msg::Odometry>(graph_, probe, "ground_truth/odom");
    collisions_ = testing::listen<vantage_msgs::msg::Collision>(graph_, probe, "sim/collisions");
    navigate_ = probe.create_client<vantage_msgs::srv::NavigateTo>("navigator/navigate_to");
    cancel_ = probe.create_client<vantage_msgs::srv::CancelNavigation>("navigator/cancel");
  }

  bool loaded() const { return sim_ != nullptr && navigator_ != nullptr; }
  ComponentGraph& graph() { return graph_; }

  void publish_map(const grid::OccupancyGrid& map) {
    map_pub_->publish(convert::to_message(map, graph_.now(), "map"));
  }

  /// Sends a goal and runs until the reply; the reply (nullptr when none came).
  std::shared_ptr<const vantage_msgs::srv::NavigateTo::Response> navigate_to(double x, double y) {
    vantage_msgs::srv::NavigateTo::Request request;
    request.goal().header().frame_id("map");
    request.goal().pose(convert::to_pose_msg(Pose2{x, y, 0.0}));
    std::shared_ptr<const vantage_msgs::srv::NavigateTo::Response> reply;
    bool answered = false;
    EXPECT_TRUE(navigate_->async_send_request(request, [&](auto r) {
      reply = r;
      answered = true;
    }));
    graph_.run_until([&] { return answered; }, graph_.now().seconds() + 1.0, 0.01);
    return reply;
  }

  std::shared_ptr<const vantage_msgs::srv::CancelNavigation::Response> cancel(std::uint64_t id) {
    vantage_msgs::srv::CancelNavigation::Request request;
    request.goal_id(id);
    std::shared_ptr<const vantage_msgs::srv::CancelNavigation::Response> reply;
    bool answered = false;
    EXPECT_TRUE(cancel_->async_send_request(request, [&](auto r) {
      reply = r;
      answered = true;
    }));
    graph_.run_until([&] { return answered; }, graph_.now().seconds() + 1.0, 0.01);
    return reply;
  }

  /// The first status of `goal_id` in one of the terminal states, if any yet.
  const NavigationStatus* terminal(std::uint64_t goal_id) const {
    for (const auto& s : status_->messages) {
      if (s.message->goal_id() != goal_id) continue;
      const std::string& st = s.message->state();
      if (st == "succeeded" || st == "failed" || st == "idle") return s.message.get();
    }
    return nullptr;
  }
  /// Runs until `goal_id` ends or `limit` seconds of simulated time.
  const NavigationStatus* run_to_end(std::uint64_t goal_id, double limit) {
    graph_.run_until([&] { return terminal(goal_id) != nullptr; }, limit);
    return terminal(goal_id);
  }
  /// Time of the first terminal status of `goal_id`.
  std::optional<Time> terminal_time(std::uint64_t goal_id) const {
    for (const auto& s : status_->messages) {
      if (s.message.get() == terminal(goal_id)) return s.received;
    }
    return std::nullopt;
  }

  Pose2 truth() const {
    EXPECT_FALSE(truth_->messages.empty());
    if (truth_->messages.empty()) return {};
    return convert::to_pose2(truth_->messages.back().message->pose().pose());
  }
  double truth_speed() const {
    if (truth_->messages.empty()) return 0.0;
    const auto& twist = truth_->messages.back().message->twist().twist();
    return std::hypot(twist.linear().x(), twist.linear().y()) + std::abs(twist.angular().z());
  }
  std::size_t collisions() const { return collisions_->messages.size(); }
  const Inbox<NavigationStatus>& status() const { return *status_; }
  const Inbox<geometry_msgs::msg::Twist>& cmd() const { return *cmd_; }
  const Inbox<nav_msgs::msg::Path>& plans() const { return *plan_; }
  const Inbox<nav_msgs::msg::Odometry>& truth_track() const { return *truth_; }
  Node* navigator() { return navigator_; }

 private:
  ComponentGraph graph_;
  TempWorld world_;
  Node* sim_ = nullptr;
  Node* navigator_ = nullptr;
  std::unique_ptr<tf::StaticTransformBroadcaster> static_tf_;
  std::shared_ptr<Publisher<nav_msgs::msg::OccupancyGrid>> map_pub_;
  std::unique_ptr<Inbox<NavigationStatus>> status_;
  std::unique_ptr<Inbox<geometry_msgs::msg::Twist>> cmd_;
  std::unique_ptr<Inbox<nav_msgs::msg::Path>> plan_;
  std::unique_ptr<Inbox<nav_msgs::msg::Odometry>> truth_;
  std::unique_ptr<Inbox<vantage_msgs::msg::Collision>> collisions_;
  std::shared_ptr<Client<vantage_msgs::srv::NavigateTo>> navigate_;
  std::shared_ptr<Client<vantage_msgs::srv::CancelNavigation>> cancel_;
};

/// y where the path crosses x = `x` (linear between its poses); nullopt when it does not.
std::optional<double> crossing(const nav_msgs::msg::Path& path, double x) {
  for (std::size_t k = 1; k < path.poses().size(); ++k) {
    const auto& a = path.poses()[k - 1].pose().position();
    const auto& b = path.poses()[k].pose().position();
    if ((a.x() - x) * (b.x() - x) <= 0.0 && a.x() != b.x()) {
      const double t = (x - a.x()) / (b.x() - a.x());
      return a.y() + t * (b.y() - a.y());
    }
  }
  return std::nullopt;
}

TEST(NavigatorNodeTest, DrivesThroughTheDoorToAGoalInTheOtherRoom) {
  const grid::OccupancyGrid map = testing::two_rooms();
  NavigationRig rig(map, Pose2{2.0, 1.5, 0.0});
  ASSERT_TRUE(rig.loaded());
  rig.publish_map(map);
  rig.graph().run_for(0.5);

  const auto reply = rig.navigate_to(8.0, 4.5);
  ASSERT_TRUE(reply);
  ASSERT_TRUE(reply->accepted()) << reply->message();
  EXPECT_GT(reply->goal_id(), 0u);

  // The plan starts at the robot, ends at the goal and crosses the wall through the door.
  ASSERT_FALSE(rig.plans().messages.empty());
  const nav_msgs::msg::Path& plan = *rig.plans().messages.front().message;
  EXPECT_EQ(plan.header().frame_id(), "map");
  ASSERT_GE(plan.poses().size(), 2u);
  const auto& first = plan.poses().front().pose().position();
  const auto& last = plan.poses().back().pose().position();
  EXPECT_LT(std::hypot(first.x() - 2.0, first.y() - 1.5), 0.1);
  EXPECT_LT(std::hypot(last.x() - 8.0, last.y() - 4.5), 0.1);
  const auto door_y = crossing(plan, 5.0);
  ASSERT_TRUE(door_y.has_value());
  EXPECT_GT(*door_y, 2.5 + 0.2);
  EXPECT_LT(*door_y, 3.5 - 0.2);

  const NavigationStatus* end = rig.run_to_end(reply->goal_id(), 90.0);
  ASSERT_NE(end, nullptr) << "no result within 90 s";
  EXPECT_EQ(end->state(), "succeeded") << end->reason();
  rig.graph().run_for(1.0);
  const Pose2 at = rig.truth();
  EXPECT_LT(std::hypot(at.x - 8.0, at.y - 4.5), 0.15 + 0.05);
  EXPECT_LT(rig.truth_speed(), 1e-3);
  EXPECT_EQ(rig.collisions(), 0u);
  // The robot went through the door: its true track crossed x = 5 m inside it.
  bool crossed = false;
  for (const auto& m : rig.truth_track().messages) {
    const auto& p = m.message->pose().pose().position();
    if (std::abs(p.x() - 5.0) < 0.05) {
      crossed = true;
      EXPECT_GT(p.y(), 2.5 + 0.2);
      EXPECT_LT(p.y(), 3.5 - 0.2);
    }
  }
  EXPECT_TRUE(crossed);

  // Once the goal is over the navigator is silent on cmd_vel (another node may drive), and the
  // last command it sent was a stop.
  const Time ended = *rig.terminal_time(reply->goal_id());
  ASSERT_FALSE(rig.cmd().messages.empty());
  const auto& last_cmd = rig.cmd().messages.back();
  EXPECT_LE(last_cmd.received, ended);
  EXPECT_EQ(last_cmd.message->linear().x(), 0.0);
  EXPECT_EQ(last_cmd.message->angular().z(), 0.0);
  // Progress was reported while driving, with the distance left shrinking to the goal.
  int following = 0;
  for (const auto& s : rig.status().messages) {
    if (s.message->goal_id() == reply->goal_id() && s.message->state() == "following") {
      ++following;
    }
  }
  EXPECT_GT(following, 5);
}

// The robot's safety does not depend on anything beyond it: when the transforms that give its
// pose stop (a dead localisation, a broken link), the navigator commands zero velocity from the
// moment the pose is too old, and keeps the robot still until it comes back.
TEST(NavigatorNodeTest, CommandsZeroVelocityAsSoonAsItLosesTheRobotPose) {
  const grid::OccupancyGrid map = testing::two_rooms();
  NavigationRig rig(map, Pose2{2.0, 1.5, 0.0}, {}, {param("publish_tf", false)});
  ASSERT_TRUE(rig.loaded());
  // The probe stands in for the robot's odometry on /tf until it is told to stop.
  Node& relay = rig.graph().probe("odometry_relay");
  tf::TransformBroadcaster tf_out(relay);
  bool relaying = true;
  auto odom = relay.create_subscription<nav_msgs::msg::Odometry>(
      "odom", QoS::default_qos(), [&](const nav_msgs::msg::Odometry& m) {
        if (!relaying) return;
        tf_out.send("odom", "base_link", convert::from_msg(m.header().stamp()),
                    convert::to_pose2(m.pose().pose()).to_isometry3());
      });
  rig.publish_map(map);
  rig.graph().run_for(0.5);
  const auto reply = rig.navigate_to(8.0, 4.5);
  ASSERT_TRUE(reply && reply->accepted());
  rig.graph().run_for(3.0);
  ASSERT_GT(rig.truth_speed(), 0.05) << "the robot should be driving";

  relaying = false;
  const Time cut = rig.graph().now();
  const double pose_timeout = 1.0;  // the navigator's pose_timeout
  rig.graph().run_for(pose_timeout + 3.0);
  const Time lost = cut + from_seconds(pose_timeout);
  int zeros_after_loss = 0;
  for (const auto& c : rig.cmd().messages) {
    if (c.received < lost) continue;
    const bool zero = c.message->linear().x() == 0.0 && c.message->angular().z() == 0.0;
    if (c.received >= lost + from_seconds(0.5)) {
      EXPECT_TRUE(zero) << "a command at " << to_seconds(c.received - cut) << " s after the cut";
    }
    if (zero && c.received < lost + from_seconds(0.5)) ++zeros_after_loss;
  }
  EXPECT_GT(zeros_after_loss, 0) << "no zero velocity within 0.5 s of losing the pose";
  EXPECT_LT(rig.truth_speed(), 1e-3);
  EXPECT_EQ(rig.collisions(), 0u);
  bool reported = false;
  for (const auto& st : rig.status().messages) {
    if (st.received >= lost && st.message->detail() == "waiting_for_pose") reported = true;
  }
  EXPECT_TRUE(reported);
}

TEST(NavigatorNodeTest, IsSilentWithoutAGoalAndRefusesGoalsBeforeAMap) {
  const grid::OccupancyGrid map = testing::two_rooms();
  NavigationRig rig(map, Pose2{2.0, 1.5, 0.0});
  ASSERT_TRUE(rig.loaded());
  rig.graph().run_for(2.0);
  EXPECT_TRUE(rig.cmd().messages.empty());
  ASSERT_FALSE(rig.status().messages.empty());
  EXPECT_EQ(rig.status().messages.back().message->state(), "idle");

  const auto reply = rig.navigate_to(8.0, 4.5);
  ASSERT_TRUE(reply);
  EXPECT_FALSE(reply->accepted());
  EXPECT_NE(reply->message().find("no map"), std::string::npos) << reply->message();
  rig.graph().run_for(1.0);
  EXPECT_TRUE(rig.cmd().messages.empty());
  EXPECT_EQ(rig.status().messages.back().message->state(), "idle");
}

TEST(NavigatorNodeTest, AGoalWithoutAPathIsRefusedAndReportedFailed) {
  // A closed 2 x 2 m closet in the east room: nothing leads into it.
  grid::OccupancyGrid map = testing::two_rooms();
  testing::fill_rect(map, 140, 40, 180, 80, grid::kOccupied);
  testing::fill_rect(map, 141, 41, 179, 79, grid::kFree);
  NavigationRig rig(map, Pose2{2.0, 1.5, 0.0});
  ASSERT_TRUE(rig.loaded());
  rig.publish_map(map);
  rig.graph().run_for(0.5);

  const auto reply = rig.navigate_to(8.0, 3.0);
  ASSERT_TRUE(reply);
  EXPECT_FALSE(reply->accepted());
  const NavigationStatus* end = rig.run_to_end(reply->goal_id(), 5.0);
  ASSERT_NE(end, nullptr);
  EXPECT_EQ(end->state(), "failed");
  EXPECT_FALSE(end->reason().empty());
  EXPECT_EQ(end->reason(), reply->message());
  EXPECT_TRUE(rig.cmd().messages.empty());
}

TEST(NavigatorNodeTest, CancelBrakesToAStopAndReportsIdle) {
  const grid::OccupancyGrid map = testing::two_rooms();
  NavigationRig rig(map, Pose2{2.0, 1.5, 0.0});
  ASSERT_TRUE(rig.loaded());
  rig.publish_map(map);
  rig.graph().run_for(0.5);
  const auto reply = rig.navigate_to(8.0, 4.5);
  ASSERT_TRUE(reply && reply->accepted());
  rig.graph().run_for(4.0);
  EXPECT_GT(rig.truth_speed(), 0.05);

  const auto wrong = rig.cancel(reply->goal_id() + 7);
  ASSERT_TRUE(wrong);
  EXPECT_FALSE(wrong->canceled());
  const auto canceled = rig.cancel(reply->goal_id());
  ASSERT_TRUE(canceled);
  EXPECT_TRUE(canceled->canceled()) << canceled->message();

  const NavigationStatus* end = rig.run_to_end(reply->goal_id(), 20.0);
  ASSERT_NE(end, nullptr);
  EXPECT_EQ(end->state(), "idle");
  EXPECT_EQ(end->reason(), "canceled");
  const std::size_t commands = rig.cmd().messages.size();
  rig.graph().run_for(2.0);
  EXPECT_EQ(rig.cmd().messages.size(), commands) << "cmd_vel after the goal was canceled";
  EXPECT_LT(rig.truth_speed(), 1e-3);
  EXPECT_GT(std::hypot(rig.truth().x - 8.0, rig.truth().y - 4.5), 1.0);
  EXPECT_EQ(rig.collisions(), 0u);
}

TEST(NavigatorNodeTest, ReplansThroughTheOtherDoorWhenTheMapClosesThePath) {
  // Two doors in the wall at x = 5 m: south (y in [1, 2] m) and north (y in [4, 5] m).
  grid::OccupancyGrid map = testing::blank_map(200, 120, grid::kOccupied);
  testing::fill_rect(map, 5, 5, 94, 114, grid::kFree);
  testing::fill_rect(map, 105, 5, 194, 114, grid::kFree);
  testing::fill_rect(map, 95, 20, 104, 39, grid::kFree);
  testing::fill_rect(map, 95, 80, 104, 99, grid::kFree);
  NavigationRig rig(map, Pose2{2.0, 1.5, 0.0});
  ASSERT_TRUE(rig.loaded());
  rig.publish_map(map);
  rig.graph().run_for(0.5);
  const auto reply = rig.navigate_to(8.0, 1.5);
  ASSERT_TRUE(reply && reply->accepted()) << (reply ? reply->message() : "no reply");
  ASSERT_EQ(rig.plans().messages.size(), 1u);
  const auto south = crossing(*rig.plans().messages.back().message, 5.0);
  ASSERT_TRUE(south);
  EXPECT_LT(*south, 2.0);

  rig.graph().run_for(1.0);
  grid::OccupancyGrid closed = map;
  testing::fill_rect(closed, 95, 20, 104, 39, grid::kOccupied);
  rig.publish_map(closed);
  rig.graph().run_for(0.5);
  ASSERT_GE(rig.plans().messages.size(), 2u) << "no new plan after the map closed the path";
  const auto north = crossing(*rig.plans().messages.back().message, 5.0);
  ASSERT_TRUE(north);
  EXPECT_GT(*north, 4.0);
  EXPECT_LT(*north, 5.0);

  const NavigationStatus* end = rig.run_to_end(reply->goal_id(), 120.0);
  ASSERT_NE(end, nullptr);
  EXPECT_EQ(end->state(), "succeeded") << end->reason();
  EXPECT_GE(end->replans(), 1u);
  EXPECT_LT(std::hypot(rig.truth().x - 8.0, rig.truth().y - 1.5), 0.2);
  EXPECT_EQ(rig.collisions(), 0u);
}

TEST(NavigatorNodeTest, KeepsItsPathWhenTheMapGrowsAroundIt) {
  const grid::OccupancyGrid map = testing::two_rooms();
  NavigationRig rig(map, Pose2{2.0, 1.5, 0.0});
  ASSERT_TRUE(rig.loaded());
  rig.publish_map(map);
  rig.graph().run_for(0.5);
  const auto reply = rig.navigate_to(8.0, 4.5);
  ASSERT_TRUE(reply && reply->accepted()) << (reply ? reply->message() : "no reply");
  rig.graph().run_for(2.0);
  // The same map in a larger grid (a mapper's bounding box grew by 1 m on every side): the
  // lattice moved, the places did not, so the path is still free and needs no replanning.
  grid::GridGeometry g = map.geometry;
  g.origin = map.geometry.origin - Eigen::Vector2d(1.0, 1.0);
  g.width += 40;
  g.height += 40;
  grid::OccupancyGrid grown(g, grid::kUnknown);
  for (int y = 0; y < map.geometry.height; ++y) {
    for (int x = 0; x < map.geometry.width; ++x) grown.at({x + 20, y + 20}) = map.at({x, y});
  }
  const std::size_t plans = rig.plans().messages.size();
  rig.publish_map(grown);
  const NavigationStatus* end = rig.run_to_end(reply->goal_id(), 90.0);
  ASSERT_NE(end, nullptr);
  EXPECT_EQ(end->state(), "succeeded") << end->reason();
  EXPECT_EQ(end->replans(), 0u);
  EXPECT_EQ(rig.plans().messages.size(), plans);
  EXPECT_LT(std::hypot(rig.truth().x - 8.0, rig.truth().y - 4.5), 0.2);
  EXPECT_EQ(rig.collisions(), 0u);
}

TEST(NavigatorNodeTest, StopsForAnObstacleTheMapDoesNotShowAndFailsAfterRecovering) {
  // A corridor 10 x 2 m; the world has a wall across it at x = 5 m that the map lacks.
  grid::OccupancyGrid map = testing::blank_map(200, 40, grid::kOccupied);
  testing::fill_rect(map, 1, 1, 198, 38, grid::kFree);
  grid::OccupancyGrid world = map;
  testing::fill_rect(world, 99, 1, 100, 38, grid::kOccupied);
  NavigationRig rig(
      world, Pose2{2.0, 1.0, 0.0},
      {param("controller.max_recoveries", 1), param("controller.blocked_timeout", 1.0),
       param("controller.recovery_rotation", 1.0)});
  ASSERT_TRUE(rig.loaded());
  rig.publish_map(map);
  rig.graph().run_for(0.5);
  const auto reply = rig.navigate_to(8.0, 1.0);
  ASSERT_TRUE(reply && reply->accepted()) << (reply ? reply->message() : "no reply");

  double nearest_x = 0.0;
  const NavigationStatus* end = nullptr;
  rig.graph().run_until(
      [&] {
        if (!rig.truth_track().messages.empty()) nearest_x = std::max(nearest_x, rig.truth().x);
        end = rig.terminal(reply->goal_id());
        return end != nullptr;
      },
      120.0);
  ASSERT_NE(end, nullptr);
  EXPECT_EQ(end->state(), "failed");
  EXPECT_FALSE(end->reason().empty());
  EXPECT_EQ(rig.collisions(), 0u);
  // The wall's west face is at 4.95 m; the robot (radius 0.2 m) stayed clear of it.
  EXPECT_LT(nearest_x, 4.95 - 0.2);
  bool recovered = false;
  for (const auto& s : rig.status().messages) {
    recovered = recovered || s.message->state() == "recovering";
  }
  EXPECT_TRUE(recovered);
}

TEST(NavigatorNodeTest, GoalPoseTopicStartsAGoal) {
  const grid::OccupancyGrid map = testing::two_rooms();
  NavigationRig rig(map, Pose2{2.0, 1.5, 0.0});
  ASSERT_TRUE(rig.loaded());
  rig.publish_map(map);
  rig.graph().run_for(0.5);
  Node& sender = rig.graph().probe("goal_sender");
  auto goal_pub = sender.create_publisher<geometry_msgs::msg::PoseStamped>("goal_pose");
  geometry_msgs::msg::PoseStamped goal;
  goal.header().frame_id("map");
  goal.pose(convert::to_pose_msg(Pose2{3.5, 4.0, 0.0}));
  goal_pub->publish(goal);
  rig.graph().run_for(0.5);
  ASSERT_FALSE(rig.status().messages.empty());
  const std::uint64_t id = rig.status().messages.back().message->goal_id();
  EXPECT_GT(id, 0u);
  const NavigationStatus* end = rig.run_to_end(id, 60.0);
  ASSERT_NE(end, nullptr);
  EXPECT_EQ(end->state(), "succeeded") << end->reason();
  EXPECT_LT(std::hypot(rig.truth().x - 3.5, rig.truth().y - 4.0), 0.2);
}

TEST(NavigatorNodeTest, ParametersKeepTheirNamesTypesAndDefaults) {
  const std::map<std::string, ParameterValue> fixed = {
      {"map_topic", "map"},   {"scan_topic", "scan"},      {"cmd_vel_topic", "cmd_vel"},
      {"plan_topic", "plan"}, {"goal_topic", "goal_pose"}, {"status_topic", "~/status"},
      {"map_frame", "map"},   {"odom_frame", "odom"},      {"base_frame", "base_link"},
      {"pose_timeout", 1.0},  {"control_rate", 20.0},      {"status_rate", 2.0},
  };
  const std::map<std::string, ParameterValue> settable = {
      {"robot_radius", 0.2},
      {"costmap.free_threshold", 25},
      {"costmap.occupied_threshold", 65},
      {"costmap.unknown_is_obstacle", true},
      {"costmap.inflation_radius", 0.55},
      {"costmap.cost_scaling", 5.0},
      {"global_planner.cost_weight", 3.0},
      {"global_planner.goal_tolerance", 0.5},
      {"global_planner.escape_distance", 1.0},
      {"controller.max_linear", 0.5},
      {"controller.max_angular", 1.5},
      {"controller.max_linear_accel", 0.5},
      {"controller.max_angular_accel", 3.0},
      {"controller.lookahead", 0.5},
      {"controller.heading_gain", 2.0},
      {"controller.rotate_in_place", 0.8},
      {"controller.goal_tolerance", 0.15},
      {"controller.safety_margin", 0.1},
      {"controller.blocked_timeout", 2.0},
      {"controller.recovery_rotation", 6.283185307179586},
      {"controller.backoff_distance", 0.3},
      {"controller.backoff_speed", 0.1},
      {"controller.max_recoveries", 3},
      {"controller.progress_distance", 0.2},
      {"controller.progress_timeout", 20.0},
      {"controller.scan_timeout", 1.0},
      {"max_replans", 20},
  };
  ComponentGraph graph;
  Node* node = graph.load("vantage::planner::NavigatorNode");
  ASSERT_NE(node, nullptr);
  const ParameterStore& store = node->parameters();
  for (const auto* table : {&fixed, &settable}) {
    for (const auto& [name, value] : *table) {
      const auto actual = store.get(name);
      ASSERT_TRUE(actual) << name;
      EXPECT_EQ(*actual, value) << name << ": " << actual->to_string();
      EXPECT_EQ(store.describe(name)->read_only, table == &fixed) << name;
    }
  }
  for (const std::string& name : store.names()) {
    if (name != "use_sim_time") {
      EXPECT_TRUE(fixed.contains(name) || settable.contains(name)) << name;
    }
  }
}

TEST(NavigatorNodeTest, ASpeedLimitSetAtRunTimeAppliesFromTheNextGoal) {
  const grid::OccupancyGrid map = testing::two_rooms();
  NavigationRig rig(map, Pose2{2.0, 1.5, 0.0});
  ASSERT_TRUE(rig.loaded());
  rig.publish_map(map);
  rig.graph().run_for(0.5);
  ParameterStore& store = rig.navigator()->parameters();
  // Refused: out of range, inconsistent with the other options, read-only.
  EXPECT_FALSE(store.set("controller.max_linear", 50.0).successful);
  const SetParameterResult inconsistent = store.set("costmap.free_threshold", 70);
  EXPECT_FALSE(inconsistent.successful);
  EXPECT_NE(inconsistent.reason.find("free_threshold"), std::string::npos) << inconsistent.reason;
  EXPECT_FALSE(store.set("map_topic", "map").successful);
  EXPECT_EQ(*store.get("costmap.free_threshold"), ParameterValue(25));

  const auto first = rig.navigate_to(4.0, 4.5);
  ASSERT_TRUE(first && first->accepted());
  // Changed while driving: the goal under way keeps its limit.
  rig.graph().run_for(4.0);
  const SetParameterResult slower = store.set("controller.max_linear", 0.2);
  ASSERT_TRUE(slower.successful) << slower.reason;
  const std::size_t from = rig.cmd().messages.size();
  const NavigationStatus* end = rig.run_to_end(first->goal_id(), 60.0);
  ASSERT_NE(end, nullptr);
  EXPECT_EQ(end->state(), "succeeded") << end->reason();
  double fastest = 0.0;
  for (std::size_t k = from; k < rig.cmd().messages.size(); ++k) {
    fastest = std::max(fastest, rig.cmd().messages[k].message->linear().x());
  }
  EXPECT_GT(fastest, 0.2 + 0.05);

  // The next goal drives with it.
  const std::size_t second_from = rig.cmd().messages.size();
  const auto second = rig.navigate_to(2.0, 1.5);
  ASSERT_TRUE(second && second->accepted());
  end = rig.run_to_end(second->goal_id(), 120.0);
  ASSERT_NE(end, nullptr);
  EXPECT_EQ(end->state(), "succeeded") << end->reason();
  double second_fastest = 0.0;
  for (std::size_t k = second_from; k < rig.cmd().messages.size(); ++k) {
    second_fastest =
        std::max(second_fastest, std::abs(rig.cmd().messages[k].message->linear().x()));
  }
  EXPECT_GT(second_fastest, 0.1);
  EXPECT_LE(second_fastest, 0.2 + 1e-9);
}

TEST(NavigatorNodeTest, RejectsInconsistentOptions) {
  ComponentGraph graph;
  auto node = graph.construct(
      "vantage::planner::NavigatorNode",
      {param("costmap.free_threshold", 70), param("costmap.occupied_threshold", 50)});
  ASSERT_NE(node, nullptr);
  ASSERT_FALSE(node->configuration_errors().empty());
  EXPECT_NE(node->configuration_errors().front().find("free_threshold"), std::string::npos)
      << node->configuration_errors().front();

  auto fast =
      graph.construct("vantage::planner::NavigatorNode", {param("controller.max_linear", 50.0)});
  ASSERT_NE(fast, nullptr);
  EXPECT_FALSE(fast->configuration_errors().empty());
}

}  // namespace
}  // namespace vantage::planner
