#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/perception/evaluation.hpp>
#include <vantage/perception/objects.hpp>
#include <vantage/perception/projection.hpp>

#include "synthetic_scene.hpp"

namespace vantage::perception {
namespace {

PinholeCamera small_camera() {
  PinholeCamera c;
  c.width = 100;
  c.height = 80;
  c.fx = 50.0;
  c.fy = 50.0;
  c.cx = 49.5;
  c.cy = 39.5;
  return c;
}

TEST(ProjectionTest, MaskPixelsAreUnprojectedThroughThePose) {
  const PinholeCamera camera = small_camera();
  const cv::Mat depth(80, 100, CV_16UC1, cv::Scalar(2000));
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translate(Eigen::Vector3d(1.0, 2.0, 0.5));
  pose.rotate(Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()));
  Detection d;
  d.mask_roi = cv::Rect(10, 20, 3, 2);
  d.mask = cv::Mat(2, 3, CV_8UC1, cv::Scalar(255));
  d.mask.at<std::uint8_t>(0, 0) = 0;
  auto points = detection_points(d, depth, camera, pose, ProjectionOptions());
  ASSERT_TRUE(points.has_value());
  ASSERT_EQ(points->size(), 5u);
  // Pixel (11, 20) at 2 m: camera point ((11 - 49.5) * 2 / 50, (20 - 39.5) * 2 / 50, 2);
  // rotated by +90 deg about z: (x, y, z) -> (-y, x, z), then translated.
  const Eigen::Vector3d expected(1.0 - (20 - 39.5) * 2 / 50.0, 2.0 + (11 - 49.5) * 2 / 50.0, 2.5);
  EXPECT_TRUE((*points)[0].isApprox(expected, 1e-12)) << (*points)[0].transpose();
}

TEST(ProjectionTest, BoxDetectionKeepsTheDominantSurface) {
  const PinholeCamera camera = small_camera();
  cv::Mat depth(80, 100, CV_16UC1, cv::Scalar(4000));
  depth(cv::Rect(22, 12, 16, 16)).setTo(1500);  // 256 object pixels in a 20x20 box
  depth.at<std::uint16_t>(15, 25) = 0;          // no return
  Detection d;
  d.box = {20.0, 10.0, 20.0, 20.0};
  auto points =
      detection_points(d, depth, camera, Eigen::Isometry3d::Identity(), ProjectionOptions());
  ASSERT_TRUE(points.has_value());
  EXPECT_EQ(points->size(), 255u);
  for (const auto& p : *points) EXPECT_NEAR(p.z(), 1.5, 1e-9);
}

TEST(ProjectionTest, DepthOutsideTheRangeAndStridedPixelsAreSkipped) {
  const PinholeCamera camera = small_camera();
  cv::Mat depth(80, 100, CV_16UC1, cv::Scalar(2000));
  depth(cv::Rect(0, 0, 100, 40)).setTo(9000);  // beyond max_depth
  Detection d;
  d.mask_roi = cv::Rect(0, 30, 10, 20);
  d.mask = cv::Mat(20, 10, CV_8UC1, cv::Scalar(255));
  ProjectionOptions o;
  o.pixel_stride = 2;
  auto points = detection_points(d, depth, camera, Eigen::Isometry3d::Identity(), o);
  ASSERT_TRUE(points.has_value());
  EXPECT_EQ(points->size(), 5u * 5u);  // rows 40..48 and columns 0..8, every second
}

TEST(ProjectionTest, FloorAroundTheObjectIsNotPartOfItsProposal) {
  const PinholeCamera camera = PinholeCamera::from_fov(160, 120, 1.0123, 0.7854);
  const Box3 box{{2.0, 0.0, 0.2}, {0.4, 0.4, 0.4}, 0.0};
  const Eigen::Isometry3d pose = testing::camera_pose(0.0, 0.0, 0.6, 0.0);
  const cv::Mat depth = testing::render_depth(camera, pose, {box});
  Detection d = testing::box_detection(camera, pose, box, "chair");
  d.box.x_min -= 10;  // a loose box: floor beside the object at the object's depth
  d.box.width += 20;
  ProjectionOptions keep_floor;
  keep_floor.min_height = -1.0;
  auto with_floor = detection_points(d, depth, camera, pose, keep_floor);
  auto points = detection_points(d, depth, camera, pose, ProjectionOptions());
  ASSERT_TRUE(points.has_value() && with_floor.has_value());
  EXPECT_LT(points->size(), with_floor->size());
  for (const auto& p : *points) {
    EXPECT_GE(p.z(), 0.03);
    EXPECT_LE(std::abs(p.y()), 0.2 + 1e-6);  // only the box's front face remains
  }
}

TEST(ProjectionTest, WrongDepthImagesAreInvalidInput) {
  const PinholeCamera camera = small_camera();
  Detection d;
  d.box = {0, 0, 10, 10};
  const cv::Mat float_depth(80, 100, CV_32FC1, cv::Scalar(2.0));
  auto r = detection_points(d, float_depth, camera, Eigen::Isometry3d::Identity(), {});
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, FusionError::kInvalidInput);
  const cv::Mat small(40, 50, CV_16UC1, cv::Scalar(2000));
  r = detection_points(d, small, camera, Eigen::Isometry3d::Identity(), {});
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("registered"), std::string::npos);
}

TEST(ProjectionTest, IntegrateViewMarksWhatTheCameraSawAndFusesEachDetection) {
  const PinholeCamera camera = PinholeCamera::from_fov(160, 120, 1.0123, 0.7854);
  const Box3 chair{{3.0, 0.0, 0.3}, {0.4, 0.4, 0.6}, 0.0};
  const Eigen::Isometry3d pose = testing::camera_pose(0.0, 0.0, 0.6, 0.0);
  const cv::Mat depth = testing::render_depth(camera, pose, {chair});
  const std::vector<Detection> dets = {testing::box_detection(camera, pose, chair, "chair")};
  auto map = LabelMap::create(FusionOptions());
  ASSERT_TRUE(map.has_value());
  ProjectionOptions options;
  options.observe_stride = 1;
  auto results = integrate_view(*map, 7, dets, depth, camera, pose, options);
  ASSERT_TRUE(results.has_value()) << results.error().message;
  ASSERT_EQ(results->size(), 1u);
  EXPECT_EQ((*results)[0].rule, FusionRule::kNewLabel);
  // The chair's front face (x = 2.8) is labelled, the floor in front of it is seen.
  const LabelMap& m = *map;
  bool front_face = false;
  for (const auto& [key, labels] : m.voxels()) {
    const Eigen::Vector3d c = m.center_of(key);
    front_face = front_face || (std::abs(c.x() - 2.8) < 0.06 && std::abs(c.y()) < 0.2 &&
                                c.z() > 0.1 && c.z() < 0.5);
  }
  EXPECT_TRUE(front_face);
  const VoxelKey floor = m.key_of({2.0, 0.0, 0.0});
  EXPECT_TRUE(m.column_observed(floor.x, floor.y));
  EXPECT_FALSE(m.column_observed(m.key_of({-2.0, 0.0, 0.0}).x, 0));  // behind the camera
}

TEST(ProjectionTest, TwoViewsOfOneObjectGiveOneObject) {
  const PinholeCamera camera = PinholeCamera::from_fov(160, 120, 1.0123, 0.7854);
  const Box3 chair{{3.0, 0.0, 0.3}, {0.4, 0.4, 0.6}, 0.0};
  const Box3 tv{{3.0, 1.2, 0.25}, {0.3, 0.3, 0.5}, 0.0};
  const std::vector<Box3> scene = {chair, tv};
  // View 1 from the origin looking along +x sees both; view 2 looks at the chair from 60 deg
  // around it (2.5 m away) and sees its front and side faces.
  const Eigen::Isometry3d view1 = testing::camera_pose(0.0, 0.0, 0.6, 0.0);
  const double a = 240.0 * std::numbers::pi / 180.0;
  const Eigen::Isometry3d view2 =
      testing::camera_pose(3.0 + 2.5 * std::cos(a), 2.5 * std::sin(a), 0.6, a - std::numbers::pi);

  auto map = LabelMap::create(FusionOptions());
  ASSERT_TRUE(map.has_value());
  const std::vector<Detection> dets1 = {testing::box_detection(camera, view1, chair, "chair"),
                                        testing::box_detection(camera, view1, tv, "tv")};
  const std::vector<Detection> dets2 = {testing::box_detection(camera, view2, chair, "chair")};
  ASSERT_TRUE(integrate_view(*map, 1, dets1, testing::render_depth(camera, view1, scene), camera,
                             view1, ProjectionOptions())
                  .has_value());
  const std::vector<GroundTruthObject> truth = {{"chair_1", "chair", chair}, {"tv_1", "tv", tv}};
  // From the first view alone only the chair's front face is known: too thin to match it.
  EXPECT_EQ(evaluate_objects(extract_objects(*map, ObjectOptions()), truth, {}).true_positives, 1u);

  ASSERT_TRUE(integrate_view(*map, 2, dets2, testing::render_depth(camera, view2, scene), camera,
                             view2, ProjectionOptions())
                  .has_value());

  const auto objects = extract_objects(*map, ObjectOptions());
  ASSERT_EQ(objects.size(), 2u);
  const FusedObject* fused_chair = nullptr;
  for (const FusedObject& o : objects) {
    if (o.class_name == "chair") fused_chair = &o;
  }
  ASSERT_NE(fused_chair, nullptr);
  EXPECT_EQ(fused_chair->view_ids, (std::vector<std::int64_t>{1, 2}));
  const auto eval = evaluate_objects(objects, truth, EvaluationOptions());
  EXPECT_EQ(eval.true_positives, 2u);
  EXPECT_EQ(eval.false_positives, 0u);
  EXPECT_DOUBLE_EQ(eval.recall, 1.0);
}

}  // namespace
}  // namespace vantage::perception
