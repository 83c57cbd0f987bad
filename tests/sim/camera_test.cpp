#include <cmath>
#include <numbers>
#include <set>

#include <gtest/gtest.h>

#include <vantage/sim/camera.hpp>
#include <vantage/sim/render_files.hpp>

#include "test_worlds.hpp"

namespace vantage::sim {
namespace {

constexpr double kPi = std::numbers::pi;

CameraOptions exact_options() {
  CameraOptions o;
  o.depth_noise_coefficient = 0.0;
  o.disparity_subpixels = 0;
  o.rgb_noise_stddev = 0.0;
  return o;
}

Camera make_camera(CameraOptions o) {
  auto camera = Camera::create(std::move(o));
  EXPECT_TRUE(camera) << (camera ? "" : camera.error().message);
  return std::move(*camera);
}

// The robot at (1, 3) facing +x: the optical centre is at x = 1.1 (mount 0.1 m ahead), 0.45 m
// up, looking at the wall face x = 3.95 of a 4 x 6 m room, 2.85 m away.
constexpr Pose2 kFacingWall{1.0, 3.0, 0.0};
constexpr double kCameraX = 1.1, kCameraZ = 0.45, kWallX = 3.95;

TEST(CameraTest, IntrinsicsMatchTheXtionFieldOfView) {
  const Camera camera = make_camera(CameraOptions{});
  const PinholeCamera& k = camera.intrinsics();
  EXPECT_EQ(k.width, 640);
  EXPECT_EQ(k.height, 480);
  EXPECT_NEAR(k.fx, 320.0 / std::tan(29.0 * kPi / 180.0), 1e-9);
  EXPECT_NEAR(k.fy, 240.0 / std::tan(22.5 * kPi / 180.0), 1e-9);
  EXPECT_NEAR(k.cx, 319.5, 1e-12);
  // The optical frame: z forward along the robot's heading, y down.
  const Eigen::Isometry3d t = camera.optical_pose({1.0, 2.0, kPi / 2});
  EXPECT_TRUE(t.linear().col(2).isApprox(Eigen::Vector3d(0, 1, 0), 1e-12));
  EXPECT_TRUE(t.linear().col(1).isApprox(Eigen::Vector3d(0, 0, -1), 1e-12));
  EXPECT_TRUE(t.translation().isApprox(Eigen::Vector3d(1.0, 2.1, 0.45), 1e-12));
}

TEST(CameraTest, DepthMatchesAnalyticWallAndFloorDistances) {
  const World world = testing::make_world(testing::room(4, 6));
  const Camera camera = make_camera(exact_options());
  RgbdImage image;
  camera.render(world, kFacingWall, 1, image);
  ASSERT_EQ(image.depth.type(), CV_16UC1);
  ASSERT_EQ(image.rgb.type(), CV_8UC3);
  const PinholeCamera& k = camera.intrinsics();
  const double wall = kWallX - kCameraX;
  // Rows above the wall's foot see the wall (a plane normal to the optical axis: one depth);
  // rows below it see the floor at depth h * fy / (v - cy).
  const double foot = k.cy + k.fy * kCameraZ / wall;
  int checked = 0;
  for (int v = 0; v < k.height; ++v) {
    if (std::abs(v - foot) < 1.0) continue;
    const double expected = v < foot ? wall : kCameraZ * k.fy / (v - k.cy);
    for (int u = 0; u < k.width; u += 7) {
      ASSERT_NEAR(image.depth.at<std::uint16_t>(v, u), 1000.0 * expected, 1.0) << u << ", " << v;
      ++checked;
    }
  }
  EXPECT_GT(checked, 40000);
}

TEST(CameraTest, DepthOutsideTheRangeIsNoReturn) {
  const World world = testing::make_world(testing::room(6, 6));
  CameraOptions o = exact_options();
  RgbdImage image;
  make_camera(o).render(world, kFacingWall, 1, image);  // wall 4.85 m away
  EXPECT_EQ(image.depth.at<std::uint16_t>(100, 320), 0);
  o.depth_max = 5.0;
  make_camera(o).render(world, kFacingWall, 1, image);
  EXPECT_NEAR(image.depth.at<std::uint16_t>(100, 320), 4850, 1);
  o.depth_max = 5.5;
  EXPECT_FALSE(Camera::create(o));
}

TEST(CameraTest, DepthNoiseGrowsWithDistanceSquaredAndIsQuantised) {
  const World world = testing::make_world(testing::room(4, 6));
  const Camera camera = make_camera(CameraOptions{});
  RgbdImage image;
  camera.render(world, kFacingWall, 5, image);
  const double wall = kWallX - kCameraX;
  const double sigma = 1.5e-3 * wall * wall;                               // 12 mm at 2.85 m
  const double step = wall * wall / (camera.intrinsics().fx * 0.075 * 8);  // 23 mm disparity step
  double sum = 0, sum2 = 0;
  int n = 0;
  std::set<int> values;
  for (int v = 0; v < 200; ++v) {
    for (int u = 0; u < 640; ++u) {
      const double e = image.depth.at<std::uint16_t>(v, u) - 1000.0 * wall;
      sum += e;
      sum2 += e * e;
      ++n;
      values.insert(image.depth.at<std::uint16_t>(v, u));
      ASSERT_LT(std::abs(e), 1000.0 * (4.0 * sigma + step)) << u << ", " << v;
    }
  }
  const double stddev = std::sqrt(sum2 / n - (sum / n) * (sum / n));
  EXPECT_NEAR(sum / n, 0.0, 4.0);
  // Noise and quantisation together: between either alone and their root sum of squares.
  EXPECT_GT(stddev, 1000.0 * sigma * 0.8);
  EXPECT_LT(stddev, 1000.0 * std::sqrt(sigma * sigma + step * step / 12.0) * 1.3);
  EXPECT_LE(values.size(), 8u);  // a few disparity levels, not a continuum
}

TEST(CameraTest, ObjectsAppearWithTheirColourWhereTheyProject) {
  SimObject crate = testing::box("crate", "suitcase", {3.0, 3.0, kPi}, 0.4, 0.6, 1.0);
  crate.sides = side::kFront;
  const World world = testing::make_world(testing::room(4, 6), {crate});
  const Camera camera = make_camera(exact_options());
  RgbdImage image;
  camera.render(world, kFacingWall, 1, image);
  ASSERT_EQ(image.objects.size(), 1u);
  const ObjectView& view = image.objects[0];
  const PinholeCamera& k = camera.intrinsics();
  // Its front face, 1.7 m away, spans y = 3 +- 0.3 and z = 0..1.
  const double d = 2.8 - kCameraX;
  const int u0 = static_cast<int>(std::ceil(k.cx - k.fx * 0.3 / d));
  const int u1 = static_cast<int>(std::floor(k.cx + k.fx * 0.3 / d));
  const int v0 = static_cast<int>(std::ceil(k.cy - k.fy * (1.0 - kCameraZ) / d));
  const int v1 = static_cast<int>(std::floor(k.cy + k.fy * kCameraZ / d));
  EXPECT_EQ(view.bbox, cv::Rect(u0, v0, u1 - u0 + 1, v1 - v0 + 1));
  EXPECT_EQ(view.pixel_area, (u1 - u0 + 1) * (v1 - v0 + 1));
  EXPECT_DOUBLE_EQ(view.visible_fraction, 1.0);
  EXPECT_EQ(view.object_class, "suitcase");
  EXPECT_NEAR(view.distance, std::hypot(3.0 - kCameraX, 0.5 - kCameraZ), 1e-9);
  ASSERT_TRUE(view.viewing_angle.has_value());
  EXPECT_NEAR(*view.viewing_angle, 0.0, 1e-9);  // its front faces the camera
  EXPECT_NEAR(image.depth.at<std::uint16_t>(240, 320), 1000.0 * d, 1.0);
  const cv::Vec3b centre = image.rgb.at<cv::Vec3b>(200, 320);
  EXPECT_GT(centre[0], 2 * centre[1]);  // red object (R G B order)
  EXPECT_GT(centre[0], 2 * centre[2]);
}

TEST(GroundTruthTest, OccludedFractionMatchesTheColumnsLeftVisible) {
  // A tall occluder covers the left half of a tall target (the view's upper rows cut both).
  const SimObject occluder = testing::box("panel", "", {2.2, 3.25, 0.0}, 0.2, 0.5, 2.4);
  const SimObject target = testing::box("target", "chair", {3.2, 3.0, 0.0}, 0.2, 0.6, 2.4);
  const World world = testing::make_world(testing::room(4, 6), {occluder, target});
  const Camera camera = make_camera(exact_options());
  RgbdImage image;
  camera.render(world, kFacingWall, 1, image);
  ASSERT_EQ(image.objects.size(), 1u);  // clutter has no ground truth
  // Column u looks along slope s = (cx - u) / fx to the left: the target's face (1.9 m away)
  // is hit for |s| <= 0.15, the occluder's (0.9 m away) for 0 <= s <= 0.5.
  const PinholeCamera& k = camera.intrinsics();
  int target_columns = 0, visible_columns = 0;
  for (int u = 0; u < k.width; ++u) {
    const double s = (k.cx - u) / k.fx;
    if (std::abs(2.0 * s) > 0.3) continue;
    ++target_columns;
    if (!(s >= 0.0 && s * 1.0 <= 0.5)) ++visible_columns;
  }
  const ObjectView& view = image.objects[0];
  EXPECT_NEAR(view.visible_fraction, static_cast<double>(visible_columns) / target_columns, 0.01);
  EXPECT_NEAR(view.bbox.width, visible_columns, 1);
  EXPECT_NEAR(view.full_bbox.width, target_columns, 1);
}

TEST(GroundTruthTest, ViewObjectsGivesRendersGroundTruthWithoutShading) {
  // Occluded, stacked and partly visible objects, seen from several poses with noise on.
  const World world = testing::make_world(
      testing::room(4, 6), {testing::box("panel", "", {2.2, 3.25, 0.0}, 0.2, 0.5, 2.4),
                            testing::box("target", "chair", {3.2, 3.0, 0.0}, 0.2, 0.6, 2.4),
                            testing::box("tv", "tv", {3.0, 2.0, 0.3}, 0.05, 0.6, 0.4),
                            testing::box("shelf", "book", {1.5, 5.0, 0.0}, 0.4, 0.3, 0.3, 0.6)});
  const Camera camera = make_camera(CameraOptions{});
  for (const Pose2 pose : {kFacingWall, Pose2{1.0, 2.0, 0.4}, Pose2{2.0, 3.5, 1.9}}) {
    RgbdImage rendered, viewed;
    camera.render(world, pose, 7, rendered);
    camera.view_objects(world, pose, viewed);
    EXPECT_TRUE(viewed.rgb.empty());
    EXPECT_TRUE(viewed.depth.empty());
    ASSERT_EQ(viewed.objects.size(), rendered.objects.size());
    EXPECT_FALSE(rendered.objects.empty());
    for (std::size_t i = 0; i < rendered.objects.size(); ++i) {
      const ObjectView& a = rendered.objects[i];
      const ObjectView& b = viewed.objects[i];
      EXPECT_EQ(a.object, b.object);
      EXPECT_EQ(a.name, b.name);
      EXPECT_EQ(a.object_class, b.object_class);
      EXPECT_EQ(a.bbox, b.bbox);
      EXPECT_EQ(a.full_bbox, b.full_bbox);
      EXPECT_EQ(a.pixel_area, b.pixel_area);
      EXPECT_EQ(a.visible_fraction, b.visible_fraction);
      EXPECT_EQ(a.distance, b.distance);
      EXPECT_EQ(a.viewing_angle, b.viewing_angle);
      EXPECT_EQ(a.best_side, b.best_side);
    }
  }
}

TEST(GroundTruthTest, ViewingAngleIsMeasuredFromTheRecognisableSide) {
  // A thin panel 1.9 m ahead whose front normal is turned 60 degrees from the camera.
  SimObject panel = testing::box("panel", "tv", {3.0, 3.0, kPi - kPi / 3}, 0.02, 0.8, 0.8);
  panel.sides = side::kFront;
  const World world = testing::make_world(testing::room(4, 6), {panel});
  RgbdImage image;
  make_camera(exact_options()).render(world, kFacingWall, 1, image);
  ASSERT_EQ(image.objects.size(), 1u);
  ASSERT_TRUE(image.objects[0].viewing_angle);
  EXPECT_NEAR(*image.objects[0].viewing_angle, kPi / 3, 0.01);
  EXPECT_EQ(image.objects[0].best_side, side::kFront);

  panel.sides = side::kNone;
  const World blank = testing::make_world(testing::room(4, 6), {panel});
  make_camera(exact_options()).render(blank, kFacingWall, 1, image);
  ASSERT_EQ(image.objects.size(), 1u);
  EXPECT_FALSE(image.objects[0].viewing_angle);
}

TEST(GroundTruthTest, HiddenObjectsAreNotInView) {
  // Behind the camera, and behind a wall in the next room.
  auto map = testing::room(8, 6);
  for (int y = 0; y < map.geometry.height; ++y) map.at({80, y}) = grid::kOccupied;  // x = 4
  const SimObject behind = testing::box("behind", "chair", {0.5, 3.0, 0.0}, 0.3, 0.3, 0.8);
  const SimObject next_room = testing::box("next", "chair", {5.0, 3.0, 0.0}, 0.5, 0.5, 0.8);
  const World world = testing::make_world(map, {behind, next_room});
  RgbdImage image;
  make_camera(exact_options()).render(world, kFacingWall, 1, image);
  EXPECT_TRUE(image.objects.empty());
}

TEST(RenderFilesTest, WritesImagesAPersonCanOpen) {
  const SimObject crate = testing::box("crate", "suitcase", {3.0, 3.0, kPi}, 0.4, 0.6, 1.0);
  const World world = testing::make_world(testing::room(4, 6), {crate});
  const auto dir = testing::temp_folder("render");
  auto files = render_to_folder(world, kFacingWall, CameraOptions{}, dir / "out");
  ASSERT_TRUE(files) << files.error().message;
  const cv::Mat rgb = cv::imread(files->rgb.string(), cv::IMREAD_COLOR);
  const cv::Mat depth = cv::imread(files->depth.string(), cv::IMREAD_UNCHANGED);
  const cv::Mat colour = cv::imread(files->depth_colour.string(), cv::IMREAD_COLOR);
  ASSERT_EQ(rgb.size(), cv::Size(640, 480));
  ASSERT_EQ(depth.type(), CV_16UC1);
  EXPECT_EQ(cv::countNonZero(depth != files->image.depth), 0);
  EXPECT_EQ(colour.size(), cv::Size(640, 480));
  // imwrite takes B G R: the file's pixel equals the rgb8 image with channels swapped.
  const cv::Vec3b a = rgb.at<cv::Vec3b>(200, 320), b = files->image.rgb.at<cv::Vec3b>(200, 320);
  EXPECT_EQ(a[0], b[2]);
  EXPECT_EQ(a[2], b[0]);
  EXPECT_TRUE(std::filesystem::exists(files->ground_truth));
}

}  // namespace
}  // namespace vantage::sim
