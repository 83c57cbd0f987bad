#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <vantage/slam/depth_to_scan.hpp>

namespace vantage::slam {
namespace {

// The camera of depthimage_to_laserscan's own test (an Xtion at VGA).
PinholeCamera xtion() {
  PinholeCamera c;
  c.width = 640;
  c.height = 480;
  c.fx = c.fy = 570.342;
  c.cx = 314.5;
  c.cy = 235.5;
  return c;
}

DepthToScan converter(int scan_height = 1, double range_max = 10.0) {
  DepthToScanOptions o;
  o.scan_height = scan_height;
  o.range_max = range_max;
  auto c = DepthToScan::create(o);
  EXPECT_TRUE(c);
  return std::move(*c);
}

TEST(DepthToScanTest, AnglesSpanTheImageEdgeRays) {
  const PinholeCamera cam = xtion();
  const cv::Mat depth(cam.height, cam.width, CV_16UC1, cv::Scalar(3855));
  auto out = converter().convert(depth, cam, Time::from_seconds(2.0));
  ASSERT_TRUE(out);
  const PlanarScan& s = out->scan;
  EXPECT_NEAR(s.angle_min, -std::atan((cam.width - 1 - cam.cx) / cam.fx), 1e-12);
  const double angle_max = std::atan(cam.cx / cam.fx);
  EXPECT_NEAR(s.angle_min + (cam.width - 1) * s.angle_increment, angle_max, 1e-12);
  EXPECT_EQ(s.ranges.size(), 640u);
  EXPECT_EQ(out->frame_id, "camera_depth_frame");
  EXPECT_DOUBLE_EQ(out->scan_time, 0.033);
  EXPECT_DOUBLE_EQ(s.range_min, 0.45);
  EXPECT_EQ(s.stamp, Time::from_seconds(2.0));
}

TEST(DepthToScanTest, EndPointsLieOnTheImagedWall) {
  // A vertical wall z = 2 + 0.5 x in the optical frame is the line x = 2 - 0.5 y in the scan
  // frame (x = optical z, y = -optical x).
  const PinholeCamera cam = xtion();
  cv::Mat depth(cam.height, cam.width, CV_16UC1);
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const double a = (u - cam.cx) / cam.fx;
      depth.at<std::uint16_t>(v, u) =
          static_cast<std::uint16_t>(std::lround(2000.0 / (1.0 - 0.5 * a)));
    }
  }
  auto out = converter().convert(depth, cam, {});
  ASSERT_TRUE(out);
  const PlanarScan& s = out->scan;
  int finite = 0;
  for (std::size_t i = 0; i < s.ranges.size(); ++i) {
    if (!std::isfinite(s.ranges[i])) continue;
    ++finite;
    const double x = s.ranges[i] * std::cos(s.angle(i));
    const double y = s.ranges[i] * std::sin(s.angle(i));
    EXPECT_NEAR(x + 0.5 * y, 2.0, 0.006) << "beam " << i;
  }
  EXPECT_GT(finite, 550) << "columns are sparser than beams near the centre";
  // The leftmost image column looks furthest to the left: the last beam.
  const double a0 = (0 - cam.cx) / cam.fx;
  const double z0 = 2.0 / (1.0 - 0.5 * a0);
  const float last =
      std::isfinite(s.ranges.back()) ? s.ranges.back() : s.ranges[s.ranges.size() - 2];
  EXPECT_NEAR(last, std::hypot(a0 * z0, z0), 0.01);
}

TEST(DepthToScanTest, ScanHeightTakesTheNearestRowPerColumn) {
  const PinholeCamera cam = xtion();
  cv::Mat depth(cam.height, cam.width, CV_16UC1, cv::Scalar(3000));
  // A table edge two rows above the centre row, in the middle columns only.
  for (int u = 300; u < 330; ++u) depth.at<std::uint16_t>(233, u) = 1500;
  auto one = converter(1).convert(depth, cam, {});
  auto five = converter(5).convert(depth, cam, {});
  ASSERT_TRUE(one && five);
  const std::size_t centre = 320;  // beam of column ~314
  EXPECT_NEAR(one->scan.ranges[centre], 3.0, 0.01);
  EXPECT_NEAR(five->scan.ranges[centre], 1.5, 0.01);
  EXPECT_NEAR(five->scan.ranges[100], one->scan.ranges[100], 1e-6) << "columns without the edge";
}

TEST(DepthToScanTest, InvalidAndOutOfRangeDepthsStayNaN) {
  const PinholeCamera cam = xtion();
  cv::Mat depth(cam.height, cam.width, CV_16UC1, cv::Scalar(0));
  depth.at<std::uint16_t>(235, 100) = 200;    // 0.2 m < range_min
  depth.at<std::uint16_t>(235, 200) = 12000;  // 12 m > range_max
  depth.at<std::uint16_t>(235, 300) = 2000;
  auto out = converter().convert(depth, cam, {});
  ASSERT_TRUE(out);
  int finite = 0;
  for (float r : out->scan.ranges) {
    if (std::isfinite(r)) {
      ++finite;
      EXPECT_NEAR(r, std::hypot((300 - cam.cx) * 2.0 / cam.fx, 2.0), 1e-4);
    } else {
      EXPECT_TRUE(std::isnan(r));
    }
  }
  EXPECT_EQ(finite, 1);
}

TEST(DepthToScanTest, FloatDepthInfinityBeatsNaNAndFiniteBeatsInfinity) {
  const PinholeCamera cam = xtion();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  cv::Mat depth(cam.height, cam.width, CV_32FC1, cv::Scalar(nan));
  depth.at<float>(234, 50) = inf;  // column 50: +inf only
  depth.at<float>(234, 60) = inf;  // column 60: +inf and a finite 2 m
  depth.at<float>(235, 60) = 2.0F;
  auto out = converter(3).convert(depth, cam, {});
  ASSERT_TRUE(out);
  const auto beam = [&](int u) {
    const double th = -std::atan((u - cam.cx) / cam.fx);
    return static_cast<std::size_t>((th - out->scan.angle_min) / out->scan.angle_increment);
  };
  EXPECT_TRUE(std::isinf(out->scan.ranges[beam(50)]));
  EXPECT_NEAR(out->scan.ranges[beam(60)], std::hypot((60 - cam.cx) * 2.0 / cam.fx, 2.0), 1e-4);
  EXPECT_TRUE(std::isnan(out->scan.ranges[beam(400)]));
}

TEST(DepthToScanTest, RejectsBadInputs) {
  const PinholeCamera cam = xtion();
  auto tall =
      converter(480).convert(cv::Mat(cam.height, cam.width, CV_16UC1, cv::Scalar(1000)), cam, {});
  ASSERT_FALSE(tall);
  EXPECT_EQ(tall.error().code, DepthToScanError::kScanHeight);
  auto bytes = converter().convert(cv::Mat(cam.height, cam.width, CV_8UC1, cv::Scalar(1)), cam, {});
  ASSERT_FALSE(bytes);
  EXPECT_EQ(bytes.error().code, DepthToScanError::kInvalidImage);
  auto small = converter().convert(cv::Mat(240, 320, CV_16UC1, cv::Scalar(1)), cam, {});
  ASSERT_FALSE(small);
  EXPECT_EQ(small.error().code, DepthToScanError::kInvalidImage);
  DepthToScanOptions bad;
  bad.range_min = 5.0;
  bad.range_max = 1.0;
  EXPECT_FALSE(DepthToScan::create(bad));
  bad = {};
  bad.scan_height = 0;
  EXPECT_FALSE(DepthToScan::create(bad));
}

}  // namespace
}  // namespace vantage::slam
