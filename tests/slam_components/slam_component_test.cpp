// vantage::mapping::Slam on the simulated robot: /map at most once per map_update_interval and
// only when it changed, map -> odom undoing the odometry drift, localization on a saved map,
// the map saved by the service and at shutdown, and bad parameters rejected.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/convert/occupancy_grid.hpp>
#include <vantage/executor.hpp>
#include <vantage/grid/map_io.hpp>
#include <vantage/qos.hpp>
#include <vantage/tf/transform_buffer.hpp>
#include <vantage/tf/transform_listener.hpp>

#include "sim_feed.hpp"
#include <nav_msgs/msg/occupancy_grid.hpp>
#include <vantage_msgs/srv/save_map.hpp>

namespace vantage::mapping {
namespace {

using testing::Parameters;

// A node that listens to map and TF as a consumer of SLAM would.
struct Probe {
  explicit Probe(const std::shared_ptr<Context>& context, const std::string& name = "probe")
      : node(name, testing::sim_node_options(context)), listener(node, buffer) {
    map = node.create_subscription<nav_msgs::msg::OccupancyGrid>(
        "map", QoS::latched(), [this](const nav_msgs::msg::OccupancyGrid& m) {
          maps.push_back(m);
          received.push_back(node.now());
        });
  }
  /// map <- base_link now: the corrected pose.
  std::optional<Pose2> corrected() const {
    auto p = buffer.lookup_pose2("map", "base_link", Time{});
    if (!p) return std::nullopt;
    return *p;
  }

  Node node;
  tf::TransformBuffer buffer;
  tf::TransformListener listener;
  std::shared_ptr<Subscription<nav_msgs::msg::OccupancyGrid>> map;
  std::vector<nav_msgs::msg::OccupancyGrid> maps;
  std::vector<Time> received;
};

// Light settings for a fast test; the defaults of gmapping otherwise.
Parameters light(Parameters extra = {}) {
  Parameters p = {{"particles", std::int64_t{10}},
                  {"linearUpdate", 0.3},
                  {"angularUpdate", 0.3},
                  {"map_update_interval", 1.0},
                  {"xmin", -10.0},
                  {"ymin", -10.0},
                  {"xmax", 10.0},
                  {"ymax", 10.0},
                  {"seed", std::int64_t{3}}};
  p.insert(p.end(), extra.begin(), extra.end());
  return p;
}

struct Rig {
  Rig(sim::World world, testing::SimRobotOptions feed_options, const Parameters& parameters)
      : context(testing::make_context()),
        feed(testing::sim_node_options(context), std::move(world), std::move(feed_options)),
        slam(testing::make_component("vantage::mapping::Slam", context, parameters)),
        probe(context),
        executor({.clock_publish_period = Duration(0)}, context) {
    feed.add_to(executor);
    if (slam) executor.add_node(*slam);
    executor.add_node(probe.node);
  }
  /// world <- map: the map frame is the odom frame at the first scan, the start pose.
  Pose2 truth_in_map() const { return feed.start_pose().inverse() * feed.ground_truth(); }

  std::shared_ptr<Context> context;
  testing::SimRobot feed;
  std::unique_ptr<Node> slam;
  Probe probe;
  SimulationExecutor executor;
};

grid::OccupancyGrid to_grid(const nav_msgs::msg::OccupancyGrid& msg) {
  auto grid = convert::from_message(msg);
  EXPECT_TRUE(grid) << (grid ? "" : grid.error().message);
  return grid ? std::move(*grid) : grid::OccupancyGrid{};
}

double distance(const Pose2& a, const Pose2& b) {
  return (a.translation() - b.translation()).norm();
}

TEST(SlamComponentTest, MapIsPublishedAtMostOncePerIntervalAndOnlyWhenItChanged) {
  Rig rig(testing::pillar_room(testing::kLoopStart),
          testing::drifting_robot(1.0, 1, testing::loop_drive(6.0)),
          light({{"linearUpdate", 0.1}}));
  ASSERT_TRUE(rig.slam);
  rig.executor.run_until(Time::from_seconds(12.0));

  // Driving 6 s with a scan processed every 0.1 m changes the map about 18 times; it goes out
  // at most once a second, then stops with the robot.
  ASSERT_GE(rig.probe.maps.size(), 4u);
  EXPECT_LE(rig.probe.maps.size(), 8u);
  for (std::size_t i = 1; i < rig.probe.received.size(); ++i) {
    EXPECT_GE(to_seconds(rig.probe.received[i] - rig.probe.received[i - 1]), 1.0 - 1e-9)
        << "map " << i;
  }
  EXPECT_LE(rig.probe.received.back().seconds(), 8.0) << "published after the robot stopped";

  // The map is in frame map, and its occupied cells lie on the room's walls and pillar.
  const nav_msgs::msg::OccupancyGrid& last = rig.probe.maps.back();
  EXPECT_EQ(last.header().frame_id(), "map");
  const grid::OccupancyGrid map = to_grid(last);
  const sim::World& world = rig.feed.world();
  const Pose2 start = rig.feed.start_pose();
  std::size_t occupied = 0, on_surface = 0;
  for (int y = 0; y < map.geometry.height; ++y) {
    for (int x = 0; x < map.geometry.width; ++x) {
      if (map.at({x, y}) != grid::kOccupied) continue;
      ++occupied;
      const Eigen::Vector2d p = start.transform(map.geometry.center({x, y}));
      bool near = false;
      for (int dy = -2; dy <= 2 && !near; ++dy) {
        for (int dx = -2; dx <= 2 && !near; ++dx) {
          const grid::CellIndex c = world.geometry().cell_at(p + 0.05 * Eigen::Vector2d(dx, dy));
          near = world.geometry().contains(c) && world.map().at(c) == grid::kOccupied;
        }
      }
      if (near) ++on_surface;
    }
  }
  ASSERT_GT(occupied, 200u);
  EXPECT_GT(static_cast<double>(on_surface) / static_cast<double>(occupied), 0.95);

  // Transient local: a subscriber that joins late gets the last map at once.
  Probe late(rig.context, "late");
  rig.executor.add_node(late.node);
  rig.executor.run_until(Time::from_seconds(12.1));
  ASSERT_EQ(late.maps.size(), 1u);
  EXPECT_EQ(late.maps[0].info().width(), last.info().width());
  EXPECT_EQ(late.maps[0].data(), last.data());
}

TEST(SlamComponentTest, MapToOdomCorrectsTheOdometryDrift) {
  // Five times the default drift over one loop round the pillar (11.3 m).
  const double loop_s = 2.0 * std::numbers::pi * 1.8 / 0.3;
  Rig rig(testing::pillar_room(testing::kLoopStart),
          testing::drifting_robot(5.0, 7, testing::loop_drive(loop_s)),
          light({{"particles", std::int64_t{15}}}));
  ASSERT_TRUE(rig.slam);
  rig.executor.run_until(Time::from_seconds(loop_s + 1.5));

  const Pose2 truth = rig.truth_in_map();
  const Pose2 odom = rig.feed.odometry();
  const std::optional<Pose2> corrected = rig.probe.corrected();
  ASSERT_TRUE(corrected) << "no map -> base_link at the current time";
  // The drift is large; the correction takes the robot back to the truth.
  ASSERT_GT(distance(odom, truth), 0.3) << "odometry drift too small for the test to mean much";
  EXPECT_LT(distance(*corrected, truth), 0.1);
  EXPECT_LT(std::abs(angle_diff(corrected->yaw, truth.yaw)), 0.05);
  // map -> odom is stamped ahead: a lookup at the current time works, at a later one too.
  auto ahead = rig.probe.buffer.lookup("map", "odom", rig.probe.node.now());
  EXPECT_TRUE(ahead) << (ahead ? "" : ahead.error().message);
}

TEST(SlamComponentTest, LocalizationModeTracksTheRobotOnASavedMap) {
  const auto dir = testing::fresh_folder("localization");
  const Pose2 start = testing::kLoopStart;
  sim::World world = testing::pillar_room(start);
  ASSERT_TRUE(grid::save_map(world.map(), dir / "room"));
  const double loop_s = 0.5 * 2.0 * std::numbers::pi * 1.8 / 0.3;
  // The initial pose is 0.15 m and 0.05 rad off the truth.
  Rig rig(std::move(world), testing::drifting_robot(5.0, 11, testing::loop_drive(loop_s)),
          light({{"mode", std::string("localization")},
                 {"map_file", (dir / "room.yaml").string()},
                 {"initial_pose", std::vector<double>{start.x + 0.1, start.y - 0.1, 0.05}},
                 {"initial_xy_std", 0.15},
                 {"initial_yaw_std", 0.05},
                 {"particles", std::int64_t{30}}}));
  ASSERT_TRUE(rig.slam);
  rig.executor.run_until(Time::from_seconds(loop_s + 1.5));

  // In localization the map frame is the saved map's: the world frame here.
  const Pose2 truth = rig.feed.ground_truth();
  const Pose2 odom = rig.feed.odometry();
  const std::optional<Pose2> corrected = rig.probe.corrected();
  ASSERT_TRUE(corrected);
  ASSERT_GT(distance(start * odom, truth), 0.2);
  EXPECT_LT(distance(*corrected, truth), 0.1);
  EXPECT_LT(std::abs(angle_diff(corrected->yaw, truth.yaw)), 0.05);

  // /map is the saved map, published once.
  ASSERT_EQ(rig.probe.maps.size(), 1u);
  const grid::OccupancyGrid published = to_grid(rig.probe.maps[0]);
  const grid::OccupancyGrid& saved = rig.feed.world().map();
  EXPECT_EQ(published.geometry.width, saved.geometry.width);
  EXPECT_EQ(published.geometry.height, saved.geometry.height);
  EXPECT_EQ(published.cells, saved.cells);
}

TEST(SlamComponentTest, SavesTheMapOnRequestAndAtShutdown) {
  const auto dir = testing::fresh_folder("save");
  std::optional<vantage_msgs::srv::SaveMap::Response> reply;
  {
    Rig rig(testing::pillar_room(testing::kLoopStart),
            testing::drifting_robot(1.0, 2, testing::loop_drive(3.0)),
            light({{"output_directory", dir.string()}}));
    ASSERT_TRUE(rig.slam);
    auto client = rig.probe.node.create_client<vantage_msgs::srv::SaveMap>("/slam/save_map");
    rig.executor.run_until(Time::from_seconds(4.0));
    vantage_msgs::srv::SaveMap::Request request;
    request.name("asked/lab");
    ASSERT_TRUE(client->async_send_request(
        request, [&](std::shared_ptr<const vantage_msgs::srv::SaveMap::Response> r) {
          if (r) reply = *r;
        }));
    rig.executor.run_until(Time::from_seconds(4.5));
    ASSERT_TRUE(reply);
    EXPECT_TRUE(reply->success()) << reply->message();
    EXPECT_EQ(std::filesystem::path(reply->yaml_file()), dir / "asked/lab.yaml");

    auto asked = grid::load_map(dir / "asked/lab.yaml");
    ASSERT_TRUE(asked) << asked.error().message;
    ASSERT_FALSE(rig.probe.maps.empty());
    const grid::OccupancyGrid last = to_grid(rig.probe.maps.back());
    EXPECT_EQ(asked->grid.geometry.width, last.geometry.width);
    EXPECT_EQ(asked->grid.geometry.height, last.geometry.height);
    EXPECT_NEAR(asked->grid.geometry.origin.x(), last.geometry.origin.x(), 1e-6);
    // Saved as trinary: occupied and free cells come back as they were published.
    std::size_t differ = 0;
    for (std::size_t i = 0; i < last.cells.size(); ++i) {
      differ += asked->grid.cells[i] != last.cells[i];
    }
    EXPECT_EQ(differ, 0u);
    EXPECT_FALSE(std::filesystem::exists(dir / "map.yaml"));
  }
  // Destroyed: the map is in output_directory/map.yaml.
  auto at_shutdown = grid::load_map(dir / "map.yaml");
  ASSERT_TRUE(at_shutdown) << at_shutdown.error().message;
  EXPECT_GT(at_shutdown->grid.geometry.width, 100);
}

TEST(SlamComponentTest, SaveMapReportsAFailure) {
  const auto dir = testing::fresh_folder("save_fail");
  std::filesystem::path blocker = dir / "file";
  { std::ofstream(blocker) << "not a folder"; }
  Rig rig(testing::pillar_room(testing::kLoopStart),
          testing::drifting_robot(1.0, 2, testing::loop_drive(1.0)), light());
  ASSERT_TRUE(rig.slam);
  auto client = rig.probe.node.create_client<vantage_msgs::srv::SaveMap>("/slam/save_map");
  rig.executor.run_until(Time::from_seconds(1.0));
  std::optional<vantage_msgs::srv::SaveMap::Response> reply;
  vantage_msgs::srv::SaveMap::Request request;
  request.name((blocker / "map").string());
  ASSERT_TRUE(client->async_send_request(
      request, [&](std::shared_ptr<const vantage_msgs::srv::SaveMap::Response> r) {
        if (r) reply = *r;
      }));
  rig.executor.run_until(Time::from_seconds(1.5));
  ASSERT_TRUE(reply);
  EXPECT_FALSE(reply->success());
  EXPECT_NE(reply->message().find(blocker.string()), std::string::npos) << reply->message();
}

TEST(SlamComponentTest, BadParametersAreRejected) {
  auto context = testing::make_context();
  const auto dir = testing::fresh_folder("bad_parameters");
  struct Case {
    Parameters parameters;
    std::string expected;  ///< part of one of the errors
  };
  const std::vector<Case> cases = {
      {{{"particles", std::int64_t{0}}}, "particles"},
      {{{"particles", std::int64_t{20000}}}, "particles"},
      {{{"delta", -0.05}}, "delta"},
      {{{"maxRange", 10.0}, {"maxUrange", 20.0}}, "maxUrange"},
      {{{"mode", std::string("slam")}}, "mode"},
      {{{"mode", std::string("localization")}}, "map_file"},
      {{{"mode", std::string("localization")}, {"map_file", (dir / "missing.yaml").string()}},
       "missing.yaml"},
      {{{"map_file", (dir / "missing.yaml").string()}}, "map_file"},
      {{{"odom_frame", std::string("base_link")}}, "frames"},
      {{{"proposal", std::string("best")}}, "proposal"},
      {{{"initial_pose", std::vector<double>{1.0, 2.0}}}, "initial_pose"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> errors;
    auto node = testing::make_component("vantage::mapping::Slam", context, c.parameters, &errors);
    ASSERT_TRUE(node);
    ASSERT_FALSE(errors.empty()) << "accepted a bad " << c.expected;
    std::string all;
    for (const std::string& e : errors) all += e + "\n";
    EXPECT_NE(all.find(c.expected), std::string::npos) << all;
  }
  std::vector<std::string> errors;
  auto good = testing::make_component("vantage::mapping::Slam", context, light(), &errors);
  EXPECT_TRUE(errors.empty()) << errors.front();
  // The filter is made once: its parameters are read-only.
  const SetParameterResult set = good->parameters().set("particles", std::int64_t{20});
  EXPECT_FALSE(set.successful);
  EXPECT_NE(set.reason.find("read only"), std::string::npos) << set.reason;
}

}  // namespace
}  // namespace vantage::mapping
