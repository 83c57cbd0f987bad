#include "sim_feed.hpp"

#include <cmath>

#include <vantage/convert/laser_scan.hpp>
#include <vantage/qos.hpp>

namespace vantage::mapping::testing {

std::shared_ptr<Context> make_context() {
  ContextOptions o;
  o.enable_dds = false;
  return Context::create(o);
}

NodeOptions sim_node_options(const std::shared_ptr<Context>& context,
                             const Parameters& parameters) {
  NodeOptions o;
  o.context = context;
  o.start_parameter_services = false;
  o.parameter_overrides.push_back({"use_sim_time", true, "test"});
  for (const auto& [name, value] : parameters) {
    o.parameter_overrides.push_back({name, value, "test"});
  }
  return o;
}

std::unique_ptr<Node> make_component(const std::string& class_name,
                                     const std::shared_ptr<Context>& context,
                                     const Parameters& parameters,
                                     std::vector<std::string>* errors) {
  static ComponentLoader loader({std::filesystem::path(VANTAGE_BINARY_DIR) / "lib"});
  auto factory = loader.factory(class_name);
  EXPECT_TRUE(factory) << (factory ? "" : factory.error().message);
  if (!factory) return nullptr;
  std::unique_ptr<Node> node = (*factory)(sim_node_options(context, parameters));
  for (const ParameterOverride& p : node->parameters().unused_overrides()) {
    ADD_FAILURE() << "unknown parameter " << p.name;
  }
  if (errors != nullptr) {
    *errors = node->configuration_errors();
  } else {
    for (const std::string& e : node->configuration_errors()) ADD_FAILURE() << e;
  }
  return node;
}

std::filesystem::path fresh_folder(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("vantage_slam_components_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

sim::World pillar_room(const Pose2& start) {
  grid::GridGeometry g;
  g.origin = {0.0, 0.0};
  g.resolution = 0.05;
  g.width = 160;
  g.height = 120;
  grid::OccupancyGrid map(g, grid::kFree);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const bool border = x == 0 || y == 0 || x == g.width - 1 || y == g.height - 1;
      const bool pillar = x >= 60 && x < 100 && y >= 50 && y < 70;
      if (border || pillar) map.at({x, y}) = grid::kOccupied;
    }
  }
  sim::WorldProperties p;
  p.name = "pillar_room";
  auto world = sim::World::create(std::move(map), p, {}, start);
  EXPECT_TRUE(world) << (world ? "" : world.error().message);
  return std::move(*world);
}

std::function<sim::VelocityCommand(double)> loop_drive(double loop_s) {
  return [loop_s](double t) {
    if (t >= loop_s) return sim::VelocityCommand{};
    return sim::VelocityCommand{0.3, 0.3 / 1.8};
  };
}

sim::SimulationOptions drifting_simulation(double drift, std::uint64_t seed) {
  sim::SimulationOptions o;
  o.seed = seed;
  o.odometry.linear_noise *= drift;
  o.odometry.angular_noise *= drift;
  o.odometry.angular_per_linear_noise *= drift;
  return o;
}

SimFeed::SimFeed(const NodeOptions& options, sim::World world, FeedOptions feed)
    : Node("sim_feed", options), feed_(std::move(feed)), tf_(*this), tf_static_(*this) {
  auto sim = sim::Simulation::create(std::move(world), feed_.simulation);
  EXPECT_TRUE(sim) << (sim ? "" : sim.error().message);
  sim_.emplace(std::move(*sim));
  const sim::LaserOptions& laser = sim_->options().laser;
  Eigen::Isometry3d base_laser = laser.mount.planar().to_isometry3();
  base_laser.translation().z() = laser.mount.z;
  tf_static_.send(feed_.base_frame, laser.frame_id, Time{}, base_laser);
  scan_publisher_ = create_publisher<sensor_msgs::msg::LaserScan>("scan", QoS::sensor_data());
  timer_ = create_timer(feed_.step, [this] { step(); });
}

void SimFeed::step() {
  const Time t = now();
  if (t < sim_->now()) return;
  sim::StepOutput out = sim_->advance_to(t, {.odometry = true, .laser = true, .camera = false});
  for (const sim::OdometrySample& o : out.odometry) {
    tf_.send(feed_.odom_frame, feed_.base_frame, o.stamp, o.pose.to_isometry3());
  }
  const double scan_time = 1.0 / sim_->options().laser.rate;
  for (const sim::ScanSample& s : out.scans) {
    scan_publisher_->publish(
        convert::to_message(s.scan, sim_->options().laser.frame_id, scan_time));
    ++scans_;
  }
  sim_->command(feed_.drive(t.seconds()));
}

}  // namespace vantage::mapping::testing
