// vantage::hw::SimWorld: the simulated robot (vantage::sim) as a component. It publishes what
// the real drivers publish, at their rates in node-clock time:
//   scan                            sensor_msgs/LaserScan, 40 Hz, frame laser (reliable, depth 20
//                                   like urg_node2)
//   camera/rgb/image_raw            sensor_msgs/Image rgb8, 30 Hz   } sensor data QoS, frame
//   camera/depth_registered/image_raw  sensor_msgs/Image 16UC1 mm   } camera_rgb_optical_frame;
//   camera/rgb/camera_info          sensor_msgs/CameraInfo          } rendered only while one of
//                                   them has a subscriber (ground_truth/objects_in_view alone
//                                   needs no shading: the frames then carry no image)
//   odom                            nav_msgs/Odometry odom -> base_link, 50 Hz, with covariance
//   /tf                             odom -> base_link at each odometry sample
//   /tf_static                      base_link -> laser, base_link -> camera_link,
//                                   camera_link -> camera_rgb_optical_frame
//   ground_truth/odom               nav_msgs/Odometry map -> base_link, the truth (evaluation),
//                                   with each odometry sample or at ground_truth_rate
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
#include <utility>
#include <vector>


#include <vantage/base/options.hpp>
#include <vantage/component.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/convert/image.hpp>
#include <vantage/convert/laser_scan.hpp>
#include <vantage/hw/sim_world_messages.hpp>
#include <vantage/option_binding.hpp>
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

std::vector<double> mount_list(const sim::SensorMount& m) { return {m.x, m.y, m.z, m.yaw}; }

/// [x, y, z, yaw] of a sensor on base_link.
sim::SimResult<sim::SensorMount> mount_of(const std::string& name, const std::vector<double>& v) {
  if (v.size() != 4 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]) ||
      !std::isfinite(v[3])) {
    return vantage::fail(
        sim::SimError::kOption,
        "{} must be [x, y, z, yaw] (4 finite numbers: metres, radians), got {} values", name,
        v.size());
  }
  return sim::SensorMount{v[0], v[1], v[2], v[3]};
}

double last_beam_angle(const sim::LaserOptions& l) {
  return l.angle_min + (l.beams - 1) * l.angle_increment;
}

/// The component's parameters: the simulator's options (vantage::sim, names as in its schema
/// but for laser.beams, which follows from the fan laser.angle_min .. laser.angle_max) and the
/// world, the seed, the frames and the sensor mounts. All read-only.
struct Options {
  std::string world = "perch_office";
  int trial = 1;
  std::string world_frame = Frames{}.world;
  std::string odom_frame = Frames{}.odom;
  std::string base_frame = MountFrames{}.base;
  bool publish_tf = true;
  double ground_truth_rate = 0.0;
  sim::SimulationOptions simulation;
  double laser_angle_max = last_beam_angle(sim::LaserOptions{});
  std::vector<double> laser_mount = mount_list(sim::LaserOptions{}.mount);
  std::vector<double> camera_mount = mount_list(sim::CameraOptions{}.mount);
  std::string camera_link_frame = MountFrames{}.camera_link;

  static const options::Schema<Options>& schema();

  /// The simulator's options: the laser fan and the mounts applied, checked as a whole.
  sim::SimResult<sim::SimulationOptions> simulation_options() const {
    for (const auto& [name, value] :
         {std::pair{"world", &world}, std::pair{"world_frame", &world_frame},
          std::pair{"odom_frame", &odom_frame}, std::pair{"base_frame", &base_frame},
          std::pair{"camera.link_frame", &camera_link_frame}}) {
      if (value->empty()) {
        return vantage::fail(sim::SimError::kOption, "{} must not be empty", name);
      }
    }
    sim::SimulationOptions o = simulation;
    auto laser = mount_of("laser.mount", laser_mount);
    if (!laser) return std::unexpected(laser.error());
    auto camera = mount_of("camera.mount", camera_mount);
    if (!camera) return std::unexpected(camera.error());
    o.laser.mount = *laser;
    o.camera.mount = *camera;
    sim::LaserOptions& l = o.laser;
    if (!(laser_angle_max > l.angle_min)) {
      return vantage::fail(sim::SimError::kOption,
                           "laser.angle_max ({}) must exceed laser.angle_min ({})",
                           laser_angle_max, l.angle_min);
    }
    const double steps = (laser_angle_max - l.angle_min) / l.angle_increment;
    if (std::abs(steps - std::round(steps)) > 1e-3) {
      return vantage::fail(sim::SimError::kOption,
                           "laser.angle_max - laser.angle_min ({} rad) must be a whole number of "
                           "laser.angle_increment ({} rad)",
                           laser_angle_max - l.angle_min, l.angle_increment);
    }
    l.beams = static_cast<int>(std::lround(steps)) + 1;
    if (auto r = o.validate(); !r) return std::unexpected(r.error());
    return o;
  }
};

const options::Schema<Options>& Options::schema() {
  static const options::Schema<Options> schema = [] {
    const double pi = std::numbers::pi;
    options::Schema<Options> s;
    s.add("world", &Options::world,
          "A world shipped in config/worlds (perch_office, aws_small_house, intel_lab, aces) or "
          "the path of a world folder (with a '/')")
        .add("trial", &Options::trial, {1, 1000}, "",
             "Object placement of the world (trial number, 1-based)")
        .add_integer<std::uint64_t>(
            "seed", [](auto& o) -> auto& { return o.simulation.seed; },
            {0, std::numeric_limits<std::int64_t>::max()}, "",
            "Seed of every random stream (noise, start pose): same seed, same messages")
        .add("world_frame", &Options::world_frame,
             "Frame of the world map: parent of the ground truth and the objects")
        .add("odom_frame", &Options::odom_frame, "Odometry frame (parent of base_link)")
        .add("base_frame", &Options::base_frame, "Frame of the robot base")
        .add("publish_tf", &Options::publish_tf, "Broadcast odom -> base_link on /tf")
        .add("ground_truth_rate", &Options::ground_truth_rate, {0.0, 1000.0}, "Hz",
             "Rate of ground_truth/odom (0 = every odometry sample); an evaluation across a "
             "link of limited bandwidth needs less")
        .nest("", &Options::simulation, sim::SimulationOptions::schema())
        .without("laser.beams")
        .add("laser.angle_max", &Options::laser_angle_max, {-pi, pi}, "rad",
             "Angle of the last beam")
        .add("laser.mount", &Options::laser_mount, "m, rad", "Laser on base_link: [x, y, z, yaw]")
        .add("camera.mount", &Options::camera_mount, "m, rad",
             "Camera on base_link: [x, y, z, yaw]")
        .add("camera.link_frame", &Options::camera_link_frame,
             "Camera body frame (x forward), parent of camera.frame_id")
        .check_with([](const Options& o) { return o.simulation_options(); });
    return s;
  }();
  return schema;
}

}  // namespace

class SimWorld : public Node {
 public:
  explicit SimWorld(const NodeOptions& options) : Node("sim_world", options) {
    const auto bound = vantage::bind(*this, "", Options::schema());
    if (!bound) return;
    const Options o = bound->get();
    auto sim_options = o.simulation_options();
    if (!sim_options) {  // the binder has checked them: not expected
      report_configuration_error(sim_options.error().message);
      return;
    }
    frames_.world = o.world_frame;
    frames_.odom = o.odom_frame;
    frames_.mount = {o.base_frame, sim_options->laser.frame_id, o.camera_link_frame,
                     sim_options->camera.frame_id};
    publish_tf_ = o.publish_tf;
    if (o.ground_truth_rate > 0.0) ground_truth_period_ = from_seconds(1.0 / o.ground_truth_rate);
    auto folder = sim::find_world(o.world, shipped_worlds_folder());
    if (!folder) {
      report_configuration_error("world: " + folder.error().message);
      return;
    }
    auto world = sim::World::load(*folder, o.trial);
    if (!world) {
      report_configuration_error(world.error().message);
      return;
    }
    auto simulation = sim::Simulation::create(std::move(*world), *sim_options);
    if (!simulation) {
      report_configuration_error(simulation.error().message);
      return;
    }
    sim_.emplace(std::move(*simulation));
    start_publishing(sim_options->drive.physics_rate);
    const sim::World& w = sim_->world();
    const Pose2 start = sim_->start_pose();
    logger().info("world '{}' ({}), trial {} of {}: {} objects; robot at ({:.2f}, {:.2f}, {:.2f})",
                  w.properties().name, folder->string(), w.placement(), w.placement_count(),
                  w.objects().size(), start.x, start.y, start.yaw);
  }

 private:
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

  bool images_wanted() const {
    return rgb_pub_->subscription_count() + depth_pub_->subscription_count() +
               info_pub_->subscription_count() >
           0;
  }
  bool camera_wanted() const { return images_wanted() || in_view_pub_->subscription_count() > 0; }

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
    // Only the ground truth wanted (no image subscriber): the frames are not shaded.
    const bool images = camera && images_wanted();
    sim::StepOutput out = sim_->advance_to(
        target, {.odometry = true, .laser = true, .camera = camera, .camera_images = images});
    for (const sim::OdometrySample& s : out.odometry) publish_odometry(s);
    for (sim::ScanSample& s : out.scans) {
      s.scan.stamp = stamp(s.scan.stamp);
      scan_pub_->publish(convert::to_message(s.scan, sim_->laser().options().frame_id,
                                             sim_->laser().options().scan_time));
    }
    for (const sim::CameraFrame& f : out.frames) publish_frame(f, images);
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
    if (!last_truth_ || t - *last_truth_ >= ground_truth_period_) {
      truth_pub_->publish(ground_truth_message(s, t, frames_.world, frames_.mount.base));
      last_truth_ = t;
    }
    if (publish_tf_) {
      tf_->send(frames_.odom, frames_.mount.base, t, s.pose.to_isometry3());
    }
  }

  void publish_frame(const sim::CameraFrame& f, bool images) {
    const Time t = stamp(f.stamp);
    const std::string& frame = sim_->camera().options().frame_id;
    if (!images) {  // nobody takes the images: the ground truth alone
      in_view_pub_->publish(objects_in_view_message(sim_->world(), f.image.objects, t, frame));
      return;
    }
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
  Duration ground_truth_period_{0};
  std::optional<Time> last_truth_;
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
