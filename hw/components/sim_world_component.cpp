// vantage::hw::SimWorld: the simulated robot (vantage::sim) as a component. It publishes what
// the real drivers publish, at their rates in node-clock time:
//   scan                            sensor_msgs/LaserScan, 40 Hz, frame laser (reliable, depth 20
//                                   like urg_node2)
//   camera/rgb/image_raw            sensor_msgs/Image rgb8, 30 Hz   } sensor data QoS, frame
//   camera/depth_registered/image_raw  sensor_msgs/Image 16UC1 mm   } camera_rgb_optical_frame;
//   camera/rgb/camera_info          sensor_msgs/CameraInfo          } rendered only while one of
//                                   them (or ground_truth/objects_in_view) has a subscriber
//   odom                            nav_msgs/Odometry odom -> base_link, 50 Hz, with covariance
//   /tf                             odom -> base_link at each odometry sample
//   /tf_static                      base_link -> laser, base_link -> camera_link,
//                                   camera_link -> camera_rgb_optical_frame
//   ground_truth/odom               nav_msgs/Odometry map -> base_link, the truth (evaluation)
//   ground_truth/objects_in_view    vantage_msgs/ObjectsInView, one per camera frame, same stamp
//   sim/collisions                  vantage_msgs/Collision
//   sim/world_objects               vision_msgs/Detection3DArray (latched), the objects with a
//                                   class of the world's placement
// and follows cmd_vel (geometry_msgs/Twist; the robot brakes to a stop drive.cmd_vel_timeout
// after the last command). A timer at drive.physics_rate advances the simulation to now();
// stamps are the time of each sample. Same seed, same messages under the SimulationExecutor.

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include <vantage/component.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/convert/image.hpp>
#include <vantage/convert/laser_scan.hpp>
#include <vantage/hw/sim_world_messages.hpp>
#include <vantage/sim/simulation.hpp>
#include <vantage/sim/world_catalog.hpp>
#include <vantage/tf/transform_broadcaster.hpp>

#include <geometry_msgs/msg/twist.hpp>
#include <nav_msgs/msg/odometry.hpp>
#include <sensor_msgs/msg/camera_info.hpp>
#include <sensor_msgs/msg/image.hpp>
#include <sensor_msgs/msg/laser_scan.hpp>

#ifndef VANTAGE_CONFIG_DIR
#error "VANTAGE_CONFIG_DIR (the folder of config/worlds) must be defined by the build"
#endif

namespace vantage::hw {
namespace {

/// The folder of the shipped worlds: $VANTAGE_CONFIG_DIR/worlds, else the build's config/.
std::filesystem::path shipped_worlds_folder() {
  const char* env = std::getenv("VANTAGE_CONFIG_DIR");
  const std::filesystem::path config = env != nullptr && *env != '\0' ? env : VANTAGE_CONFIG_DIR;
  return config / "worlds";
}

struct Frames {
  std::string world = "map";
  std::string odom = "odom";
  MountFrames mount;
};

}  // namespace

class SimWorld : public Node {
 public:
  explicit SimWorld(const NodeOptions& options) : Node("sim_world", options) {
    sim::SimulationOptions sim_options;
    std::string world_name;
    int trial = 1;
    if (!declare_options(sim_options, world_name, trial)) return;
    if (auto r = sim_options.validate(); !r) {
      report_configuration_error(r.error().message);
      return;
    }
    auto folder = sim::find_world(world_name, shipped_worlds_folder());
    if (!folder) {
      report_configuration_error("world: " + folder.error().message);
      return;
    }
    auto world = sim::World::load(*folder, trial);
    if (!world) {
      report_configuration_error(world.error().message);
      return;
    }
    auto simulation = sim::Simulation::create(std::move(*world), sim_options);
    if (!simulation) {
      report_configuration_error(simulation.error().message);
      return;
    }
    sim_.emplace(std::move(*simulation));
    start_publishing(sim_options.drive.physics_rate);
    const sim::World& w = sim_->world();
    const Pose2 start = sim_->start_pose();
    logger().info("world '{}' ({}), trial {} of {}: {} objects; robot at ({:.2f}, {:.2f}, {:.2f})",
                  w.properties().name, folder->string(), w.placement(), w.placement_count(),
                  w.objects().size(), start.x, start.y, start.yaw);
  }

 private:
  // ------------------------------------------------------------------------------------------
  // Parameters

  double real(const std::string& name, double value, double from, double to,
              const std::string& description) {
    ParameterDescriptor d;
    d.description = description;
    d.read_only = true;
    d.floating_point_range = FloatingPointRange{from, to, 0.0};
    return declare_parameter<double>(name, value, d);
  }
  std::int64_t integer(const std::string& name, std::int64_t value, std::int64_t from,
                       std::int64_t to, const std::string& description) {
    ParameterDescriptor d;
    d.description = description;
    d.read_only = true;
    d.integer_range = IntegerRange{from, to, 0};
    return declare_parameter<std::int64_t>(name, value, d);
  }
  std::string text(const std::string& name, const std::string& value,
                   const std::string& description) {
    ParameterDescriptor d;
    d.description = description;
    d.read_only = true;
    const std::string v = declare_parameter<std::string>(name, value, d);
    if (v.empty()) report_configuration_error(name + " must not be empty");
    return v;
  }
  bool flag(const std::string& name, bool value, const std::string& description) {
    ParameterDescriptor d;
    d.description = description;
    d.read_only = true;
    return declare_parameter<bool>(name, value, d);
  }
  /// [x, y, z, yaw] of a sensor on base_link.
  sim::SensorMount mount(const std::string& name, const sim::SensorMount& value,
                         const std::string& description) {
    ParameterDescriptor d;
    d.description = description;
    d.read_only = true;
    const auto v = declare_parameter<std::vector<double>>(
        name, std::vector<double>{value.x, value.y, value.z, value.yaw}, d);
    if (v.size() != 4 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]) ||
        !std::isfinite(v[3])) {
      report_configuration_error(fmt::format(
          "{} must be [x, y, z, yaw] (4 finite numbers: metres, radians), got {} values", name,
          v.size()));
      return value;
    }
    return {v[0], v[1], v[2], v[3]};
  }

  /// Declares every parameter; false when the configuration is already known to be unusable.
  bool declare_options(sim::SimulationOptions& o, std::string& world_name, int& trial) {
    world_name = text("world", "perch_office",
                      "A world shipped in config/worlds (perch_office, aws_small_house, "
                      "intel_lab, aces) or the path of a world folder (with a '/')");
    trial = static_cast<int>(
        integer("trial", 1, 1, 1000, "Object placement of the world (trial number, 1-based)"));
    o.seed = static_cast<std::uint64_t>(
        integer("seed", 1, 0, std::numeric_limits<std::int64_t>::max(),
                "Seed of every random stream (noise, start pose): same seed, same messages"));
    o.start_clearance = real("start_clearance", o.start_clearance, 0.01, 10.0,
                             "Clearance (m) of a start pose drawn from the seed when the world "
                             "names none");
    frames_.world = text("world_frame", frames_.world,
                         "Frame of the world map: parent of the ground truth and the objects");
    frames_.odom = text("odom_frame", frames_.odom, "Odometry frame (parent of base_link)");
    frames_.mount.base = text("base_frame", frames_.mount.base, "Frame of the robot base");
    publish_tf_ = flag("publish_tf", true, "Broadcast odom -> base_link on /tf");

    sim::DriveOptions& d = o.drive;
    d.radius = real("drive.radius", d.radius, 0.01, 2.0, "Robot disc radius (m)");
    d.body_height = real("drive.body_height", d.body_height, 0.01, 5.0,
                         "Objects whose base is below this height (m) collide with the robot");
    d.max_linear_speed =
        real("drive.max_linear_speed", d.max_linear_speed, 0.01, 10.0, "Speed limit (m/s)");
    d.max_angular_speed =
        real("drive.max_angular_speed", d.max_angular_speed, 0.01, 20.0, "Turn rate limit (rad/s)");
    d.max_linear_acceleration = real("drive.max_linear_acceleration", d.max_linear_acceleration,
                                     0.01, 50.0, "Acceleration and braking limit (m/s^2)");
    d.max_angular_acceleration = real("drive.max_angular_acceleration", d.max_angular_acceleration,
                                      0.01, 100.0, "Angular acceleration limit (rad/s^2)");
    d.command_timeout =
        from_seconds(real("drive.cmd_vel_timeout", to_seconds(d.command_timeout), 0.01, 60.0,
                          "Seconds without a cmd_vel after which the robot "
                          "brakes to a stop"));
    d.physics_rate = real("drive.physics_rate", d.physics_rate, 10.0, 10000.0,
                          "Physics steps per second; also the rate of the component's timer");

    sim::OdometryOptions& n = o.odometry;
    n.rate = real("odometry.rate", n.rate, 1.0, 1000.0, "Odometry messages per second (Hz)");
    n.linear_noise = real("odometry.linear_noise", n.linear_noise, 0.0, 1.0,
                          "Drift of the travelled distance, m per sqrt(m)");
    n.angular_noise = real("odometry.angular_noise", n.angular_noise, 0.0, 1.0,
                           "Drift of the turned angle, rad per sqrt(rad)");
    n.angular_per_linear_noise =
        real("odometry.angular_per_linear_noise", n.angular_per_linear_noise, 0.0, 1.0,
             "Heading drift per travelled distance, rad per sqrt(m)");
    n.start_at_world_pose =
        flag("odometry.start_at_world_pose", n.start_at_world_pose,
             "Start the odom frame at the start pose in the world frame (a map made from it is "
             "then in world coordinates, for evaluation) instead of at the robot");

    sim::LaserOptions& l = o.laser;
    const double pi = std::numbers::pi;
    l.rate = real("laser.rate", l.rate, 1.0, 200.0, "Scans per second (Hz)");
    const double angle_min = real("laser.angle_min", l.angle_min, -pi, pi,
                                  "Angle of the first beam (rad, counter-clockwise from x)");
    const double angle_max =
        real("laser.angle_max", l.angle_min + (l.beams - 1) * l.angle_increment, -pi, pi,
             "Angle of the last beam (rad)");
    l.angle_increment =
        real("laser.angle_increment", l.angle_increment, 1e-4, 0.5, "Angle between beams (rad)");
    l.range_min = real("laser.range_min", l.range_min, 0.0, 100.0,
                       "Shortest range (m); closer returns are NaN");
    l.range_max = real("laser.range_max", l.range_max, 0.1, 200.0,
                       "Longest range (m); no return within it is +inf");
    l.noise_stddev = real("laser.noise_stddev", l.noise_stddev, 0.0, 1.0,
                          "Range noise sigma (m) up to laser.far_range");
    l.far_noise_stddev = real("laser.far_noise_stddev", l.far_noise_stddev, 0.0, 1.0,
                              "Range noise sigma (m) beyond laser.far_range");
    l.far_range =
        real("laser.far_range", l.far_range, 0.0, 200.0, "Range (m) where the far noise starts");
    l.noise_clamp = real("laser.noise_clamp", l.noise_clamp, 0.0, 10.0,
                         "Range errors are clamped at this many sigma");
    l.scan_time = real("laser.scan_time", l.scan_time, 1e-3, 1.0,
                       "Seconds per mirror revolution (LaserScan scan_time)");
    l.mount = mount("laser.mount", l.mount, "Laser on base_link: [x, y, z, yaw] (m, rad)");
    l.frame_id = text("laser.frame_id", l.frame_id, "Frame of the scans");
    frames_.mount.laser = l.frame_id;
    bool usable = true;
    if (!(angle_max > angle_min)) {
      report_configuration_error(fmt::format(
          "laser.angle_max ({}) must exceed laser.angle_min ({})", angle_max, angle_min));
      usable = false;
    } else {
      const double steps = (angle_max - angle_min) / l.angle_increment;
      if (std::abs(steps - std::round(steps)) > 1e-3) {
        report_configuration_error(
            fmt::format("laser.angle_max - laser.angle_min ({} rad) must be a whole number of "
                        "laser.angle_increment ({} rad)",
                        angle_max - angle_min, l.angle_increment));
        usable = false;
      }
      l.angle_min = angle_min;
      l.beams = static_cast<int>(std::lround(steps)) + 1;
    }

    sim::CameraOptions& c = o.camera;
    c.rate = real("camera.rate", c.rate, 1.0, 120.0, "Frames per second (Hz)");
    c.width = static_cast<int>(integer("camera.width", c.width, 16, 4096, "Image width (px)"));
    c.height = static_cast<int>(integer("camera.height", c.height, 16, 4096, "Image height (px)"));
    c.hfov = real("camera.hfov", c.hfov, 0.1, 3.0, "Horizontal field of view (rad)");
    c.vfov = real("camera.vfov", c.vfov, 0.1, 3.0, "Vertical field of view (rad)");
    c.depth_min = real("camera.depth_min", c.depth_min, 0.05, 5.0, "Nearest depth (m)");
    c.depth_max = real("camera.depth_max", c.depth_max, 0.1, 5.0,
                       "Farthest depth (m); beyond it depth is 0 (no return)");
    c.depth_noise_coefficient = real("camera.depth_noise_coefficient", c.depth_noise_coefficient,
                                     0.0, 0.1, "Depth noise sigma = this * z^2 (1/m)");
    c.baseline = real("camera.baseline", c.baseline, 0.01, 1.0,
                      "Projector-camera baseline (m) of the disparity model");
    c.disparity_subpixels =
        static_cast<int>(integer("camera.disparity_subpixels", c.disparity_subpixels, 0, 64,
                                 "Disparity quantisation: 1/this pixel (0 = none)"));
    c.rgb_noise_stddev = real("camera.rgb_noise_stddev", c.rgb_noise_stddev, 0.0, 64.0,
                              "Colour noise sigma (intensity levels 0-255)");
    c.ambient = real("camera.ambient", c.ambient, 0.0, 1.0,
                     "Share of light independent of the incidence angle");
    c.attenuation = real("camera.attenuation", c.attenuation, 0.0, 1.0,
                         "Brightness falls as 1 / (1 + this * depth)");
    c.mount = mount("camera.mount", c.mount, "Camera on base_link: [x, y, z, yaw] (m, rad)");
    c.frame_id = text("camera.frame_id", c.frame_id, "Optical frame of the images");
    frames_.mount.camera_optical = c.frame_id;
    frames_.mount.camera_link = text("camera.link_frame", frames_.mount.camera_link,
                                     "Camera body frame (x forward), parent of camera.frame_id");
    return usable && configuration_errors().empty();
  }

  // ------------------------------------------------------------------------------------------
  // Topics

  void start_publishing(double physics_rate) {
    scan_pub_ =
        create_publisher<sensor_msgs::msg::LaserScan>("scan", QoS{}.reliable().keep_last(20));
    rgb_pub_ =
        create_publisher<sensor_msgs::msg::Image>("camera/rgb/image_raw", QoS::sensor_data());
    depth_pub_ = create_publisher<sensor_msgs::msg::Image>("camera/depth_registered/image_raw",
                                                           QoS::sensor_data());
    info_pub_ = create_publisher<sensor_msgs::msg::CameraInfo>("camera/rgb/camera_info",
                                                               QoS::sensor_data());
    odom_pub_ = create_publisher<nav_msgs::msg::Odometry>("odom", QoS::default_qos());
    truth_pub_ = create_publisher<nav_msgs::msg::Odometry>("ground_truth/odom", QoS::default_qos());
    in_view_pub_ = create_publisher<vantage_msgs::msg::ObjectsInView>(
        "ground_truth/objects_in_view", QoS::default_qos());
    collision_pub_ =
        create_publisher<vantage_msgs::msg::Collision>("sim/collisions", QoS::default_qos());
    world_objects_pub_ =
        create_publisher<vision_msgs::msg::Detection3DArray>("sim/world_objects", QoS::latched());
    tf_ = std::make_unique<tf::TransformBroadcaster>(*this);
    tf_static_ = std::make_unique<tf::StaticTransformBroadcaster>(*this);
    cmd_sub_ = create_subscription<geometry_msgs::msg::Twist>(
        "cmd_vel", QoS::default_qos(), [this](const geometry_msgs::msg::Twist& m) { command(m); });

    if (clock().started()) start_ = now();
    const Time stamp = start_.value_or(Time(0));
    tf_static_->send(mount_transforms(sim_->laser().options().mount, sim_->camera().options().mount,
                                      frames_.mount, stamp));
    world_objects_pub_->publish(world_objects_message(sim_->world(), stamp, frames_.world));
    timer_ = create_timer(from_seconds(1.0 / physics_rate), [this] { step(); });
  }

  void command(const geometry_msgs::msg::Twist& m) {
    // The command applies from the time it arrives: first simulate up to now.
    step();
    if (!std::isfinite(m.linear().x()) || !std::isfinite(m.angular().z())) {
      logger().warn("ignored a cmd_vel with a non-finite velocity");
      return;
    }
    sim_->command({m.linear().x(), m.angular().z()});
  }

  bool camera_wanted() const {
    return rgb_pub_->subscription_count() + depth_pub_->subscription_count() +
               info_pub_->subscription_count() + in_view_pub_->subscription_count() >
           0;
  }

  void step() {
    const Time t = now();
    if (!start_) start_ = t;  // a simulated clock that started after construction
    // advance_to ignores a time that is not ahead (a clock that went back).
    const Time target(t.nanoseconds() - start_->nanoseconds());
    const bool camera = camera_wanted();
    if (camera != camera_on_) {
      camera_on_ = camera;
      logger().info(camera ? "camera started (a subscriber appeared)"
                           : "camera stopped (no subscriber left)");
    }
    sim::StepOutput out =
        sim_->advance_to(target, {.odometry = true, .laser = true, .camera = camera});
    for (const sim::OdometrySample& s : out.odometry) publish_odometry(s);
    for (sim::ScanSample& s : out.scans) {
      s.scan.stamp = stamp(s.scan.stamp);
      scan_pub_->publish(convert::to_message(s.scan, sim_->laser().options().frame_id,
                                             sim_->laser().options().scan_time));
    }
    for (const sim::CameraFrame& f : out.frames) publish_frame(f);
    for (const sim::CollisionEvent& c : out.collisions) {
      const auto m = collision_message(sim_->world(), c, stamp(c.stamp),
                                       static_cast<std::uint32_t>(++collisions_), frames_.world);
      logger().warn("collision with {} at ({:.2f}, {:.2f}): the robot stopped", m.obstacle(),
                    c.pose.x, c.pose.y);
      collision_pub_->publish(m);
    }
  }

  Time stamp(Time sim_time) const { return Time(start_->nanoseconds() + sim_time.nanoseconds()); }

  void publish_odometry(const sim::OdometrySample& s) {
    const Time t = stamp(s.stamp);
    odom_pub_->publish(odometry_message(s, t, frames_.odom, frames_.mount.base));
    truth_pub_->publish(ground_truth_message(s, t, frames_.world, frames_.mount.base));
    if (publish_tf_) {
      tf_->send(frames_.odom, frames_.mount.base, t, s.pose.to_isometry3());
    }
  }

  void publish_frame(const sim::CameraFrame& f) {
    const Time t = stamp(f.stamp);
    const std::string& frame = sim_->camera().options().frame_id;
    auto rgb = convert::to_message(f.image.rgb, "rgb8", t, frame);
    auto depth = convert::to_message(f.image.depth, "16UC1", t, frame);
    if (!rgb || !depth) {
      logger().error("camera frame not converted: {}",
                     (!rgb ? rgb.error() : depth.error()).message);
      return;
    }
    rgb_pub_->publish(std::move(*rgb));
    depth_pub_->publish(std::move(*depth));
    info_pub_->publish(convert::camera_info(sim_->camera().intrinsics(), t, frame));
    in_view_pub_->publish(objects_in_view_message(sim_->world(), f.image.objects, t, frame));
  }

  Frames frames_;
  bool publish_tf_ = true;
  std::optional<sim::Simulation> sim_;
  /// Node-clock time of simulated time 0.
  std::optional<Time> start_;
  bool camera_on_ = false;
  std::uint64_t collisions_ = 0;

  std::shared_ptr<Publisher<sensor_msgs::msg::LaserScan>> scan_pub_;
  std::shared_ptr<Publisher<sensor_msgs::msg::Image>> rgb_pub_;
  std::shared_ptr<Publisher<sensor_msgs::msg::Image>> depth_pub_;
  std::shared_ptr<Publisher<sensor_msgs::msg::CameraInfo>> info_pub_;
  std::shared_ptr<Publisher<nav_msgs::msg::Odometry>> odom_pub_;
  std::shared_ptr<Publisher<nav_msgs::msg::Odometry>> truth_pub_;
  std::shared_ptr<Publisher<vantage_msgs::msg::ObjectsInView>> in_view_pub_;
  std::shared_ptr<Publisher<vantage_msgs::msg::Collision>> collision_pub_;
  std::shared_ptr<Publisher<vision_msgs::msg::Detection3DArray>> world_objects_pub_;
  std::unique_ptr<tf::TransformBroadcaster> tf_;
  std::unique_ptr<tf::StaticTransformBroadcaster> tf_static_;
  std::shared_ptr<Subscription<geometry_msgs::msg::Twist>> cmd_sub_;
  std::shared_ptr<Timer> timer_;
};

}  // namespace vantage::hw

VANTAGE_REGISTER_COMPONENT(vantage::hw::SimWorld)
