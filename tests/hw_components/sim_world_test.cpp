// vantage::hw::SimWorld, loaded from its plugin into a container and driven by the
// SimulationExecutor in one process (no DDS): rates of simulated time, the lazy camera,
// cmd_vel and its timeout, collisions, the static mounts, the ground truth, determinism and
// the rejection of bad configurations.

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <numbers>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <spdlog/sinks/ringbuffer_sink.h>

#include <vantage/component_loader.hpp>
#include <vantage/container.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/executor.hpp>
#include <vantage/node.hpp>
#include <vantage/sim/simulation.hpp>

#include "../sim/test_worlds.hpp"
#include <geometry_msgs/msg/twist.hpp>
#include <nav_msgs/msg/odometry.hpp>
#include <sensor_msgs/msg/camera_info.hpp>
#include <sensor_msgs/msg/image.hpp>
#include <sensor_msgs/msg/laser_scan.hpp>
#include <tf2_msgs/msg/tf_message.hpp>
#include <vantage_msgs/msg/collision.hpp>
#include <vantage_msgs/msg/objects_in_view.hpp>
#include <vision_msgs/msg/detection3_d_array.hpp>

namespace vantage::hw {
namespace {

using namespace std::chrono_literals;

constexpr const char* kPerchOffice = VANTAGE_SOURCE_DIR "/config/worlds/perch_office";

ParameterOverride param(std::string name, ParameterValue value) {
  return {std::move(name), std::move(value), "test"};
}

/// Writes a world folder: a rectangular room (walls one cell thick: inner faces at 0.05 m from
/// the map border), a world.yaml with the start pose and, when given, objects.yaml.
std::filesystem::path write_world(const std::string& name, double size_x, double size_y,
                                  const std::string& start, const std::string& objects = "") {
  const auto dir = sim::testing::temp_folder("components_" + name);
  sim::testing::write_room_map(dir, sim::testing::room(size_x, size_y));
  sim::testing::write_text(dir / "world.yaml", "name: " + name + "\nstart: " + start + "\n");
  if (!objects.empty()) sim::testing::write_text(dir / "objects.yaml", objects);
  return dir;
}

template <typename T>
struct Inbox {
  std::vector<std::shared_ptr<const T>> messages;
  std::shared_ptr<Subscription<T>> subscription;
};

/// The component in a container on a SimulationExecutor, and a probe node (simulated time)
/// that subscribes to what it publishes and sends commands.
class Rig {
 public:
  explicit Rig(std::vector<ParameterOverride> parameters)
      : context_(Context::create(in_process())),
        executor_(vantage::SimulationOptions{.clock_publish_period = Duration(0)}, context_),
        loader_(std::vector<std::filesystem::path>{VANTAGE_BINARY_DIR "/lib"}),
        container_("test_container", context_, executor_, loader_),
        probe_("probe", probe_options(context_)) {
    ComponentSpec spec;
    spec.class_name = "vantage::hw::SimWorld";
    spec.name = "sim_world";
    spec.parameters = std::move(parameters);
    spec.parameters.push_back(param("use_sim_time", true));
    loaded_ = container_.load(spec);
    executor_.add_node(probe_);
  }
  ~Rig() { executor_.remove_node(probe_); }

  bool loaded() const { return loaded_.has_value(); }
  std::string error() const { return loaded_ ? std::string() : loaded_.error().message; }
  Node& sim() { return *container_.find(loaded_->id); }
  Node& probe() { return probe_; }
  void run_until(double seconds) { executor_.run_until(Time::from_seconds(seconds)); }

  template <typename T>
  std::unique_ptr<Inbox<T>> listen(const std::string& topic,
                                   QoS qos = QoS::default_qos().keep_all()) {
    auto inbox = std::make_unique<Inbox<T>>();
    inbox->subscription = probe_.create_subscription<T>(
        topic, qos,
        [box = inbox.get()](std::shared_ptr<const T> m) { box->messages.push_back(m); });
    return inbox;
  }

  /// Sends `cmd` on /cmd_vel every 0.1 s of simulated time while now() <= until_s.
  void command_every_100ms(double linear, double angular, double until_s) {
    cmd_pub_ = probe_.create_publisher<geometry_msgs::msg::Twist>("/cmd_vel");
    cmd_timer_ = probe_.create_timer(100ms, [this, linear, angular, until_s] {
      if (probe_.now() > Time::from_seconds(until_s + 1e-6)) return;
      geometry_msgs::msg::Twist t;
      t.linear().x(linear);
      t.angular().z(angular);
      cmd_pub_->publish(t);
    });
  }

 private:
  static ContextOptions in_process() {
    ContextOptions o;
    o.enable_dds = false;
    return o;
  }
  static NodeOptions probe_options(const std::shared_ptr<Context>& context) {
    NodeOptions o;
    o.context = context;
    o.start_parameter_services = false;
    o.parameter_overrides = {param("use_sim_time", true)};
    return o;
  }

  std::shared_ptr<Context> context_;
  vantage::SimulationExecutor executor_;
  ComponentLoader loader_;
  ComponentContainer container_;
  Node probe_;
  Result<LoadedComponent, ComponentError> loaded_;
  std::shared_ptr<Publisher<geometry_msgs::msg::Twist>> cmd_pub_;
  std::shared_ptr<Timer> cmd_timer_;
};

std::int64_t stamp_ns(const std_msgs::msg::Header& h) {
  return convert::from_msg(h.stamp()).nanoseconds();
}

/// Stamps k / rate seconds (rounded to the nanosecond) for k in [first, last].
std::vector<std::int64_t> sample_stamps(double rate, int first, int last) {
  std::vector<std::int64_t> out;
  for (int k = first; k <= last; ++k) out.push_back(std::llround(k * 1e9 / rate));
  return out;
}

template <typename T>
std::vector<std::int64_t> stamps_of(const Inbox<T>& inbox) {
  std::vector<std::int64_t> out;
  for (const auto& m : inbox.messages) out.push_back(stamp_ns(m->header()));
  return out;
}

// ---------------------------------------------------------------------------------------------

TEST(SimWorldTest, PublishesScanAt40HzAndOdomAt50HzOfSimulatedTime) {
  Rig rig({param("world", "perch_office")});
  ASSERT_TRUE(rig.loaded()) << rig.error();
  auto scans = rig.listen<sensor_msgs::msg::LaserScan>("/scan");
  auto odom = rig.listen<nav_msgs::msg::Odometry>("/odom");
  auto truth = rig.listen<nav_msgs::msg::Odometry>("/ground_truth/odom");
  auto tf = rig.listen<tf2_msgs::msg::TFMessage>("/tf");
  rig.run_until(2.0);

  EXPECT_EQ(stamps_of(*scans), sample_stamps(40.0, 0, 80));
  EXPECT_EQ(stamps_of(*odom), sample_stamps(50.0, 0, 100));
  EXPECT_EQ(stamps_of(*truth), sample_stamps(50.0, 0, 100));
  ASSERT_EQ(tf->messages.size(), 101u);
  const auto& t = tf->messages.back()->transforms().at(0);
  EXPECT_EQ(t.header().frame_id(), "odom");
  EXPECT_EQ(t.child_frame_id(), "base_link");

  // A UTM-30LX scan: 1081 beams over 270 degrees, frame laser, walls within range.
  const auto& scan = *scans->messages.front();
  EXPECT_EQ(scan.header().frame_id(), "laser");
  ASSERT_EQ(scan.ranges().size(), 1081u);
  EXPECT_NEAR(scan.angle_min(), -0.75 * M_PI, 1e-6);
  EXPECT_NEAR(scan.angle_max(), 0.75 * M_PI, 1e-6);
  EXPECT_NEAR(scan.angle_increment(), 0.25 * M_PI / 180.0, 1e-7);
  EXPECT_FLOAT_EQ(scan.range_max(), 30.0f);
  EXPECT_FLOAT_EQ(scan.scan_time(), 0.025f);
  int hits = 0;
  for (float r : scan.ranges()) hits += std::isfinite(r) ? 1 : 0;
  EXPECT_GT(hits, 900);

  // Odometry starts at the origin of odom; the truth at the world's start pose.
  const auto& o = *odom->messages.front();
  EXPECT_EQ(o.header().frame_id(), "odom");
  EXPECT_EQ(o.child_frame_id(), "base_link");
  EXPECT_DOUBLE_EQ(o.pose().pose().position().x(), 0.0);
  const auto& g = *truth->messages.front();
  EXPECT_EQ(g.header().frame_id(), "map");
  EXPECT_NEAR(g.pose().pose().position().x(), -4.75, 1e-9);
  EXPECT_NEAR(g.pose().pose().position().y(), -4.6, 1e-9);
}

TEST(SimWorldTest, GroundTruthRateThinsTheTruthButNotTheOdometry) {
  Rig rig({param("world", "perch_office"), param("ground_truth_rate", 10.0)});
  ASSERT_TRUE(rig.loaded()) << rig.error();
  auto odom = rig.listen<nav_msgs::msg::Odometry>("/odom");
  auto truth = rig.listen<nav_msgs::msg::Odometry>("/ground_truth/odom");
  rig.run_until(2.0);
  EXPECT_EQ(stamps_of(*odom), sample_stamps(50.0, 0, 100));
  EXPECT_EQ(stamps_of(*truth), sample_stamps(10.0, 0, 20));
}

TEST(SimWorldTest, CameraRendersAt30HzOnlyWhileSomeoneSubscribes) {
  Rig rig({param("world", "perch_office")});
  ASSERT_TRUE(rig.loaded()) << rig.error();
  auto log = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(64);
  rig.sim().logger().sinks().push_back(log);
  const auto said = [&](const std::string& text) {
    for (const auto& line : log->last_formatted()) {
      if (line.find(text) != std::string::npos) return true;
    }
    return false;
  };
  rig.run_until(1.0);
  EXPECT_FALSE(said("camera started"));

  auto rgb =
      rig.listen<sensor_msgs::msg::Image>("/camera/rgb/image_raw", QoS::sensor_data().keep_all());
  auto depth = rig.listen<sensor_msgs::msg::Image>("/camera/depth_registered/image_raw",
                                                   QoS::sensor_data().keep_all());
  auto info = rig.listen<sensor_msgs::msg::CameraInfo>("/camera/rgb/camera_info",
                                                       QoS::sensor_data().keep_all());
  auto in_view = rig.listen<vantage_msgs::msg::ObjectsInView>("/ground_truth/objects_in_view");
  rig.run_until(2.0);
  EXPECT_TRUE(said("camera started"));
  // Frames 31 .. 60 (t = 31/30 .. 2 s): from the first frame after the subscription on.
  const auto expected = sample_stamps(30.0, 31, 60);
  EXPECT_EQ(stamps_of(*rgb), expected);
  EXPECT_EQ(stamps_of(*depth), expected);
  EXPECT_EQ(stamps_of(*info), expected);
  EXPECT_EQ(stamps_of(*in_view), expected);

  const auto& image = *rgb->messages.front();
  EXPECT_EQ(image.encoding(), "rgb8");
  EXPECT_EQ(image.width(), 640u);
  EXPECT_EQ(image.height(), 480u);
  EXPECT_EQ(image.header().frame_id(), "camera_rgb_optical_frame");
  const auto& d = *depth->messages.front();
  EXPECT_EQ(d.encoding(), "16UC1");
  EXPECT_EQ(d.step(), 640u * 2u);
  // Pinhole intrinsics of a 58 degree horizontal field of view.
  const auto& k = info->messages.front()->k();
  EXPECT_NEAR(k[0], 320.0 / std::tan(29.0 * M_PI / 180.0), 1e-6);
  EXPECT_EQ(info->messages.front()->width(), 640u);

  // Nobody left: the camera stops.
  rgb.reset();
  depth.reset();
  info.reset();
  in_view.reset();
  rig.run_until(2.5);
  EXPECT_TRUE(said("camera stopped"));
}

TEST(SimWorldTest, CmdVelMovesOdometryAsTheSimulationLibrarySays) {
  Rig rig({param("world", "perch_office"), param("seed", 7)});
  ASSERT_TRUE(rig.loaded()) << rig.error();
  auto odom = rig.listen<nav_msgs::msg::Odometry>("/odom");
  auto tf = rig.listen<tf2_msgs::msg::TFMessage>("/tf");
  rig.command_every_100ms(0.3, 0.2, 2.0);
  rig.run_until(3.0);

  // Oracle: the library driven directly with the same commands at the same times.
  auto world = sim::World::load(kPerchOffice, 1);
  ASSERT_TRUE(world) << world.error().message;
  sim::SimulationOptions options;
  options.seed = 7;
  auto simulation = sim::Simulation::create(std::move(*world), options);
  ASSERT_TRUE(simulation);
  std::vector<sim::OdometrySample> expected;
  const sim::SensorDemand odometry_only{.odometry = true, .laser = false, .camera = false};
  for (int k = 1; k <= 20; ++k) {
    for (const auto& s :
         simulation->advance_to(Time::from_seconds(0.1 * k), odometry_only).odometry) {
      expected.push_back(s);
    }
    simulation->command({0.3, 0.2});
  }
  for (const auto& s : simulation->advance_to(Time::from_seconds(3.0), odometry_only).odometry) {
    expected.push_back(s);
  }

  ASSERT_EQ(odom->messages.size(), expected.size());
  ASSERT_EQ(tf->messages.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const auto& m = *odom->messages[i];
    ASSERT_EQ(stamp_ns(m.header()), expected[i].stamp.nanoseconds());
    const Pose2 p = convert::to_pose2(m.pose().pose());
    EXPECT_NEAR(p.x, expected[i].pose.x, 1e-9) << i;
    EXPECT_NEAR(p.y, expected[i].pose.y, 1e-9) << i;
    EXPECT_NEAR(angle_diff(p.yaw, expected[i].pose.yaw), 0.0, 1e-9) << i;
    EXPECT_DOUBLE_EQ(m.twist().twist().linear().x(), expected[i].linear_velocity) << i;
    EXPECT_DOUBLE_EQ(m.twist().twist().angular().z(), expected[i].angular_velocity) << i;
    // Covariance: x, y, yaw of the drift model in the rows/columns 0, 1, 5.
    EXPECT_DOUBLE_EQ(m.pose().covariance()[0], expected[i].pose_covariance(0, 0)) << i;
    EXPECT_DOUBLE_EQ(m.pose().covariance()[5], expected[i].pose_covariance(0, 2)) << i;
    EXPECT_DOUBLE_EQ(m.pose().covariance()[35], expected[i].pose_covariance(2, 2)) << i;
    const Pose2 q = convert::to_pose2(tf->messages[i]->transforms().at(0).transform());
    EXPECT_NEAR(q.x, p.x, 1e-9) << i;
  }
  // It moved, turned left, and the drift covariance grew.
  const auto& last = *odom->messages.back();
  EXPECT_GT(last.pose().pose().position().x(), 0.3);
  EXPECT_GT(last.pose().pose().position().y(), 0.02);
  EXPECT_GT(last.pose().covariance()[0], 0.0);
  EXPECT_DOUBLE_EQ(last.twist().twist().linear().x(), 0.0);  // stopped after the timeout
}

TEST(SimWorldTest, CommandTimeoutBrakesTheRobotToAStop) {
  Rig rig({param("world", "perch_office"), param("odometry.linear_noise", 0.0),
           param("odometry.angular_noise", 0.0), param("odometry.angular_per_linear_noise", 0.0)});
  ASSERT_TRUE(rig.loaded()) << rig.error();
  auto odom = rig.listen<nav_msgs::msg::Odometry>("/odom");
  rig.command_every_100ms(0.3, 0.0, 1.0);  // the last command at t = 1.0 s
  rig.run_until(3.0);

  for (const auto& m : odom->messages) {
    const double t = stamp_ns(m->header()) * 1e-9;
    const double v = m->twist().twist().linear().x();
    if (t >= 0.4 && t <= 1.5) {
      EXPECT_NEAR(v, 0.3, 1e-12) << t;  // 1 m/s^2 ramp from 0.1 s
    }
    if (t >= 1.81) {
      EXPECT_EQ(v, 0.0) << t;  // braking ends 0.3 s after 1.5
    }
  }
  // Oracle: 5 ms physics steps; ramp 0.005 m/s per step to 0.3 (60 steps), cruise until the
  // step starting at 1.5 s (0.5 s after the last command), brake in 59 steps.
  const double ramp = 0.005 * 0.005 * (60 * 61 / 2);
  const double cruise = 0.3 * (1.505 - 0.4);
  const double brake = 0.005 * 0.005 * (59 * 60 / 2);
  const auto& last = *odom->messages.back();
  EXPECT_NEAR(last.pose().pose().position().x(), ramp + cruise + brake, 1e-6);
  EXPECT_NEAR(last.pose().pose().position().y(), 0.0, 1e-9);
}

TEST(SimWorldTest, CollisionsArePublishedAndStopTheRobot) {
  const auto dir = write_world("crate_room", 6.0, 4.0, "[1.0, 2.0, 0.0]",
                               "objects:\n"
                               "  - {name: crate, box: [0.4, 2.0], height: 0.5, "
                               "colour: [170, 128, 78], pose: [3.0, 2.0, 0.0]}\n");
  Rig rig({param("world", dir.string())});
  ASSERT_TRUE(rig.loaded()) << rig.error();
  auto collisions = rig.listen<vantage_msgs::msg::Collision>("/sim/collisions");
  auto truth = rig.listen<nav_msgs::msg::Odometry>("/ground_truth/odom");
  rig.command_every_100ms(0.5, 0.0, 6.0);
  rig.run_until(6.0);
  // Into the crate (face at x = 2.8): the robot (radius 0.2) stops short of it.
  ASSERT_EQ(collisions->messages.size(), 1u);
  const auto& hit = *collisions->messages[0];
  EXPECT_EQ(hit.obstacle(), "crate");
  EXPECT_EQ(hit.total(), 1u);
  EXPECT_EQ(hit.header().frame_id(), "map");
  EXPECT_NEAR(hit.pose().position().x(), 2.8 - 0.2, 0.006);
  EXPECT_GT(stamp_ns(hit.header()), Time::from_seconds(3.0).nanoseconds());
  const auto& stopped = *truth->messages.back();
  EXPECT_NEAR(stopped.pose().pose().position().x(), 2.6, 0.006);
  EXPECT_EQ(stopped.twist().twist().linear().x(), 0.0);

  // Backwards into the west wall (face at x = 0.05).
  rig.command_every_100ms(-0.5, 0.0, 12.0);
  rig.run_until(12.0);
  ASSERT_EQ(collisions->messages.size(), 2u);
  EXPECT_EQ(collisions->messages[1]->obstacle(), "wall");
  EXPECT_EQ(collisions->messages[1]->total(), 2u);
  EXPECT_NEAR(collisions->messages[1]->pose().position().x(), 0.05 + 0.2, 0.006);
}

TEST(SimWorldTest, TfStaticCarriesTheThreeMounts) {
  Rig rig({param("world", "perch_office"),
           param("laser.mount", std::vector<double>{0.12, -0.03, 0.25, 0.1})});
  ASSERT_TRUE(rig.loaded()) << rig.error();
  rig.run_until(0.1);
  // A late joiner gets the latched set.
  auto tf_static = rig.listen<tf2_msgs::msg::TFMessage>("/tf_static", QoS::latched());
  rig.run_until(0.2);
  ASSERT_FALSE(tf_static->messages.empty());
  const auto& transforms = tf_static->messages.back()->transforms();
  ASSERT_EQ(transforms.size(), 3u);
  std::map<std::string, const geometry_msgs::msg::TransformStamped*> by_child;
  for (const auto& t : transforms) by_child[t.child_frame_id()] = &t;
  ASSERT_TRUE(by_child.contains("laser") && by_child.contains("camera_link") &&
              by_child.contains("camera_rgb_optical_frame"));
  EXPECT_EQ(by_child["laser"]->header().frame_id(), "base_link");
  EXPECT_EQ(by_child["camera_link"]->header().frame_id(), "base_link");
  EXPECT_EQ(by_child["camera_rgb_optical_frame"]->header().frame_id(), "camera_link");

  const Eigen::Isometry3d laser = convert::to_eigen(by_child["laser"]->transform());
  EXPECT_TRUE(laser.translation().isApprox(Eigen::Vector3d(0.12, -0.03, 0.25), 1e-12));
  EXPECT_NEAR(Pose2::from_isometry3(laser).yaw, 0.1, 1e-12);
  const Eigen::Isometry3d camera = convert::to_eigen(by_child["camera_link"]->transform());
  EXPECT_TRUE(camera.translation().isApprox(Eigen::Vector3d(0.10, 0.0, 0.45), 1e-12));
  // base_link <- optical frame: the optical axis (z) looks along base_link x, image x (right)
  // along -y, image y (down) along -z; and it equals the camera model's own optical pose.
  const Eigen::Isometry3d optical =
      camera * convert::to_eigen(by_child["camera_rgb_optical_frame"]->transform());
  EXPECT_TRUE(optical.linear().col(2).isApprox(Eigen::Vector3d::UnitX(), 1e-12));
  EXPECT_TRUE(optical.linear().col(0).isApprox(-Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_TRUE(optical.linear().col(1).isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));
  auto model = sim::Camera::create(sim::CameraOptions{});
  ASSERT_TRUE(model);
  EXPECT_TRUE(optical.isApprox(model->optical_pose(Pose2{}), 1e-12));
}

TEST(SimWorldTest, WorldObjectsAreLatchedWithClassBoxAndId) {
  Rig rig({param("world", "perch_office"), param("trial", 2)});
  ASSERT_TRUE(rig.loaded()) << rig.error();
  rig.run_until(0.5);
  auto objects =
      rig.listen<vision_msgs::msg::Detection3DArray>("/sim/world_objects", QoS::latched());
  rig.run_until(0.6);
  ASSERT_EQ(objects->messages.size(), 1u);
  const auto& m = *objects->messages[0];
  EXPECT_EQ(m.header().frame_id(), "map");
  auto world = sim::World::load(kPerchOffice, 2);
  ASSERT_TRUE(world);
  std::vector<const sim::SimObject*> classed;
  for (const auto& o : world->objects()) {
    if (!o.object_class.empty()) classed.push_back(&o);
  }
  ASSERT_EQ(classed.size(), 5u);
  ASSERT_EQ(m.detections().size(), classed.size());
  for (std::size_t i = 0; i < classed.size(); ++i) {
    const auto& d = m.detections()[i];
    const sim::SimObject& o = *classed[i];
    EXPECT_EQ(d.id(), o.name);
    ASSERT_EQ(d.results().size(), 1u);
    EXPECT_EQ(d.results()[0].hypothesis().class_id(), o.object_class);
    EXPECT_NEAR(d.bbox().center().position().x(), o.pose.x, 1e-12);
    EXPECT_NEAR(d.bbox().center().position().y(), o.pose.y, 1e-12);
    EXPECT_NEAR(d.bbox().center().position().z(), o.z + 0.5 * o.height, 1e-12);
    EXPECT_NEAR(d.bbox().size().z(), o.height, 1e-12);
    EXPECT_NEAR(angle_diff(convert::to_pose2(d.bbox().center()).yaw, o.pose.yaw), 0.0, 1e-9);
  }
}

TEST(SimWorldTest, GroundTruthOfEachFrameSharesItsStampAndDescribesTheObject) {
  // A chair 2.5 m ahead of the robot, its recognisable front turned to the camera.
  const auto dir = write_world("chair_room", 6.0, 4.0, "[1.0, 2.0, 0.0]",
                               "objects:\n"
                               "  - {name: chair_1, class: chair, box: [0.5, 0.5], height: 0.9, "
                               "colour: [36, 84, 160], texture: checker, sides: [front], "
                               "pose: [3.5, 2.0, 3.14159265358979]}\n");
  Rig rig({param("world", dir.string())});
  ASSERT_TRUE(rig.loaded()) << rig.error();
  auto rgb =
      rig.listen<sensor_msgs::msg::Image>("/camera/rgb/image_raw", QoS::sensor_data().keep_all());
  auto in_view = rig.listen<vantage_msgs::msg::ObjectsInView>("/ground_truth/objects_in_view");
  rig.run_until(0.5);
  ASSERT_EQ(rgb->messages.size(), 16u);  // frames 0 .. 15
  EXPECT_EQ(stamps_of(*in_view), stamps_of(*rgb));
  for (const auto& frame : in_view->messages) {
    EXPECT_EQ(frame->header().frame_id(), "camera_rgb_optical_frame");
    ASSERT_EQ(frame->objects().size(), 1u);
    const auto& o = frame->objects()[0];
    EXPECT_EQ(o.id(), "chair_1");
    EXPECT_EQ(o.class_name(), "chair");
    EXPECT_NEAR(o.unoccluded_fraction(), 1.0, 1e-9);
    EXPECT_NEAR(o.distance(), 3.5 - 1.1, 0.01);  // from the optical centre, 0.1 m ahead
    EXPECT_NEAR(o.view_angle(), 0.0, 0.01);
    EXPECT_NEAR(o.center_x(), 3.5, 1e-12);
    EXPECT_NEAR(o.center_z(), 0.45, 1e-12);
    EXPECT_NEAR(o.size_x(), 0.5, 1e-12);
    // The box is in the middle columns of the image.
    EXPECT_LT(std::abs(o.visible_x() + 0.5 * o.visible_width() - 320.0), 4.0);
    EXPECT_GT(o.pixel_area(), 1000.0);
  }
}

TEST(SimWorldTest, SameSeedGivesTheSameMessages) {
  const auto run = [](std::int64_t seed) {
    Rig rig({param("world", "perch_office"), param("seed", seed)});
    EXPECT_TRUE(rig.loaded()) << rig.error();
    auto scans = rig.listen<sensor_msgs::msg::LaserScan>("/scan");
    auto odom = rig.listen<nav_msgs::msg::Odometry>("/odom");
    auto depth = rig.listen<sensor_msgs::msg::Image>("/camera/depth_registered/image_raw",
                                                     QoS::sensor_data().keep_all());
    rig.command_every_100ms(0.4, -0.3, 0.8);
    rig.run_until(1.0);
    std::vector<float> ranges;
    std::vector<double> poses;
    std::vector<std::uint8_t> pixels;
    for (const auto& s : scans->messages)
      ranges.insert(ranges.end(), s->ranges().begin(), s->ranges().end());
    for (const auto& o : odom->messages) {
      poses.push_back(o->pose().pose().position().x());
      poses.push_back(o->pose().pose().orientation().z());
    }
    for (const auto& d : depth->messages)
      pixels.insert(pixels.end(), d->data().begin(), d->data().end());
    return std::tuple{ranges, poses, pixels};
  };
  const auto a = run(11), b = run(11), c = run(12);
  ASSERT_FALSE(std::get<0>(a).empty());
  ASSERT_FALSE(std::get<2>(a).empty());
  // Bitwise equality (NaN-free comparison of the float bytes).
  EXPECT_EQ(0, std::memcmp(std::get<0>(a).data(), std::get<0>(b).data(),
                           std::get<0>(a).size() * sizeof(float)));
  EXPECT_EQ(std::get<1>(a), std::get<1>(b));
  EXPECT_EQ(std::get<2>(a), std::get<2>(b));
  EXPECT_NE(std::get<1>(a), std::get<1>(c));
  EXPECT_NE(std::get<2>(a), std::get<2>(c));
}

TEST(SimWorldTest, ConfigFolderComesFromTheEnvironmentWhenSet) {
  const auto config = sim::testing::temp_folder("components_config");
  const auto world = config / "worlds" / "tiny";
  std::filesystem::create_directories(world);
  sim::testing::write_room_map(world, sim::testing::room(3.0, 3.0));
  ::setenv("VANTAGE_CONFIG_DIR", config.c_str(), 1);
  Rig tiny({param("world", "tiny")});
  Rig shipped({param("world", "perch_office")});
  ::unsetenv("VANTAGE_CONFIG_DIR");
  EXPECT_TRUE(tiny.loaded()) << tiny.error();
  ASSERT_FALSE(shipped.loaded());
  EXPECT_NE(shipped.error().find("unknown world 'perch_office'"), std::string::npos);
  EXPECT_NE(shipped.error().find("tiny"), std::string::npos);  // the worlds it knows
}

// ---------------------------------------------------------------------------------------------
// Configurations the container refuses, with a message naming the problem.

TEST(SimWorldConfigTest, UnknownWorldIsRejectedListingTheShippedOnes) {
  Rig rig({param("world", "atlantis")});
  ASSERT_FALSE(rig.loaded());
  EXPECT_NE(rig.error().find("rejected its configuration"), std::string::npos) << rig.error();
  EXPECT_NE(rig.error().find("unknown world 'atlantis'"), std::string::npos) << rig.error();
  EXPECT_NE(rig.error().find("perch_office"), std::string::npos) << rig.error();
}

TEST(SimWorldConfigTest, OutOfRangeRateIsRejectedNamingTheParameter) {
  Rig rig({param("laser.rate", 1000.0)});
  ASSERT_FALSE(rig.loaded());
  EXPECT_NE(rig.error().find("laser.rate"), std::string::npos) << rig.error();
  Rig camera({param("camera.rate", 0.0)});
  ASSERT_FALSE(camera.loaded());
  EXPECT_NE(camera.error().find("camera.rate"), std::string::npos) << camera.error();
}

TEST(SimWorldConfigTest, MissingTrialIsRejected) {
  Rig rig({param("world", "perch_office"), param("trial", 9)});
  ASSERT_FALSE(rig.loaded());
  EXPECT_NE(rig.error().find("placement"), std::string::npos) << rig.error();
}

TEST(SimWorldConfigTest, MalformedMountAndLaserFanAreRejected) {
  Rig mount({param("camera.mount", std::vector<double>{0.1, 0.0})});
  ASSERT_FALSE(mount.loaded());
  EXPECT_NE(mount.error().find("camera.mount must be [x, y, z, yaw]"), std::string::npos)
      << mount.error();
  Rig fan({param("laser.angle_max", 1.0)});
  ASSERT_FALSE(fan.loaded());
  EXPECT_NE(fan.error().find("whole number of laser.angle_increment"), std::string::npos)
      << fan.error();
}

TEST(SimWorldConfigTest, InconsistentOptionsAreRejectedByTheLibraryCheck) {
  // The library's own validation: a start clearance smaller than the robot.
  Rig rig({param("drive.radius", 0.5), param("start_clearance", 0.3)});
  ASSERT_FALSE(rig.loaded());
  EXPECT_NE(rig.error().find("start_clearance"), std::string::npos) << rig.error();
}

TEST(SimWorldConfigTest, EmptyFrameIsRejected) {
  Rig rig({param("odom_frame", "")});
  ASSERT_FALSE(rig.loaded());
  EXPECT_NE(rig.error().find("odom_frame must not be empty"), std::string::npos) << rig.error();
  Rig laser({param("laser.frame_id", "")});
  ASSERT_FALSE(laser.loaded());
  EXPECT_NE(laser.error().find("laser.frame_id must not be empty"), std::string::npos)
      << laser.error();
}

TEST(SimWorldConfigTest, ParametersKeepTheirNamesTypesAndDefaultsAndAreReadOnly) {
  constexpr double kPi = std::numbers::pi;
  const std::map<std::string, ParameterValue> expected = {
      {"world", "perch_office"},
      {"trial", 1},
      {"seed", 1},
      {"start_clearance", 0.35},
      {"world_frame", "map"},
      {"odom_frame", "odom"},
      {"base_frame", "base_link"},
      {"publish_tf", true},
      {"drive.radius", 0.2},
      {"drive.body_height", 0.5},
      {"drive.max_linear_speed", 0.5},
      {"drive.max_angular_speed", 1.5},
      {"drive.max_linear_acceleration", 1.0},
      {"drive.max_angular_acceleration", 3.0},
      {"drive.cmd_vel_timeout", 0.5},
      {"drive.physics_rate", 200.0},
      {"odometry.rate", 50.0},
      {"odometry.linear_noise", 0.01},
      {"odometry.angular_noise", 0.02},
      {"odometry.angular_per_linear_noise", 0.01},
      {"odometry.start_at_world_pose", false},
      {"laser.rate", 40.0},
      {"laser.angle_min", -0.75 * kPi},
      {"laser.angle_max", -0.75 * kPi + 1080 * (2.0 * kPi / 1440)},
      {"laser.angle_increment", 2.0 * kPi / 1440},
      {"laser.range_min", 0.023},
      {"laser.range_max", 30.0},
      {"laser.noise_stddev", 0.010},
      {"laser.far_noise_stddev", 0.0167},
      {"laser.far_range", 10.0},
      {"laser.noise_clamp", 3.0},
      {"laser.scan_time", 0.025},
      {"laser.mount", std::vector<double>{0.05, 0.0, 0.20, 0.0}},
      {"laser.frame_id", "laser"},
      {"camera.rate", 30.0},
      {"camera.width", 640},
      {"camera.height", 480},
      {"camera.hfov", 58.0 * kPi / 180.0},
      {"camera.vfov", 45.0 * kPi / 180.0},
      {"camera.depth_min", 0.8},
      {"camera.depth_max", 3.5},
      {"camera.depth_noise_coefficient", 1.5e-3},
      {"camera.baseline", 0.075},
      {"camera.disparity_subpixels", 8},
      {"camera.rgb_noise_stddev", 2.0},
      {"camera.ambient", 0.45},
      {"camera.attenuation", 0.04},
      {"camera.mount", std::vector<double>{0.10, 0.0, 0.45, 0.0}},
      {"camera.frame_id", "camera_rgb_optical_frame"},
      {"camera.link_frame", "camera_link"},
      {"ground_truth_rate", 0.0},
  };
  Rig rig({});
  ASSERT_TRUE(rig.loaded()) << rig.error();
  const ParameterStore& store = rig.sim().parameters();
  for (const auto& [name, value] : expected) {
    const auto actual = store.get(name);
    ASSERT_TRUE(actual) << name;
    EXPECT_EQ(*actual, value) << name << ": " << actual->to_string();
    EXPECT_TRUE(store.describe(name)->read_only) << name;
  }
  for (const std::string& name : store.names()) {
    if (name != "use_sim_time") {
      EXPECT_TRUE(expected.contains(name)) << name;
    }
  }
  // Ranges as before (the accelerations have no upper bound now).
  EXPECT_EQ(store.describe("camera.width")->integer_range->to, 4096);
  EXPECT_EQ(store.describe("laser.rate")->floating_point_range->to, 200.0);
  EXPECT_EQ(store.describe("drive.radius")->floating_point_range->from, 0.01);
}

TEST(SimWorldConfigTest, UnknownParameterIsRejected) {
  Rig rig({param("laser.rte", 40.0)});
  ASSERT_FALSE(rig.loaded());
  EXPECT_NE(rig.error().find("unknown parameter 'laser.rte'"), std::string::npos) << rig.error();
}

}  // namespace
}  // namespace vantage::hw
