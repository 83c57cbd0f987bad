#pragma once
// In-process graphs of real components for the planner component tests: components are loaded
// from the build's plugin libraries by class name (as a container loads them), all on simulated
// time, driven by one SimulationExecutor; a probe node of the test publishes inputs and records
// outputs. Worlds for the simulator are written into a temporary folder.

#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/base/pose2.hpp>
#include <vantage/component_loader.hpp>
#include <vantage/context.hpp>
#include <vantage/executor.hpp>
#include <vantage/grid/map_io.hpp>
#include <vantage/grid/occupancy_grid.hpp>
#include <vantage/node.hpp>

namespace vantage::planner::testing {

inline ParameterOverride param(std::string name, ParameterValue value) {
  return {std::move(name), std::move(value), "test"};
}

inline NodeOptions sim_node_options(const std::shared_ptr<Context>& context,
                                    std::vector<ParameterOverride> parameters = {}) {
  NodeOptions o;
  o.context = context;
  o.start_parameter_services = false;
  parameters.push_back({"use_sim_time", ParameterValue(true), "test"});
  o.parameter_overrides = std::move(parameters);
  return o;
}

/// Everything in this process: no DDS.
inline ContextOptions in_process() {
  ContextOptions o;
  o.enable_dds = false;
  return o;
}

class ComponentGraph {
 public:
  ComponentGraph()
      : context_(Context::create(in_process())),
        loader_(std::vector<std::filesystem::path>{VANTAGE_BINARY_DIR "/lib"}),
        executor_(SimulationOptions{.clock_publish_period = Duration(0)}, context_) {}

  ~ComponentGraph() {
    for (auto& node : nodes_) executor_.remove_node(*node);
    nodes_.clear();
  }

  const std::shared_ptr<Context>& context() const { return context_; }
  SimulationExecutor& executor() { return executor_; }

  /// Loads a component on simulated time; fails the test (and returns nullptr) when the class
  /// is unknown or the component reports configuration errors.
  Node* load(const std::string& class_name, std::vector<ParameterOverride> parameters = {}) {
    auto node = construct(class_name, std::move(parameters));
    if (!node) return nullptr;
    const auto errors = node->configuration_errors();
    EXPECT_TRUE(errors.empty()) << class_name << ": " << (errors.empty() ? "" : errors.front());
    if (!errors.empty()) return nullptr;
    for (const ParameterOverride& p : node->parameters().unused_overrides()) {
      ADD_FAILURE() << class_name << ": unknown parameter " << p.name;
    }
    return add(std::move(node));
  }

  /// Constructs a component without adding it (to look at its configuration errors).
  std::unique_ptr<Node> construct(const std::string& class_name,
                                  std::vector<ParameterOverride> parameters) {
    auto factory = loader_.factory(class_name);
    EXPECT_TRUE(factory.has_value()) << (factory ? "" : factory.error().message);
    if (!factory) return nullptr;
    return (*factory)(sim_node_options(context_, std::move(parameters)));
  }

  /// A plain node of the test (probe), on simulated time.
  Node& probe(const std::string& name = "probe") {
    return *add(std::make_unique<Node>(name, sim_node_options(context_)));
  }

  Node* add(std::unique_ptr<Node> node) {
    executor_.add_node(*node);
    nodes_.push_back(std::move(node));
    return nodes_.back().get();
  }

  Time now() const { return executor_.now(); }

  /// Advances simulated time in steps of `step` seconds until `done()` or `limit` seconds;
  /// true when done() became true.
  bool run_until(const std::function<bool()>& done, double limit, double step = 0.1) {
    while (!done()) {
      const Time next = executor_.now() + from_seconds(step);
      if (next > Time::from_seconds(limit)) return false;
      executor_.run_until(next);
    }
    return true;
  }
  void run_for(double seconds) { executor_.run_until(executor_.now() + from_seconds(seconds)); }

 private:
  std::shared_ptr<Context> context_;
  ComponentLoader loader_;
  SimulationExecutor executor_;
  std::vector<std::unique_ptr<Node>> nodes_;
};

/// Messages of one topic as a probe received them, with the simulated time of arrival.
template <typename T>
struct Inbox {
  struct Entry {
    Time received;
    std::shared_ptr<const T> message;
  };
  std::vector<Entry> messages;
  std::shared_ptr<Subscription<T>> subscription;
};

/// Records every message of `topic` (reliable, keep all; `latched`: transient local, so that a
/// latched topic delivers what it holds).
template <typename T>
std::unique_ptr<Inbox<T>> listen(ComponentGraph& graph, Node& probe, const std::string& topic,
                                 bool latched = false) {
  auto inbox = std::make_unique<Inbox<T>>();
  QoS qos = QoS{}.reliable().keep_all();
  if (latched) qos.transient_local();
  inbox->subscription = probe.create_subscription<T>(
      topic, qos, [box = inbox.get(), &graph](std::shared_ptr<const T> m) {
        box->messages.push_back({graph.now(), std::move(m)});
      });
  return inbox;
}

/// vantage::hw::SimWorld parameters for `world_folder` with drift-free odometry: with map ->
/// odom the start pose (odometry starts at zero there) the map frame is the world's.
inline std::vector<ParameterOverride> quiet_sim_parameters(
    const std::string& world_folder, std::vector<ParameterOverride> more = {}) {
  std::vector<ParameterOverride> p = {
      param("world", world_folder),
      param("odometry.linear_noise", 0.0),
      param("odometry.angular_noise", 0.0),
      param("odometry.angular_per_linear_noise", 0.0),
  };
  for (auto& m : more) p.push_back(std::move(m));
  return p;
}

/// A temporary world folder for vantage::hw::SimWorld: map.pgm + map.yaml from `map`,
/// world.yaml with the start pose, and objects.yaml with `objects_yaml` (YAML list items).
class TempWorld {
 public:
  TempWorld(const std::string& name, const grid::OccupancyGrid& map, const Pose2& start,
            const std::string& objects_yaml = "") {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    folder_ = std::filesystem::temp_directory_path() /
              (std::string("vantage_planner_components_") + info->test_suite_name() + "_" +
               info->name() + "_" + name);
    std::filesystem::remove_all(folder_);
    std::filesystem::create_directories(folder_);
    auto saved = grid::save_map(map, folder_ / "map");
    EXPECT_TRUE(saved.has_value()) << (saved ? "" : saved.error().message);
    std::ofstream world(folder_ / "world.yaml");
    world << "name: " << name << "\nstart: [" << start.x << ", " << start.y << ", " << start.yaw
          << "]\n";
    if (!objects_yaml.empty()) {
      std::ofstream objects(folder_ / "objects.yaml");
      objects << "objects:\n" << objects_yaml;
    }
  }
  ~TempWorld() {
    std::error_code ec;
    std::filesystem::remove_all(folder_, ec);
  }
  std::string path() const { return folder_.string() + "/"; }

 private:
  std::filesystem::path folder_;
};

inline grid::OccupancyGrid blank_map(int width, int height, std::int8_t fill,
                                     double resolution = 0.05) {
  grid::GridGeometry g;
  g.resolution = resolution;
  g.width = width;
  g.height = height;
  return grid::OccupancyGrid(g, fill);
}

inline void fill_rect(grid::OccupancyGrid& map, int x0, int y0, int x1, int y1, std::int8_t value) {
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) map.at({x, y}) = value;
  }
}

/// Two rooms side by side, 0.05 m cells: the west room x in [0.25, 4.75] m, the east room
/// x in [5.25, 9.75] m, y in [0.25, 5.75] m, joined by a 1 m door (y in [2.5, 3.5] m) in the
/// wall at x = 5 m.
inline grid::OccupancyGrid two_rooms() {
  auto map = blank_map(200, 120, grid::kOccupied);
  fill_rect(map, 5, 5, 94, 114, grid::kFree);
  fill_rect(map, 105, 5, 194, 114, grid::kFree);
  fill_rect(map, 95, 50, 104, 69, grid::kFree);
  return map;
}

/// An office, 16 x 8 m at 0.05 m: a corridor along the middle (y in [3.5, 4.5] m) with four
/// rooms of 3.5 x 3 m on each side, each behind a 1 m door in the middle of its corridor wall.
inline grid::OccupancyGrid office_rooms() {
  auto map = blank_map(320, 160, grid::kOccupied);
  fill_rect(map, 5, 70, 314, 89, grid::kFree);  // the corridor
  for (int room = 0; room < 4; ++room) {
    const int x0 = 5 + room * 80, x1 = x0 + 69, door = x0 + 25;
    fill_rect(map, x0, 5, x1, 64, grid::kFree);            // south room
    fill_rect(map, door, 65, door + 19, 69, grid::kFree);  // its door
    fill_rect(map, x0, 95, x1, 154, grid::kFree);          // north room
    fill_rect(map, door, 90, door + 19, 94, grid::kFree);  // its door
  }
  return map;
}

}  // namespace vantage::planner::testing
