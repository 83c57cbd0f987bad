#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <vantage/convert/image.hpp>
#include <vantage/convert/laser_scan.hpp>
#include <vantage/convert/occupancy_grid.hpp>

namespace vantage::convert {
namespace {

TEST(ImageConversionTest, Rgb8RoundTripKeepsPixelsAndHeader) {
  cv::Mat img(3, 4, CV_8UC3);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) img.at<cv::Vec3b>(r, c) = cv::Vec3b(r, c, r * 10 + c);
  }
  auto msg = to_message(img, "rgb8", Time::from_sec_nanosec(5, 6), "camera_rgb_optical_frame");
  ASSERT_TRUE(msg.has_value());
  EXPECT_EQ(msg->step(), 12u);
  EXPECT_EQ(msg->header().stamp().sec(), 5);
  EXPECT_EQ(msg->header().frame_id(), "camera_rgb_optical_frame");
  auto back = from_message(*msg);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(cv::norm(*back, img, cv::NORM_INF), 0.0);
}

TEST(ImageConversionTest, RowPaddingIsHonoured) {
  sensor_msgs::msg::Image msg;
  msg.width(2);
  msg.height(2);
  msg.encoding("16UC1");
  msg.step(6);  // 4 bytes of pixels + 2 of padding per row
  msg.data({1, 0, 2, 0, 0xff, 0xff, 3, 0, 4, 0, 0xff, 0xff});
  auto m = from_message(msg);
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->at<std::uint16_t>(1, 1), 4);
}

TEST(ImageConversionTest, ShortBuffersAndUnknownEncodingsAreRejected) {
  sensor_msgs::msg::Image msg;
  msg.width(10);
  msg.height(10);
  msg.encoding("rgb8");
  msg.step(30);
  msg.data(std::vector<std::uint8_t>(100));
  EXPECT_EQ(from_message(msg).error().code, ImageError::kBadSize);
  msg.encoding("yuv422");
  EXPECT_EQ(from_message(msg).error().code, ImageError::kUnsupportedEncoding);
  EXPECT_FALSE(to_message(cv::Mat(2, 2, CV_8UC1), "rgb8", Time(), "x").has_value());
}

TEST(CameraInfoConversionTest, PinholeRoundTrip) {
  const PinholeCamera c = PinholeCamera::from_fov(640, 480, 1.0123, 0.7854);
  const auto info = camera_info(c, Time(), "camera_rgb_optical_frame");
  EXPECT_EQ(info.k()[0], c.fx);
  EXPECT_EQ(info.p()[6], c.cy);
  const PinholeCamera back = pinhole(info);
  EXPECT_EQ(back.width, 640);
  EXPECT_DOUBLE_EQ(back.fy, c.fy);
  EXPECT_DOUBLE_EQ(back.cx, c.cx);
}

TEST(LaserScanConversionTest, RoundTripKeepsGeometryAndRanges) {
  PlanarScan s;
  s.stamp = Time::from_seconds(12.5);
  s.angle_min = -2.356194490192345;
  s.angle_increment = 0.004363323129985824;
  s.range_min = 0.023;
  s.range_max = 30.0;
  s.ranges = {1.0f, std::numeric_limits<float>::infinity(), 2.5f};
  const auto msg = to_message(s, "laser", 0.025);
  EXPECT_FLOAT_EQ(msg.angle_max(), static_cast<float>(s.angle_min + 2 * s.angle_increment));
  EXPECT_EQ(msg.header().frame_id(), "laser");
  const PlanarScan back = from_message(msg);
  EXPECT_EQ(back.stamp, s.stamp);
  EXPECT_EQ(back.ranges.size(), 3u);
  EXPECT_TRUE(back.is_no_return(1));
  EXPECT_NEAR(back.angle_increment, s.angle_increment, 1e-7);
}

TEST(OccupancyGridConversionTest, RoundTripAndSizeCheck) {
  grid::GridGeometry g;
  g.origin = {-1.5, 2.0};
  g.resolution = 0.05;
  g.width = 3;
  g.height = 2;
  grid::OccupancyGrid grid(g);
  grid.at({2, 1}) = grid::kOccupied;
  const auto msg = to_message(grid, Time(), "map");
  auto back = from_message(msg);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->cells, grid.cells);
  EXPECT_DOUBLE_EQ(back->geometry.origin.x(), -1.5);
  EXPECT_NEAR(back->geometry.resolution, 0.05, 1e-7);
  auto broken = msg;
  broken.data().pop_back();
  EXPECT_EQ(from_message(broken).error().code, GridError::kBadSize);
}

}  // namespace
}  // namespace vantage::convert
