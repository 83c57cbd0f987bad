#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <string>

#include <gtest/gtest.h>
#include <octomap/ColorOcTree.h>

#include <vantage/mapping/color_octree.hpp>
#include <vantage/mapping/point_cloud.hpp>

#include "synthetic_room.hpp"

namespace vantage::mapping {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
const testing::BoxRoom kRoom{};
const Eigen::Vector3d kCentre{0.2, 0.1, 1.0};

const Panorama& room_panorama() {
  static const Panorama panorama = [] {
    const PinholeCamera camera = PinholeCamera::from_fov(320, 240, 58 * kDeg, 45 * kDeg);
    PanoramaOptions o;
    o.columns = 1440;
    Eigen::Isometry3d centre = Eigen::Isometry3d::Identity();
    centre.translation() = kCentre;
    auto builder = PanoramaBuilder::create(camera, centre, o);
    EXPECT_TRUE(builder.has_value());
    for (const RgbdFrame& f : testing::spin(kRoom, camera, {0.2, 0.1}, 0.1, 1.0, 24)) {
      EXPECT_TRUE(builder->add_frame(f).has_value());
    }
    return *builder->finish();
  }();
  return panorama;
}

const ColorOctreeMap& room_octree() {
  static const ColorOctreeMap map = [] {
    auto m = ColorOctreeMap::create({});
    EXPECT_TRUE(m.has_value());
    const OctreeInsertStats s = m->insert(room_panorama());
    EXPECT_GT(s.points, 10000u);
    EXPECT_GT(s.coloured_voxels, 1000u);
    return std::move(*m);
  }();
  return map;
}

std::filesystem::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir = std::filesystem::path(VANTAGE_BINARY_DIR) / "test_scratch" /
                                    (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(ColorOctreeTest, OptionsAreValidated) {
  const auto invalid = [](auto change) {
    ColorOctreeOptions o;
    change(o);
    auto m = ColorOctreeMap::create(o);
    return !m.has_value() && m.error().code == Map3dError::kInvalidOptions;
  };
  EXPECT_TRUE(invalid([](ColorOctreeOptions& o) { o.resolution = 0.0; }));
  EXPECT_TRUE(invalid([](ColorOctreeOptions& o) { o.probability_hit = 0.4; }));
  EXPECT_TRUE(invalid([](ColorOctreeOptions& o) { o.clamping_max = 0.3; }));
  EXPECT_TRUE(invalid([](ColorOctreeOptions& o) { o.pixel_stride = 0; }));
  EXPECT_TRUE(invalid([](ColorOctreeOptions& o) { o.max_range = -1.0; }));
}

TEST(ColorOctreeTest, OccupiedVoxelsLieOnTheWallsOfTheRoom) {
  const std::vector<OccupiedVoxel> voxels = room_octree().occupied_voxels();
  ASSERT_GT(voxels.size(), 2000u);
  for (const OccupiedVoxel& v : voxels) {
    // The voxel contains a surface point: its centre is within half a diagonal of a face.
    ASSERT_LE(kRoom.distance_to_surface(v.center), v.size * std::sqrt(3.0) / 2 + 1e-6)
        << v.center.transpose() << " size " << v.size;
  }
}

TEST(ColorOctreeTest, WallsAtCameraHeightAreOccupiedAndTheRoomBetweenIsFree) {
  const ColorOctreeMap& map = room_octree();
  for (int k = 0; k < 36; ++k) {
    const double a = k * 10 * kDeg;
    const Eigen::Vector3d dir(std::cos(a), std::sin(a), 0.0);
    const double t = kRoom.exit(kCentre, dir);
    if (t > map.options().max_range) continue;
    // The walls lie on voxel boundaries: the surface voxel is on one side or the other.
    const auto in_front = map.occupancy_at(kCentre + (t - 0.01) * dir);
    const auto behind = map.occupancy_at(kCentre + (t + 0.01) * dir);
    ASSERT_TRUE(in_front.has_value()) << "azimuth " << k * 10;
    EXPECT_GT(std::max(*in_front, behind.value_or(0.0)), 0.5) << "azimuth " << k * 10;
    const auto inside = map.occupancy_at(kCentre + 0.6 * t * dir);
    ASSERT_TRUE(inside.has_value());
    EXPECT_LT(*inside, 0.5) << "azimuth " << k * 10;
  }
}

TEST(ColorOctreeTest, VoxelsTakeTheColourOfTheirWall) {
  int checked = 0;
  for (const OccupiedVoxel& v : room_octree().occupied_voxels()) {
    // Voxels well inside one face: the second-nearest face is far away.
    const int face = kRoom.nearest_face(v.center);
    bool single = true;
    for (int axis = 0; axis < 3; ++axis) {
      if (axis == face / 2) continue;
      single &= std::abs(v.center[axis] - kRoom.min[axis]) > 2 * v.size &&
                std::abs(v.center[axis] - kRoom.max[axis]) > 2 * v.size;
    }
    if (!single) continue;
    ++checked;
    const cv::Vec3b expected = kRoom.colours[static_cast<std::size_t>(face)];
    EXPECT_EQ(v.r, expected[0]);
    EXPECT_EQ(v.g, expected[1]);
    EXPECT_EQ(v.b, expected[2]);
  }
  EXPECT_GT(checked, 1000);
}

TEST(ColorOctreeTest, SavedOtFileReadsBackWithColours) {
  const ColorOctreeMap& map = room_octree();
  const std::filesystem::path path = scratch_dir() / "room.ot";
  ASSERT_TRUE(map.save(path).has_value());
  std::unique_ptr<octomap::AbstractOcTree> read(octomap::AbstractOcTree::read(path.string()));
  ASSERT_NE(read, nullptr);
  auto* tree = dynamic_cast<octomap::ColorOcTree*>(read.get());
  ASSERT_NE(tree, nullptr);
  EXPECT_EQ(tree->getNumLeafNodes(), map.leaf_count());
  EXPECT_DOUBLE_EQ(tree->getResolution(), 0.05);
  for (const OccupiedVoxel& v : map.occupied_voxels()) {
    const octomap::ColorOcTreeNode* n = tree->search(v.center.x(), v.center.y(), v.center.z());
    ASSERT_NE(n, nullptr);
    EXPECT_EQ(n->getColor(), octomap::ColorOcTreeNode::Color(v.r, v.g, v.b));
  }
  EXPECT_FALSE(map.save(scratch_dir() / "missing_dir" / "x.ot").has_value());
}

TEST(PointCloudTest, PanoramaCloudIsInTheMapFrameOnTheRoomSurfaces) {
  auto cloud = panorama_cloud(room_panorama(), {});
  ASSERT_TRUE(cloud.has_value());
  const Panorama& p = room_panorama();
  EXPECT_EQ(cloud->size(), static_cast<std::size_t>(cv::countNonZero(p.depth)));
  for (const ColoredPoint& pt : *cloud) {
    ASSERT_LT(kRoom.distance_to_surface(pt.position.cast<double>()), 0.02);
  }

  PointCloudOptions near;
  near.max_range = 2.0;
  auto close = panorama_cloud(p, near);
  ASSERT_TRUE(close.has_value());
  EXPECT_LT(close->size(), cloud->size());
  for (const ColoredPoint& pt : *close) {
    EXPECT_LE((pt.position.cast<double>() - kCentre).norm(), 2.0 + 1e-5);
  }

  PointCloudOptions voxels;
  voxels.voxel_size = 0.1;
  auto coarse = panorama_cloud(p, voxels);
  ASSERT_TRUE(coarse.has_value());
  EXPECT_LT(coarse->size(), cloud->size() / 10);
  for (const ColoredPoint& pt : *coarse) {
    ASSERT_LT(kRoom.distance_to_surface(pt.position.cast<double>()), 0.1);
  }
}

TEST(PointCloudTest, PackedLayoutIsPointCloud2XyzRgb) {
  const std::vector<ColoredPoint> points{{Eigen::Vector3f(1.5f, -2.0f, 0.25f), 10, 20, 30},
                                         {Eigen::Vector3f(0.0f, 3.0f, -1.0f), 255, 0, 128}};
  const PackedPointCloud packed = pack_point_cloud(points);
  ASSERT_EQ(packed.fields.size(), 4u);
  EXPECT_EQ(packed.fields[3].name, "rgb");
  EXPECT_EQ(packed.fields[3].offset, 12u);
  EXPECT_EQ(packed.width, 2u);
  ASSERT_EQ(packed.data.size(), 32u);
  float xyz[3];
  std::uint32_t rgb = 0;
  std::memcpy(xyz, packed.data.data() + 16, sizeof(xyz));
  std::memcpy(&rgb, packed.data.data() + 28, sizeof(rgb));
  EXPECT_EQ(xyz[1], 3.0f);
  EXPECT_EQ(xyz[2], -1.0f);
  EXPECT_EQ(rgb, 0xFF0080u);
}

TEST(PointCloudTest, PcdFileDescribesTheCloud) {
  auto cloud = panorama_cloud(room_panorama(), {4, 0.0, 0.0});
  ASSERT_TRUE(cloud.has_value());
  const std::filesystem::path path = scratch_dir() / "room.pcd";
  ASSERT_TRUE(save_pcd(*cloud, path).has_value());
  std::ifstream in(path, std::ios::binary);
  std::string line, header;
  while (std::getline(in, line) && line.rfind("DATA", 0) != 0) header += line + "\n";
  EXPECT_EQ(line, "DATA binary");
  EXPECT_NE(header.find("FIELDS x y z rgb"), std::string::npos) << header;
  EXPECT_NE(header.find("POINTS " + std::to_string(cloud->size())), std::string::npos) << header;
  EXPECT_FALSE(save_pcd(*cloud, scratch_dir() / "missing_dir" / "x.pcd").has_value());
}

}  // namespace
}  // namespace vantage::mapping
