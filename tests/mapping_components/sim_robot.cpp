#include "sim_robot.hpp"

#include <atomic>
#include <cmath>
#include <fstream>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <vantage/component_loader.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/grid/map_io.hpp>
#include <vantage/qos.hpp>

#include <unistd.h>

namespace vantage::mapping::testing {

namespace {

ComponentLoader& plugins() {
  static ComponentLoader loader({std::filesystem::path(VANTAGE_BINARY_DIR) / "lib"});
  return loader;
}

/// A folder of its own for each robot (tests of several processes run at once).
std::filesystem::path world_folder(const std::string& name) {
  static std::atomic<int> count{0};
  return std::filesystem::temp_directory_path() /
         fmt::format("vantage_sim_robot_{}_{}_{}", name, ::getpid(), count++);
}

/// Writes `world` as SimWorld reads a world folder: map.yaml + map.pgm and world.yaml (name,
/// wall height, start). Objects are not written: the test worlds have none.
void write_world(const sim::World& world, const std::filesystem::path& folder) {
  EXPECT_TRUE(world.objects().empty()) << "write_world does not write objects";
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  auto saved = grid::save_map(world.map(), folder / "map");
  ASSERT_TRUE(saved) << saved.error().message;
  std::ofstream yaml(folder / "world.yaml");
  yaml << fmt::format("name: {}\nwall_height: {}\n", world.properties().name, world.wall_height());
  if (const auto& start = world.start_pose()) {
    yaml << fmt::format("start: [{}, {}, {}]\n", start->x, start->y, start->yaw);
  }
  ASSERT_TRUE(yaml.good());
}

}  // namespace

sim::World room_world(double size_x, double size_y, const Pose2& start) {
  grid::GridGeometry g;
  g.origin = {0.0, 0.0};
  g.resolution = 0.05;
  g.width = static_cast<int>(std::lround(size_x / g.resolution));
  g.height = static_cast<int>(std::lround(size_y / g.resolution));
  grid::OccupancyGrid map(g, grid::kFree);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      if (x == 0 || y == 0 || x == g.width - 1 || y == g.height - 1) {
        map.at({x, y}) = grid::kOccupied;
      }
    }
  }
  sim::WorldProperties p;
  p.name = "room";
  auto world = sim::World::create(std::move(map), p, {}, start);
  EXPECT_TRUE(world) << (world ? "" : world.error().message);
  return std::move(*world);
}

SimRobot::SimRobot(const NodeOptions& options, sim::World world, SimRobotOptions robot)
    : world_(std::move(world)),
      folder_(world_folder(world_.properties().name)),
      probe_("sim_robot", options),
      tf_static_(probe_) {
  write_world(world_, folder_);
  // Simulated time starts at 0 before SimWorld is made, as a container's simulation executor
  // starts it before it loads components: SimWorld's stamps are then the simulator's times.
  Clock& clock = probe_.context().sim_clock();
  if (!clock.started()) clock.set_time(Time(0));

  // SimWorld with the parameters a composition file would give it.
  NodeOptions sim_world = options;
  const auto set = [&](std::string name, ParameterValue value) {
    sim_world.parameter_overrides.push_back({std::move(name), std::move(value), "sim_robot"});
  };
  const sim::OdometryOptions noise;
  set("world", folder_.string());
  set("seed", static_cast<std::int64_t>(robot.seed));
  set("odometry.linear_noise", noise.linear_noise * robot.odometry_drift);
  set("odometry.angular_noise", noise.angular_noise * robot.odometry_drift);
  set("odometry.angular_per_linear_noise", noise.angular_per_linear_noise * robot.odometry_drift);
  set("odometry.start_at_world_pose", robot.start_at_world_pose);
  set("publish_tf", robot.publish_odometry_tf);
  set("odom_frame", robot.odom_frame);
  set("base_frame", robot.base_frame);
  if (!robot.publish_camera) {
    for (const char* topic :
         {"camera/rgb/image_raw", "camera/depth_registered/image_raw", "camera/rgb/camera_info"}) {
      sim_world.remappings.push_back({topic, std::string("/sim_robot/no_camera/") + topic});
    }
  }
  auto factory = plugins().factory("vantage::hw::SimWorld");
  EXPECT_TRUE(factory) << (factory ? "" : factory.error().message);
  if (factory) {
    sim_world_ = (*factory)(sim_world);
    for (const std::string& e : sim_world_->configuration_errors()) ADD_FAILURE() << e;
    for (const ParameterOverride& p : sim_world_->parameters().unused_overrides()) {
      ADD_FAILURE() << "SimWorld: unknown parameter " << p.name;
    }
    if (!sim_world_->configuration_errors().empty()) sim_world_.reset();
  }

  if (robot.localised) {
    tf_static_.send("map", robot.odom_frame, Time{}, Eigen::Isometry3d::Identity());
  }
  cmd_subscription_ = probe_.create_subscription<geometry_msgs::msg::Twist>(
      "cmd_vel", QoS::default_qos(),
      [this](const geometry_msgs::msg::Twist& t) { commands_.push_back(t); });
  truth_subscription_ = probe_.create_subscription<nav_msgs::msg::Odometry>(
      "ground_truth/odom", QoS::default_qos().keep_all(),
      [this](const nav_msgs::msg::Odometry& m) { on_ground_truth(m); });
  odom_subscription_ = probe_.create_subscription<nav_msgs::msg::Odometry>(
      "odom", QoS::default_qos().keep_all(),
      [this](const nav_msgs::msg::Odometry& m) { odometry_ = convert::to_pose2(m.pose().pose()); });
  if (robot.publish_camera) {
    camera_watch_ = probe_.create_publisher<sensor_msgs::msg::CameraInfo>("camera/rgb/camera_info",
                                                                          QoS::sensor_data());
    watch_timer_ = probe_.create_timer(std::chrono::milliseconds(10), [this] { watch_camera(); });
  }
  if (robot.drive) {
    cmd_publisher_ = probe_.create_publisher<geometry_msgs::msg::Twist>("cmd_vel");
    drive_timer_ = probe_.create_timer(robot.drive_period, [this, drive = robot.drive] {
      const sim::VelocityCommand c = drive(probe_.now().seconds());
      geometry_msgs::msg::Twist t;
      t.linear().x(c.linear);
      t.angular().z(c.angular);
      cmd_publisher_->publish(t);
    });
  }
}

SimRobot::~SimRobot() {
  sim_world_.reset();
  std::error_code ec;
  std::filesystem::remove_all(folder_, ec);
}

void SimRobot::add_to(Executor& executor) {
  if (sim_world_) executor.add_node(*sim_world_);
  executor.add_node(probe_);
}

void SimRobot::remove_from(Executor& executor) {
  if (sim_world_) executor.remove_node(*sim_world_);
  executor.remove_node(probe_);
}

void SimRobot::on_ground_truth(const nav_msgs::msg::Odometry& m) {
  const Pose2 truth = convert::to_pose2(m.pose().pose());
  if (start_) {
    turned_ += std::abs(angle_diff(truth.yaw, truth_.yaw));
  } else {
    start_ = truth;
  }
  truth_ = truth;
}

void SimRobot::watch_camera() {
  // Another node listens to the camera when camera_info has a subscriber besides the counter's.
  const bool listened = camera_watch_->subscription_count() > 0;
  if (listened && !frame_counter_) {
    frame_counter_ = probe_.create_subscription<sensor_msgs::msg::Image>(
        "camera/rgb/image_raw", QoS::sensor_data().keep_all(),
        [this](const sensor_msgs::msg::Image&) { ++frames_published_; });
  } else if (!listened && frame_counter_) {
    frame_counter_.reset();
  }
}

}  // namespace vantage::mapping::testing
