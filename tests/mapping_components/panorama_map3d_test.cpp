// PanoramaMap3D: a panorama of a simulated room becomes a point cloud on the room's surfaces, an
// OctoMap file and a memory report.

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <sstream>

#include <gtest/gtest.h>
#include <octomap/AbstractOcTree.h>
#include <octomap/ColorOcTree.h>

#include <vantage/executor.hpp>
#include <vantage/mapping/convert/panorama.hpp>
#include <vantage/mapping/panorama.hpp>
#include <vantage/mapping/panorama_io.hpp>
#include <vantage/sim/camera.hpp>

#include "component_test_support.hpp"
#include "sim_robot.hpp"
#include <sensor_msgs/msg/point_cloud2.hpp>
#include <vantage_msgs/msg/panorama.hpp>

namespace vantage::mapping {
namespace {

constexpr double kRoomX = 4.0, kRoomY = 3.6, kWall = 0.05, kCeiling = 2.5;

// Distance of a point to the nearest surface of the room (inner wall faces, floor, ceiling).
double surface_distance(const Eigen::Vector3d& p) {
  return std::min({std::abs(p.x() - kWall), std::abs(p.x() - (kRoomX - kWall)),
                   std::abs(p.y() - kWall), std::abs(p.y() - (kRoomY - kWall)), std::abs(p.z()),
                   std::abs(p.z() - kCeiling)});
}

// A panorama of the room stitched from simulated camera frames, turning in place at (2, 1.8).
Panorama room_panorama() {
  const sim::World world = testing::room_world(kRoomX, kRoomY, Pose2{2.0, 1.8, 0.0});
  auto camera = sim::Camera::create(sim::CameraOptions{});
  EXPECT_TRUE(camera);
  const Eigen::Isometry3d centre =
      Eigen::Translation3d(2.0, 1.8, camera->options().mount.z) * Eigen::Isometry3d::Identity();
  PanoramaOptions options;
  options.columns = 1440;
  auto builder = PanoramaBuilder::create(camera->intrinsics(), centre, options);
  EXPECT_TRUE(builder);
  sim::RgbdImage image;
  for (int k = 0; k <= 84; ++k) {  // 5 degree steps over 420 degrees
    const Pose2 base{2.0, 1.8, k * 5.0 * std::numbers::pi / 180.0};
    camera->render(world, base, static_cast<std::uint64_t>(k), image);
    RgbdFrame frame{Time::from_seconds(0.2 * k), camera->optical_pose(base), image.rgb.clone(),
                    image.depth.clone()};
    EXPECT_TRUE(builder->add_frame(frame));
  }
  auto panorama = builder->finish();
  EXPECT_TRUE(panorama);
  return std::move(*panorama);
}

TEST(PanoramaMap3DTest, PanoramaBecomesCloudOctreeAndMemoryReport) {
  const auto out = testing::fresh_folder("map3d");
  auto context = testing::make_context();
  auto map3d = testing::make_component("vantage::mapping::PanoramaMap3D", context,
                                       {{"output_directory", out.string()},
                                        {"save_clouds", true},
                                        {"pixel_stride", std::int64_t{4}}});
  ASSERT_TRUE(map3d);
  Node probe("probe", testing::sim_node_options(context));
  auto publisher = probe.create_publisher<vantage_msgs::msg::Panorama>(
      "/panorama", QoS{}.reliable().keep_last(4));
  std::shared_ptr<const sensor_msgs::msg::PointCloud2> cloud;
  auto sub = probe.create_subscription<sensor_msgs::msg::PointCloud2>(
      "/panorama/points", QoS{}.keep_last(4),
      [&](std::shared_ptr<const sensor_msgs::msg::PointCloud2> m) { cloud = std::move(m); });
  SimulationExecutor executor({.clock_publish_period = Duration(0)}, context);
  executor.add_node(*map3d);
  executor.add_node(probe);

  const Panorama panorama = room_panorama();
  auto msg = convert::to_message(panorama, 3);
  ASSERT_TRUE(msg);
  publisher->publish(std::move(*msg));
  executor.run_until(Time::from_seconds(0.1));

  // The cloud: x y z rgb float32, in map, every point on a surface of the room.
  ASSERT_TRUE(cloud);
  EXPECT_EQ(cloud->header().frame_id(), "map");
  ASSERT_EQ(cloud->fields().size(), 4u);
  EXPECT_EQ(cloud->fields()[3].name(), "rgb");
  EXPECT_EQ(cloud->point_step(), 16u);
  ASSERT_GT(cloud->width(), 20000u);
  ASSERT_EQ(cloud->data().size(), static_cast<std::size_t>(cloud->width()) * 16u);
  std::size_t far = 0;
  for (std::uint32_t i = 0; i < cloud->width(); ++i) {
    float xyz[3];
    std::memcpy(xyz, cloud->data().data() + 16u * i, sizeof xyz);
    if (surface_distance(Eigen::Vector3d(xyz[0], xyz[1], xyz[2])) > 0.05) ++far;
  }
  EXPECT_LT(static_cast<double>(far) / cloud->width(), 0.01);

  // map.ot: a ColorOcTree with occupied voxels on the walls and free space around the centre.
  const auto ot = out / "map.ot";
  ASSERT_TRUE(std::filesystem::exists(ot));
  {
    std::unique_ptr<octomap::AbstractOcTree> tree(octomap::AbstractOcTree::read(ot.string()));
    ASSERT_TRUE(tree);
    auto* color = dynamic_cast<octomap::ColorOcTree*>(tree.get());
    ASSERT_NE(color, nullptr);
    const octomap::ColorOcTreeNode* wall = color->search(kRoomX - kWall + 0.01, 1.8, 1.0);
    ASSERT_NE(wall, nullptr);
    EXPECT_TRUE(color->isNodeOccupied(wall));
    const octomap::ColorOcTreeNode* air =
        color->search(3.0, 1.8, 0.5);  // seen level from the centre
    ASSERT_NE(air, nullptr);
    EXPECT_FALSE(color->isNodeOccupied(air));
  }
  EXPECT_TRUE(std::filesystem::exists(out / "panorama_0003.pcd"));

  // memory.json is made once, at shutdown (it compares every panorama kept).
  EXPECT_FALSE(std::filesystem::exists(out / "memory.json"));

  // A second panorama: the report covers both, its PNG bytes those of the two panoramas' files.
  auto second = convert::to_message(panorama, 4);
  ASSERT_TRUE(second);
  publisher->publish(std::move(*second));
  executor.run_until(Time::from_seconds(0.2));
  auto files = save_panorama(panorama, out / "reference");
  ASSERT_TRUE(files) << files.error().message;
  const auto png =
      std::filesystem::file_size(files->rgb) + std::filesystem::file_size(files->depth);

  // At shutdown the map is written again, and the memory report: a dense voxel grid of the same
  // detail is much bigger than the panoramas.
  std::filesystem::remove(ot);
  executor.remove_node(*map3d);
  map3d.reset();
  EXPECT_TRUE(std::filesystem::exists(ot));
  std::ifstream in(out / "memory.json");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("\"panoramas\": 2,"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("\"dense_over_panorama\""), std::string::npos);
  EXPECT_NE(text.str().find(fmt::format("\"panorama_png_bytes\": {},", 2 * png)), std::string::npos)
      << text.str();
}

}  // namespace
}  // namespace vantage::mapping
