// vantage::planner::ExplorationManagerNode: whole missions on a small simulated world with the
// real components (SimWorld, AngleGridMapper, PanoramaCapture, NavigatorNode) in one process on
// simulated time, and the manager's own decisions: the stop reasons, every decision published,
// the latched status, cmd_vel arbitration with the capture, capture failures, the stop request,
// a selector added by name that reads the label uncertainty, and rejected configurations.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/convert/geometry.hpp>
#include <vantage/convert/occupancy_grid.hpp>
#include <vantage/planner/goal_selector.hpp>
#include <vantage/planner/planners.hpp>
#include <vantage/tf/transform_broadcaster.hpp>

#include "component_graph.hpp"
#include <geometry_msgs/msg/twist.hpp>
#include <nav_msgs/msg/occupancy_grid.hpp>
#include <std_msgs/msg/empty.hpp>
#include <vantage_msgs/msg/collision.hpp>
#include <vantage_msgs/msg/exploration_decision.hpp>
#include <vantage_msgs/msg/exploration_status.hpp>
#include <vantage_msgs/msg/navigation_status.hpp>
#include <vantage_msgs/msg/panorama_status.hpp>
#include <vantage_msgs/srv/capture_panorama.hpp>

namespace vantage::planner {
namespace {

using testing::ComponentGraph;
using testing::Inbox;
using testing::param;
using testing::TempWorld;
using ExplorationStatus = vantage_msgs::msg::ExplorationStatus;
using ExplorationDecision = vantage_msgs::msg::ExplorationDecision;
using PanoramaStatus = vantage_msgs::msg::PanoramaStatus;
namespace panorama_state = vantage_msgs::msg::PanoramaStatus_Constants;

/// A small, cheap camera (the capture renders only while it turns) and drift-free odometry.
std::vector<ParameterOverride> sim_parameters(const std::string& world) {
  return testing::quiet_sim_parameters(
      world, {param("camera.width", 80), param("camera.height", 60), param("camera.rate", 10.0)});
}

/// Everything a mission needs on simulated time, and a probe recording the outcome.
class MissionRig {
 public:
  MissionRig(const grid::OccupancyGrid& world_map, const Pose2& start,
             std::vector<ParameterOverride> manager_parameters)
      : world_("world", world_map, start) {
    loaded_ = graph_.load("vantage::hw::SimWorld", sim_parameters(world_.path())) != nullptr;
    // One beam per panorama column (1 degree): the few columns of this cheap panorama.
    loaded_ = loaded_ && graph_.load("vantage::mapping::AngleGridMapper",
                                     {param("panorama_columns_per_beam", 1)}) != nullptr;
    loaded_ = loaded_ &&
              graph_.load("vantage::mapping::PanoramaCapture", {param("columns", 360)}) != nullptr;
    loaded_ = loaded_ && graph_.load("vantage::planner::NavigatorNode", {}) != nullptr;
    manager_parameters.push_back(param("capture.angular_speed", 1.0));
    manager_parameters.push_back(param("start_delay", 0.5));
    loaded_ = loaded_ && graph_.load("vantage::planner::ExplorationManagerNode",
                                     std::move(manager_parameters)) != nullptr;
    Node& probe = graph_.probe();
    // Perfect localisation: odometry starts at zero at the start pose and does not drift.
    static_tf_ = std::make_unique<tf::StaticTransformBroadcaster>(probe);
    static_tf_->send("map", "odom", Time(), start.to_isometry3());
    // Perfect mapping: the navigator drives on the world's own map where SLAM's would be.
    map_pub_ = probe.create_publisher<nav_msgs::msg::OccupancyGrid>("map", QoS::latched());
    map_pub_->publish(convert::to_message(world_map, Time(), "map"));
    status_ = testing::listen<ExplorationStatus>(graph_, probe, "exploration/status", true);
    decisions_ = testing::listen<ExplorationDecision>(graph_, probe, "exploration/decisions");
    captures_ = testing::listen<PanoramaStatus>(graph_, probe, "panorama/status", true);
    navigation_ = testing::listen<vantage_msgs::msg::NavigationStatus>(graph_, probe,
                                                                       "navigator/status", true);
    cmd_ = testing::listen<geometry_msgs::msg::Twist>(graph_, probe, "cmd_vel");
    collisions_ = testing::listen<vantage_msgs::msg::Collision>(graph_, probe, "sim/collisions");
    flat_ = testing::listen<nav_msgs::msg::OccupancyGrid>(graph_, probe, "angle_grid/flat", true);
  }

  bool loaded() const { return loaded_; }
  ComponentGraph& graph() { return graph_; }
  const ExplorationStatus* last_status() const {
    return status_->messages.empty() ? nullptr : status_->messages.back().message.get();
  }
  bool finished() const { return last_status() != nullptr && last_status()->finished(); }
  /// Runs the mission to its end or to `limit` seconds of simulated time.
  bool run_mission(double limit) {
    return graph_.run_until([&] { return finished(); }, limit, 0.5);
  }

  const Inbox<ExplorationDecision>& decisions() const { return *decisions_; }
  const Inbox<PanoramaStatus>& captures() const { return *captures_; }
  const Inbox<vantage_msgs::msg::NavigationStatus>& navigation() const { return *navigation_; }
  const Inbox<geometry_msgs::msg::Twist>& cmd() const { return *cmd_; }
  std::size_t collisions() const { return collisions_->messages.size(); }
  const nav_msgs::msg::OccupancyGrid* last_flat() const {
    return flat_->messages.empty() ? nullptr : flat_->messages.back().message.get();
  }

 private:
  ComponentGraph graph_;
  TempWorld world_;
  bool loaded_ = false;
  std::unique_ptr<tf::StaticTransformBroadcaster> static_tf_;
  std::shared_ptr<Publisher<nav_msgs::msg::OccupancyGrid>> map_pub_;
  std::unique_ptr<Inbox<ExplorationStatus>> status_;
  std::unique_ptr<Inbox<ExplorationDecision>> decisions_;
  std::unique_ptr<Inbox<PanoramaStatus>> captures_;
  std::unique_ptr<Inbox<vantage_msgs::msg::NavigationStatus>> navigation_;
  std::unique_ptr<Inbox<geometry_msgs::msg::Twist>> cmd_;
  std::unique_ptr<Inbox<vantage_msgs::msg::Collision>> collisions_;
  std::unique_ptr<Inbox<nav_msgs::msg::OccupancyGrid>> flat_;
};

/// The [start, end] times of every capture (CAPTURING to DONE or FAILED of the same id).
std::vector<std::pair<Time, Time>> capture_windows(const Inbox<PanoramaStatus>& statuses) {
  std::vector<std::pair<Time, Time>> windows;
  std::optional<std::pair<std::uint64_t, Time>> open;
  for (const auto& s : statuses.messages) {
    if (s.message->state() == panorama_state::CAPTURING) {
      open = {s.message->capture_id(), s.received};
    } else if (open && s.message->capture_id() == open->first) {
      windows.emplace_back(open->second, s.received);
      open.reset();
    }
  }
  return windows;
}

/// Known cells (free or occupied) of a flat grid inside the rectangle [x0, x1] x [y0, y1] m,
/// as a fraction of the rectangle's cells.
double known_fraction(const nav_msgs::msg::OccupancyGrid& msg, double x0, double y0, double x1,
                      double y1) {
  auto map = convert::from_message(msg);
  EXPECT_TRUE(map.has_value());
  if (!map) return 0.0;
  int known = 0, total = 0;
  for (double y = y0; y <= y1; y += map->geometry.resolution) {
    for (double x = x0; x <= x1; x += map->geometry.resolution) {
      ++total;
      const grid::CellIndex c = map->geometry.cell_at(Eigen::Vector2d(x, y));
      if (map->geometry.contains(c) && map->at(c) >= 0) ++known;
    }
  }
  return total > 0 ? static_cast<double>(known) / total : 0.0;
}

/// Driving the corridor once and into each room and back is about 0.5 m per square metre seen;
/// going back and forth along it doubles that.
constexpr double kMaxMetresPerSquareMetre = 0.8;

/// What every finished mission shows: the latched status names the stop, each decision was
/// published, the robot never collided, and the navigator never drove during a capture.
void expect_clean_mission(const MissionRig& rig) {
  const ExplorationStatus* status = rig.last_status();
  ASSERT_NE(status, nullptr);
  EXPECT_TRUE(status->finished());
  EXPECT_EQ(status->state(), "finished");
  EXPECT_NE(status->stop_reason(), "none");
  EXPECT_EQ(status->decisions(), rig.decisions().messages.size());
  EXPECT_EQ(status->captures().size(), status->panoramas());
  EXPECT_EQ(rig.collisions(), 0u);
  for (std::size_t k = 0; k < rig.decisions().messages.size(); ++k) {
    EXPECT_EQ(rig.decisions().messages[k].message->step(), k);
  }
  // Only the capture turns the base while it runs: every command of a capture window is a turn
  // on the spot, and no navigation status says the navigator is under way.
  const auto windows = capture_windows(rig.captures());
  EXPECT_EQ(windows.size(), status->panoramas());
  for (const auto& [from, to] : windows) {
    for (const auto& c : rig.cmd().messages) {
      if (c.received > from && c.received < to) {
        EXPECT_EQ(c.message->linear().x(), 0.0) << "a forward command during a capture";
      }
    }
    for (const auto& s : rig.navigation().messages) {
      if (s.received > from && s.received < to) {
        const std::string& st = s.message->state();
        EXPECT_TRUE(st != "following" && st != "recovering" && st != "stopping")
            << "navigator " << st << " during a capture";
      }
    }
  }
}

TEST(ExplorationManagerNodeTest, FrontierMissionExploresBothRoomsAndStopsWithoutFrontiers) {
  MissionRig rig(testing::two_rooms(), Pose2{2.0, 3.0, 0.0},
                 {param("planner", "frontier"), param("budget.panoramas", 8)});
  ASSERT_TRUE(rig.loaded());
  ASSERT_TRUE(rig.run_mission(400.0)) << "mission not finished";
  expect_clean_mission(rig);
  const ExplorationStatus& status = *rig.last_status();
  // No frontier left, or only frontiers a panorama already looked at and could not resolve.
  EXPECT_TRUE(status.stop_reason() == "no_candidates" ||
              status.stop_reason() == "information_exhausted")
      << status.stop_reason() << ": " << status.detail();
  EXPECT_GE(status.panoramas(), 2u);
  EXPECT_GT(status.distance_driven(), 1.0);
  // The first decision chose a goal; the last found no frontier left.
  ASSERT_GE(rig.decisions().messages.size(), 2u);
  EXPECT_TRUE(rig.decisions().messages.front().message->has_goal());
  EXPECT_EQ(rig.decisions().messages.front().message->planner(), "frontier");
  EXPECT_FALSE(rig.decisions().messages.back().message->has_goal());
  // Both rooms are mapped.
  ASSERT_NE(rig.last_flat(), nullptr);
  EXPECT_GT(known_fraction(*rig.last_flat(), 0.5, 0.5, 4.5, 5.5), 0.95);
  EXPECT_GT(known_fraction(*rig.last_flat(), 5.5, 0.5, 9.5, 5.5), 0.95);
}

TEST(ExplorationManagerNodeTest, CsqmiMissionCapturesAtDistinctPlacesUntilTheBudget) {
  MissionRig rig(testing::two_rooms(), Pose2{2.0, 3.0, 0.0},
                 {param("planner", "csqmi"), param("budget.panoramas", 3)});
  ASSERT_TRUE(rig.loaded());
  ASSERT_TRUE(rig.run_mission(400.0)) << "mission not finished";
  expect_clean_mission(rig);
  const ExplorationStatus& status = *rig.last_status();
  EXPECT_TRUE(status.stop_reason() == "panorama_budget" ||
              status.stop_reason() == "information_exhausted")
      << status.stop_reason() << ": " << status.detail();
  ASSERT_GE(status.captures().size(), 2u);
  // Each panorama was taken where none had been taken before.
  for (std::size_t a = 0; a < status.captures().size(); ++a) {
    for (std::size_t b = a + 1; b < status.captures().size(); ++b) {
      const Pose2 pa = convert::to_pose2(status.captures()[a]);
      const Pose2 pb = convert::to_pose2(status.captures()[b]);
      EXPECT_GT(std::hypot(pa.x - pb.x, pa.y - pb.y), 0.5) << a << " and " << b;
    }
  }
  // Decisions carry candidates with their information, the goal among them.
  const ExplorationDecision& first = *rig.decisions().messages.front().message;
  EXPECT_EQ(first.planner(), "csqmi");
  ASSERT_TRUE(first.has_goal());
  ASSERT_FALSE(first.candidates().empty());
  EXPECT_GT(first.candidates().front().information(), 0.0);
  EXPECT_NEAR(first.candidates().front().x(), first.goal().position().x(), 1e-9);
}

// An office of eight rooms off a corridor: each planner sees all of it and stops by itself,
// driving the corridor once rather than back and forth (metres driven per square metre seen),
// and never capturing twice at one place.
class OfficeMissionTest : public ::testing::TestWithParam<const char*> {};

TEST_P(OfficeMissionTest, CoversTheOfficeAndStopsByItselfWithoutDrivingBackAndForth) {
  const grid::OccupancyGrid world = testing::office_rooms();
  MissionRig rig(world, Pose2{1.0, 4.0, 0.0}, {param("planner", GetParam())});
  ASSERT_TRUE(rig.loaded());
  ASSERT_TRUE(rig.run_mission(3000.0)) << "mission not finished";
  expect_clean_mission(rig);
  const ExplorationStatus& status = *rig.last_status();
  EXPECT_TRUE(status.stop_reason() == "information_exhausted" ||
              status.stop_reason() == "no_candidates")
      << status.stop_reason() << ": " << status.detail();
  ASSERT_NE(rig.last_flat(), nullptr);
  double seen_m2 = 0.0;
  for (int room = 0; room < 4; ++room) {
    const double x0 = 0.25 + 4.0 * room;
    for (const double y0 : {0.25, 4.75}) {
      EXPECT_GT(known_fraction(*rig.last_flat(), x0 + 0.1, y0 + 0.1, x0 + 3.4, y0 + 2.9), 0.8)
          << "room at (" << x0 << ", " << y0 << ")";
    }
  }
  auto flat = convert::from_message(*rig.last_flat());
  ASSERT_TRUE(flat.has_value());
  for (const std::int8_t v : flat->cells) {
    if (v >= 0) seen_m2 += flat->geometry.resolution * flat->geometry.resolution;
  }
  const double metres_per_m2 = status.distance_driven() / seen_m2;
  std::printf("%s: %u panoramas, %.1f m driven, %.1f m2 seen, %.2f m per m2, stop %s\n", GetParam(),
              status.panoramas(), status.distance_driven(), seen_m2, metres_per_m2,
              status.stop_reason().c_str());
  EXPECT_LT(metres_per_m2, kMaxMetresPerSquareMetre);
  for (std::size_t a = 0; a < status.captures().size(); ++a) {
    for (std::size_t b = a + 1; b < status.captures().size(); ++b) {
      const Pose2 pa = convert::to_pose2(status.captures()[a]);
      const Pose2 pb = convert::to_pose2(status.captures()[b]);
      EXPECT_GT(std::hypot(pa.x - pb.x, pa.y - pb.y), 0.3) << a << " and " << b;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Planners, OfficeMissionTest, ::testing::Values("csqmi", "frontier"),
                         [](const auto& info) { return std::string(info.param); });

TEST(ExplorationManagerNodeTest, NbvLinesMissionDrivesToASampledView) {
  MissionRig rig(testing::two_rooms(), Pose2{2.0, 3.0, 0.0},
                 {param("planner", "nbv_lines"), param("budget.panoramas", 2)});
  ASSERT_TRUE(rig.loaded());
  ASSERT_TRUE(rig.run_mission(300.0)) << "mission not finished";
  expect_clean_mission(rig);
  const ExplorationStatus& status = *rig.last_status();
  ASSERT_FALSE(rig.decisions().messages.empty());
  const ExplorationDecision& first = *rig.decisions().messages.front().message;
  EXPECT_EQ(first.planner(), "nbv_lines");
  ASSERT_TRUE(first.has_goal()) << first.reason();
  EXPECT_EQ(status.stop_reason(), "panorama_budget") << status.detail();
  ASSERT_EQ(status.captures().size(), 2u);
  const Pose2 second = convert::to_pose2(status.captures()[1]);
  EXPECT_LT(
      std::hypot(second.x - first.goal().position().x(), second.y - first.goal().position().y()),
      0.3);
}

TEST(ExplorationManagerNodeTest, SameWorldSameSeedSameMission) {
  const auto run = [] {
    MissionRig rig(testing::two_rooms(), Pose2{2.0, 3.0, 0.0},
                   {param("planner", "csqmi"), param("budget.panoramas", 2)});
    EXPECT_TRUE(rig.loaded());
    EXPECT_TRUE(rig.run_mission(200.0));
    std::vector<double> out;
    for (const auto& d : rig.decisions().messages) {
      out.push_back(d.message->goal().position().x());
      out.push_back(d.message->goal().position().y());
      out.push_back(convert::from_msg(d.message->header().stamp()).seconds());
    }
    for (const auto& c : rig.last_status()->captures()) {
      out.push_back(c.position().x());
      out.push_back(c.position().y());
    }
    out.push_back(rig.last_status()->distance_driven());
    return out;
  };
  const std::vector<double> first = run();
  const std::vector<double> second = run();
  EXPECT_GE(first.size(), 8u);
  EXPECT_EQ(first, second);
}

/// A selector of the test, added by name: goes to the most uncertain label cell that is free.
class MostUncertainLabel final : public GoalSelector {
 public:
  std::string_view name() const override { return "most_uncertain_label"; }
  PlannerResult<GoalDecision> select(const PlanningRequest& request) override {
    if (auto ok = check_request(request, false); !ok) return std::unexpected(ok.error());
    std::vector<Candidate> candidates;
    if (request.label_uncertainty != nullptr) {
      const grid::OccupancyGrid& u = *request.label_uncertainty;
      for (int y = 0; y < u.geometry.height; ++y) {
        for (int x = 0; x < u.geometry.width; ++x) {
          const std::int8_t v = u.at({x, y});
          if (v <= 0) continue;
          Candidate c;
          c.position = u.geometry.center({x, y});
          const grid::CellIndex m = request.map->geometry.cell_at(c.position);
          if (!request.map->geometry.contains(m)) continue;
          const std::int8_t occupancy = request.map->at(m);
          if (occupancy < 0 || occupancy > 25) continue;
          c.gain = v;
          c.score = v;
          c.status = exclusion_status(request, c.position, ExclusionOptions{});
          candidates.push_back(c);
        }
      }
    }
    return finish_decision(std::string(name()), std::move(candidates), 1.0);
  }
};

/// A label grid of 0.5 m cells over the two rooms, uncertain (percent) at the given cells.
grid::OccupancyGrid labels_at(const std::vector<std::pair<grid::CellIndex, std::int8_t>>& cells) {
  grid::GridGeometry g;
  g.resolution = 0.5;
  g.width = 20;
  g.height = 12;
  grid::OccupancyGrid labels(g, 0);
  for (const auto& [cell, value] : cells) labels.at(cell) = value;
  return labels;
}

struct NoOptions {};

void register_most_uncertain_label() {
  GoalSelectorRegistry::instance().add(GoalSelectorPlugin::of<NoOptions>(
      "most_uncertain_label", "the most uncertain label cell", options::Schema<NoOptions>{},
      [](const NoOptions&, const PlannerCommon&) {
        return PlannerResult<std::unique_ptr<GoalSelector>>(std::make_unique<MostUncertainLabel>());
      }));
}

TEST(ExplorationManagerNodeTest, ASelectorAddedByNameReadsTheLabelUncertainty) {
  register_most_uncertain_label();
  MissionRig rig(testing::two_rooms(), Pose2{2.0, 3.0, 0.0},
                 {param("planner", "most_uncertain_label"), param("angle_grid_topic", ""),
                  param("budget.panoramas", 2)});
  ASSERT_TRUE(rig.loaded());
  // One uncertain 0.5 m cell around (3.25, 4.25) m in a coarse grid of its own geometry.
  const grid::OccupancyGrid labels = labels_at({{{6, 8}, 80}});
  Node& publisher = rig.graph().probe("fusion");
  auto pub =
      publisher.create_publisher<nav_msgs::msg::OccupancyGrid>("label_uncertainty", QoS::latched());
  pub->publish(convert::to_message(labels, Time(), "map"));

  ASSERT_TRUE(rig.run_mission(200.0));
  expect_clean_mission(rig);
  ASSERT_FALSE(rig.decisions().messages.empty());
  const ExplorationDecision& first = *rig.decisions().messages.front().message;
  EXPECT_EQ(first.planner(), "most_uncertain_label");
  ASSERT_TRUE(first.has_goal()) << first.reason();
  EXPECT_NEAR(first.goal().position().x(), 3.25, 1e-9);
  EXPECT_NEAR(first.goal().position().y(), 4.25, 1e-9);
  // It drove there and took the second panorama at the goal.
  const ExplorationStatus& status = *rig.last_status();
  EXPECT_EQ(status.stop_reason(), "panorama_budget");
  ASSERT_EQ(status.captures().size(), 2u);
  const Pose2 second = convert::to_pose2(status.captures()[1]);
  EXPECT_LT(std::hypot(second.x - 3.25, second.y - 4.25), 0.3);
}

TEST(ExplorationManagerNodeTest, GoalsNotReachedInTimeAreBlacklistedUntilTooManyFailures) {
  register_most_uncertain_label();
  MissionRig rig(testing::two_rooms(), Pose2{2.0, 3.0, 0.0},
                 {param("planner", "most_uncertain_label"), param("angle_grid_topic", ""),
                  param("navigation_timeout", 0.5), param("max_consecutive_failures", 2)});
  ASSERT_TRUE(rig.loaded());
  // The most uncertain cell (3.25, 4.25) m first, then (1.25, 1.25) m: both well over 0.5 s of
  // driving away.
  Node& publisher = rig.graph().probe("fusion");
  auto pub =
      publisher.create_publisher<nav_msgs::msg::OccupancyGrid>("label_uncertainty", QoS::latched());
  pub->publish(convert::to_message(labels_at({{{6, 8}, 80}, {{2, 2}, 60}}), Time(), "map"));

  ASSERT_TRUE(rig.run_mission(200.0));
  expect_clean_mission(rig);
  const ExplorationStatus& status = *rig.last_status();
  EXPECT_EQ(status.stop_reason(), "too_many_failures") << status.detail();
  EXPECT_EQ(status.navigation_failures(), 2u);
  EXPECT_EQ(status.panoramas(), 1u);
  ASSERT_EQ(rig.decisions().messages.size(), 2u);
  const ExplorationDecision& first = *rig.decisions().messages[0].message;
  const ExplorationDecision& second = *rig.decisions().messages[1].message;
  ASSERT_TRUE(first.has_goal() && second.has_goal());
  EXPECT_NEAR(first.goal().position().x(), 3.25, 1e-9);
  EXPECT_NEAR(first.goal().position().y(), 4.25, 1e-9);
  // The first goal is blacklisted in the second decision, which goes to the other cell.
  EXPECT_NEAR(second.goal().position().x(), 1.25, 1e-9);
  EXPECT_NEAR(second.goal().position().y(), 1.25, 1e-9);
  bool blacklisted = false;
  for (const auto& c : second.candidates()) {
    if (std::hypot(c.x() - 3.25, c.y() - 4.25) < 1e-9) blacklisted = c.status() == "blacklisted";
  }
  EXPECT_TRUE(blacklisted);
  // The navigator was told to give the goals up.
  rig.graph().run_for(2.0);
  ASSERT_FALSE(rig.navigation().messages.empty());
  const auto& last = *rig.navigation().messages.back().message;
  EXPECT_EQ(last.state(), "idle");
  EXPECT_EQ(last.reason(), "canceled");
}

/// The manager alone with a probe that serves the robot's pose and a capture service.
class ManagerRig {
 public:
  explicit ManagerRig(std::vector<ParameterOverride> parameters) {
    parameters.push_back(param("start_delay", 0.0));
    manager_ = graph_.load("vantage::planner::ExplorationManagerNode", std::move(parameters));
    Node& probe = graph_.probe();
    static_tf_ = std::make_unique<tf::StaticTransformBroadcaster>(probe);
    static_tf_->send("map", "odom", Time(), Eigen::Isometry3d::Identity());
    static_tf_->send("odom", "base_link", Time(),
                     Eigen::Isometry3d(Eigen::Translation3d(1.0, 2.0, 0.0)));
    status_ = testing::listen<ExplorationStatus>(graph_, probe, "exploration/status", true);
    start_ = probe.create_publisher<std_msgs::msg::Empty>("exploration_manager/start");
    stop_ = probe.create_publisher<std_msgs::msg::Empty>("exploration_manager/stop");
  }
  bool loaded() const { return manager_ != nullptr; }
  Node& manager() { return *manager_; }
  ComponentGraph& graph() { return graph_; }
  Node& probe() { return graph_.probe("capture_server"); }
  void request_start() { start_->publish(std_msgs::msg::Empty{}); }
  void request_stop() { stop_->publish(std_msgs::msg::Empty{}); }
  const ExplorationStatus* last_status() const {
    return status_->messages.empty() ? nullptr : status_->messages.back().message.get();
  }

 private:
  ComponentGraph graph_;
  Node* manager_ = nullptr;
  std::unique_ptr<tf::StaticTransformBroadcaster> static_tf_;
  std::shared_ptr<Publisher<nav_msgs::msg::OccupancyGrid>> map_pub_;
  std::unique_ptr<Inbox<ExplorationStatus>> status_;
  std::shared_ptr<Publisher<std_msgs::msg::Empty>> start_, stop_;
};

TEST(ExplorationManagerNodeTest, RefusedCapturesEndTheMissionAfterTheAttempts) {
  ManagerRig rig({param("planner", "frontier"), param("capture.max_attempts", 2),
                  param("capture.retry_delay", 1.0)});
  ASSERT_TRUE(rig.loaded());
  int requests = 0;
  Node& server = rig.probe();
  auto service = server.create_service<vantage_msgs::srv::CapturePanorama>(
      "panorama_capture/capture", [&](const vantage_msgs::srv::CapturePanorama::Request&,
                                      vantage_msgs::srv::CapturePanorama::Response& response) {
        ++requests;
        response.accepted(false);
        response.message("busy");
      });
  rig.graph().run_until([&] { return rig.last_status() && rig.last_status()->finished(); }, 30.0);
  ASSERT_NE(rig.last_status(), nullptr);
  EXPECT_TRUE(rig.last_status()->finished());
  EXPECT_EQ(rig.last_status()->stop_reason(), "capture_failed");
  EXPECT_EQ(rig.last_status()->panoramas(), 0u);
  EXPECT_EQ(requests, 2);
}

TEST(ExplorationManagerNodeTest, WaitsForTheCaptureServiceAndStopsOnRequest) {
  ManagerRig rig({param("planner", "frontier")});
  ASSERT_TRUE(rig.loaded());
  rig.graph().run_for(3.0);
  ASSERT_NE(rig.last_status(), nullptr);
  EXPECT_EQ(rig.last_status()->state(), "idle");
  EXPECT_NE(rig.last_status()->detail().find("capture service"), std::string::npos)
      << rig.last_status()->detail();
  rig.request_stop();
  rig.graph().run_for(1.5);
  EXPECT_TRUE(rig.last_status()->finished());
  EXPECT_EQ(rig.last_status()->stop_reason(), "canceled");
}

TEST(ExplorationManagerNodeTest, WithoutAutostartTheMissionWaitsForAStartMessage) {
  ManagerRig rig(
      {param("planner", "frontier"), param("autostart", false), param("capture.max_attempts", 1)});
  ASSERT_TRUE(rig.loaded());
  int requests = 0;
  Node& server = rig.probe();
  auto service = server.create_service<vantage_msgs::srv::CapturePanorama>(
      "panorama_capture/capture", [&](const vantage_msgs::srv::CapturePanorama::Request&,
                                      vantage_msgs::srv::CapturePanorama::Response& response) {
        ++requests;
        response.accepted(false);
        response.message("no camera");
      });
  rig.graph().run_for(5.0);
  EXPECT_EQ(requests, 0);
  ASSERT_NE(rig.last_status(), nullptr);
  EXPECT_EQ(rig.last_status()->state(), "idle");
  EXPECT_NE(rig.last_status()->detail().find("/exploration_manager/start"), std::string::npos)
      << rig.last_status()->detail();
  rig.request_start();
  rig.graph().run_for(1.0);
  EXPECT_EQ(requests, 1);
  EXPECT_TRUE(rig.last_status()->finished());
  EXPECT_EQ(rig.last_status()->stop_reason(), "capture_failed");
}

TEST(ExplorationManagerNodeTest, RejectsUnknownPlannersAndCsqmiWithoutTheAngleGrid) {
  ComponentGraph graph;
  auto unknown = graph.construct("vantage::planner::ExplorationManagerNode",
                                 {param("planner", "no_such_planner")});
  ASSERT_NE(unknown, nullptr);
  ASSERT_FALSE(unknown->configuration_errors().empty());
  EXPECT_NE(unknown->configuration_errors().front().find("no_such_planner"), std::string::npos)
      << unknown->configuration_errors().front();

  auto blind = graph.construct("vantage::planner::ExplorationManagerNode",
                               {param("planner", "csqmi"), param("angle_grid_topic", "")});
  ASSERT_NE(blind, nullptr);
  ASSERT_FALSE(blind->configuration_errors().empty());
  EXPECT_NE(blind->configuration_errors().front().find("angle grid"), std::string::npos);

  auto frontier = graph.construct("vantage::planner::ExplorationManagerNode",
                                  {param("planner", "frontier"), param("angle_grid_topic", "")});
  ASSERT_NE(frontier, nullptr);
  EXPECT_TRUE(frontier->configuration_errors().empty());
}

TEST(ExplorationManagerNodeTest, TheChosenPlannerDeclaresItsOwnParametersUnderItsName) {
  ManagerRig rig({param("planner", "frontier"), param("frontier.min_frontier_length", 1.5),
                  param("csqmi.beams", 90)});  // another planner's: accepted, not declared
  ASSERT_TRUE(rig.loaded());
  Node& manager = rig.manager();
  EXPECT_DOUBLE_EQ(manager.get_parameter<double>("frontier.min_frontier_length"), 1.5);
  EXPECT_TRUE(manager.parameters().has("frontier.free_threshold"));
  EXPECT_TRUE(manager.parameters().has("robot_radius"));
  EXPECT_FALSE(manager.parameters().has("csqmi.beams"));
  EXPECT_FALSE(manager.parameters().has("frontier.clearance"));
  const auto d = manager.parameters().describe("frontier.obstacle_inflation");
  ASSERT_TRUE(d.has_value());
  ASSERT_TRUE(d->floating_point_range.has_value());
  EXPECT_DOUBLE_EQ(d->floating_point_range->to, 10.0);

  ComponentGraph graph;
  auto bad = graph.construct("vantage::planner::ExplorationManagerNode",
                             {param("planner", "csqmi"), param("csqmi.beams", 0)});
  ASSERT_NE(bad, nullptr);
  ASSERT_FALSE(bad->configuration_errors().empty());
  EXPECT_NE(bad->configuration_errors().front().find("csqmi.beams"), std::string::npos)
      << bad->configuration_errors().front();
}

TEST(ExplorationManagerNodeTest, PlannerParametersAreSettableWhileTheMissionRuns) {
  ManagerRig rig({param("planner", "frontier")});
  ASSERT_TRUE(rig.loaded());
  ParameterStore& p = rig.manager().parameters();
  EXPECT_TRUE(p.set("frontier.min_frontier_length", ParameterValue(2.0)).successful);
  EXPECT_DOUBLE_EQ(rig.manager().get_parameter<double>("frontier.min_frontier_length"), 2.0);
  EXPECT_TRUE(p.set("robot_radius", ParameterValue(0.3)).successful);
  EXPECT_FALSE(p.set("frontier.obstacle_inflation", ParameterValue(-1.0)).successful);
  const SetParameterResult crossed = p.set("frontier.free_threshold", ParameterValue(80));
  EXPECT_FALSE(crossed.successful) << "free_threshold above occupied_threshold";
  EXPECT_NE(crossed.reason.find("occupied_threshold"), std::string::npos) << crossed.reason;
  // The manager's own options are fixed once it runs.
  EXPECT_FALSE(p.set("planner", ParameterValue("csqmi")).successful);
}

}  // namespace
}  // namespace vantage::planner
