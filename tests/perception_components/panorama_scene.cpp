#include "panorama_scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include <vantage/component_loader.hpp>
#include <vantage/mapping/convert/panorama.hpp>
#include <vantage/hw/sim_world_messages.hpp>
#include <vantage/sim/camera.hpp>

namespace vantage::perception::testing {
namespace {

constexpr double kPi = std::numbers::pi;

ComponentLoader& loader() {
  static ComponentLoader l({std::filesystem::path(VANTAGE_BINARY_DIR) / "lib"});
  return l;
}

std::unique_ptr<Node> construct(const std::string& class_name,
                                const std::shared_ptr<Context>& context,
                                const Parameters& parameters) {
  auto factory = loader().factory(class_name);
  EXPECT_TRUE(factory) << (factory ? "" : factory.error().message);
  if (!factory) return nullptr;
  return (*factory)(node_options(context, parameters));
}

}  // namespace

std::shared_ptr<Context> make_context() {
  ContextOptions o;
  o.enable_dds = false;
  return Context::create(o);
}

NodeOptions node_options(const std::shared_ptr<Context>& context, const Parameters& parameters) {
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
                                     const Parameters& parameters) {
  std::unique_ptr<Node> node = construct(class_name, context, parameters);
  if (!node) return nullptr;
  for (const std::string& e : node->configuration_errors()) ADD_FAILURE() << e;
  for (const ParameterOverride& p : node->parameters().unused_overrides()) {
    ADD_FAILURE() << "unknown parameter " << p.name;
  }
  if (!node->configuration_errors().empty()) return nullptr;
  return node;
}

std::vector<std::string> configuration_errors(const std::string& class_name,
                                              const std::shared_ptr<Context>& context,
                                              const Parameters& parameters) {
  std::unique_ptr<Node> node = construct(class_name, context, parameters);
  return node ? node->configuration_errors() : std::vector<std::string>{"not constructed"};
}

std::filesystem::path fresh_folder(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("vantage_perception_components_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

sim::SimObject box_object(std::string name, std::string object_class, Eigen::Vector2d centre,
                          Eigen::Vector2d facing, double size_x, double size_y, double height,
                          sim::Rgb colour) {
  sim::SimObject o;
  o.name = std::move(name);
  o.object_class = std::move(object_class);
  const Eigen::Vector2d towards = facing - centre;
  o.pose = {centre.x(), centre.y(), std::atan2(towards.y(), towards.x())};
  o.shape = sim::Shape::kBox;
  o.size_x = size_x;
  o.size_y = size_y;
  o.height = height;
  o.colour = colour;
  return o;
}

sim::World room(double size_x, double size_y, std::vector<sim::SimObject> objects) {
  grid::GridGeometry g;
  g.origin = {0.0, 0.0};
  g.resolution = 0.05;
  g.width = static_cast<int>(std::lround(size_x / g.resolution));
  g.height = static_cast<int>(std::lround(size_y / g.resolution));
  grid::OccupancyGrid map(g, grid::kFree);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      if (x == 0 || y == 0 || x == g.width - 1 || y == g.height - 1) {
        map.cells[g.linear({x, y})] = grid::kOccupied;
      }
    }
  }
  sim::WorldProperties p;
  p.name = "perception_room";
  auto world = sim::World::create(std::move(map), p, std::move(objects));
  EXPECT_TRUE(world) << (world ? "" : world.error().message);
  return std::move(*world);
}

RenderedPanorama render_panorama(const sim::World& world, const Pose2& base, Time start,
                                 std::uint64_t capture_id, int columns) {
  RenderedPanorama out;
  auto camera = sim::Camera::create(sim::CameraOptions{});
  EXPECT_TRUE(camera) << (camera ? "" : camera.error().message);
  mapping::PanoramaOptions options;
  options.columns = columns;
  options.min_frame_spacing = 0.0;
  Eigen::Isometry3d centre = base.to_isometry3();
  centre.translation().z() = camera->options().mount.z;
  auto builder = mapping::PanoramaBuilder::create(camera->intrinsics(), centre, options);
  EXPECT_TRUE(builder) << (builder ? "" : builder.error().message);

  const double step = 5.0 * kPi / 180.0;
  const int frames = static_cast<int>(std::ceil((2.0 * kPi + camera->options().hfov) / step)) + 1;
  sim::RgbdImage image;
  for (int k = 0; k < frames; ++k) {
    const Pose2 pose{base.x, base.y, normalize_angle(base.yaw + k * step)};
    const Time stamp = start + from_seconds(0.1 * k);
    camera->render(world, pose, capture_id * 1000 + static_cast<std::uint64_t>(k), image);
    mapping::RgbdFrame frame;
    frame.stamp = stamp;
    frame.camera_pose = camera->optical_pose(pose);
    frame.rgb = image.rgb;
    frame.depth = image.depth;
    auto added = builder->add_frame(frame);
    EXPECT_TRUE(added) << (added ? "" : added.error().message);
    out.ground_truth.push_back(
        hw::objects_in_view_message(world, image.objects, stamp, camera->options().frame_id));
  }
  auto panorama = builder->finish();
  EXPECT_TRUE(panorama) << (panorama ? "" : panorama.error().message);
  out.panorama = std::move(*panorama);
  auto message = convert::to_message(out.panorama, capture_id);
  EXPECT_TRUE(message) << (message ? "" : message.error().message);
  out.message = std::move(*message);
  return out;
}

std::pair<double, double> object_columns(const sim::SimObject& object,
                                         const Eigen::Isometry3d& map_from_panorama,
                                         const mapping::CylindricalProjection& projection) {
  const Eigen::Isometry3d panorama_from_map = map_from_panorama.inverse();
  const auto column = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector3d q = panorama_from_map * Eigen::Vector3d(p.x(), p.y(), 0.0);
    return (kPi - std::atan2(q.y(), q.x())) / projection.step();
  };
  const Eigen::Vector2d centre(object.pose.x, object.pose.y);
  const double middle = column(centre);
  const Eigen::Rotation2Dd r(object.pose.yaw);
  double first = std::numeric_limits<double>::infinity();
  double last = -first;
  for (const double sx : {-0.5, 0.5}) {
    for (const double sy : {-0.5, 0.5}) {
      double c = column(centre + r * Eigen::Vector2d(sx * object.size_x, sy * object.size_y));
      // Unwrap around the centre's column (an object spans far less than half the circle).
      if (c - middle > 0.5 * projection.columns) c -= projection.columns;
      if (middle - c > 0.5 * projection.columns) c += projection.columns;
      first = std::min(first, c);
      last = std::max(last, c);
    }
  }
  return {first, last};
}

}  // namespace vantage::perception::testing
