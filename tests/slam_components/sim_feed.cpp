#include "sim_feed.hpp"

#include <cmath>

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

SimRobotOptions drifting_robot(double drift, std::uint64_t seed,
                               std::function<sim::VelocityCommand(double)> drive) {
  SimRobotOptions o;
  o.seed = seed;
  o.odometry_drift = drift;
  o.start_at_world_pose = false;
  o.localised = false;
  o.drive = std::move(drive);
  return o;
}

}  // namespace vantage::mapping::testing
