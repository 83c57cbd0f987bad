// vantage::mapping_convert: angle-grid updates and panoramas (raw and compressed) survive the
// trip through their messages exactly, and malformed messages are refused with a reason.

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <vantage/convert/geometry.hpp>
#include <vantage/mapping/convert/angle_grid.hpp>
#include <vantage/mapping/convert/panorama.hpp>

namespace vantage::convert {
namespace {

mapping::AngleGridUpdate sample_update() {
  mapping::AngleGridOptions o;
  o.bins = 8;
  o.tile_size = 16;
  o.origin = {-3.2, 1.6};
  auto grid = mapping::AngleGrid::create(o);
  EXPECT_TRUE(grid);
  PlanarScan s;
  s.angle_min = -1.0;
  s.angle_increment = 0.01;
  s.range_min = 0.1;
  s.range_max = 20.0;
  for (int i = 0; i < 200; ++i) s.ranges.push_back(2.0f + 0.01f * static_cast<float>(i));
  grid->insert_scan(s, {0.3, -0.2, 0.7});
  return grid->export_changes();
}

TEST(AngleGridMessageTest, RoundTripKeepsLayoutNumberAndTiles) {
  const mapping::AngleGridUpdate u = sample_update();
  ASSERT_GT(u.tiles.size(), 1u);
  const auto msg = to_message(u, Time::from_sec_nanosec(12, 5), "map");
  EXPECT_EQ(msg.header().frame_id(), "map");
  EXPECT_EQ(msg.header().stamp().sec(), 12);
  EXPECT_EQ(msg.bins(), 8);
  EXPECT_EQ(msg.tile_size(), 16);
  EXPECT_EQ(msg.update_number(), u.sequence);
  EXPECT_FALSE(msg.full());
  auto back = from_message(msg);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->layout, u.layout);
  EXPECT_EQ(back->sequence, u.sequence);
  EXPECT_EQ(back->full, u.full);
  EXPECT_EQ(back->tiles, u.tiles);
}

TEST(AngleGridMessageTest, MalformedMessagesAreRefused) {
  auto msg = to_message(sample_update(), Time(), "map");
  auto bad_tile = msg;
  bad_tile.tiles()[0].log_odds().pop_back();
  auto r = from_message(bad_tile);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, AngleGridMessageError::kBadTile);
  auto bad_layout = msg;
  bad_layout.tile_size(24);
  r = from_message(bad_layout);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, AngleGridMessageError::kBadLayout);
  bad_layout = msg;
  bad_layout.bins(0);
  EXPECT_FALSE(from_message(bad_layout));
  bad_layout = msg;
  bad_layout.resolution(std::nan(""));
  EXPECT_FALSE(from_message(bad_layout));
}

mapping::Panorama sample_panorama() {
  mapping::Panorama p;
  p.stamp = Time::from_seconds(3.5);
  p.end_stamp = Time::from_seconds(29.25);
  p.frame_id = "map";
  p.pose = Eigen::Translation3d(1.0, -2.0, 0.45) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ());
  p.projection = *mapping::CylindricalProjection::from_fov(64, -0.3, 0.4);
  p.frame_count = 17;
  p.rgb = cv::Mat(p.projection.rows, p.projection.columns, CV_8UC3);
  p.depth = cv::Mat(p.projection.rows, p.projection.columns, CV_16UC1);
  for (int r = 0; r < p.rgb.rows; ++r) {
    for (int c = 0; c < p.rgb.cols; ++c) {
      p.rgb.at<cv::Vec3b>(r, c) = cv::Vec3b(r, c, (r * c) % 256);
      p.depth.at<std::uint16_t>(r, c) = static_cast<std::uint16_t>(500 + 7 * r + c);
    }
  }
  return p;
}

TEST(PanoramaMessageTest, RoundTripKeepsEverything) {
  const mapping::Panorama p = sample_panorama();
  auto msg = to_message(p, 42);
  ASSERT_TRUE(msg) << msg.error().message;
  EXPECT_EQ(msg->capture_id(), 42u);
  EXPECT_EQ(msg->columns(), 64u);
  EXPECT_EQ(msg->rgb().encoding(), "rgb8");
  EXPECT_EQ(msg->depth().encoding(), "16UC1");
  EXPECT_EQ(from_msg(msg->end_stamp()), p.end_stamp);
  auto back = from_message(*msg);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->stamp, p.stamp);
  EXPECT_EQ(back->end_stamp, p.end_stamp);
  EXPECT_EQ(back->frame_id, "map");
  EXPECT_EQ(back->projection, p.projection);
  EXPECT_EQ(back->frame_count, 17);
  EXPECT_TRUE(back->pose.isApprox(p.pose, 1e-12));
  EXPECT_EQ(cv::norm(back->rgb, p.rgb, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(back->depth, p.depth, cv::NORM_INF), 0.0);
}

TEST(PanoramaMessageTest, ImagesThatDoNotFitTheProjectionAreRefused) {
  mapping::Panorama p = sample_panorama();
  auto msg = to_message(p, 1);
  ASSERT_TRUE(msg);
  auto wrong = *msg;
  wrong.columns(65);
  auto r = from_message(wrong);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, PanoramaMessageError::kBadImage);
  wrong = *msg;
  wrong.depth().encoding("32FC1");
  EXPECT_FALSE(from_message(wrong));
  wrong = *msg;
  wrong.pose().orientation().w(0.0);
  wrong.pose().orientation().z(0.0);
  r = from_message(wrong);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, PanoramaMessageError::kBadProjection);
  p.depth = cv::Mat(3, 3, CV_16UC1);
  EXPECT_FALSE(to_message(p, 1));
}

TEST(CompressedPanoramaMessageTest, PngRoundTripIsBitExactAndSmaller) {
  const mapping::Panorama p = sample_panorama();
  auto msg = to_compressed_message(p, 7);
  ASSERT_TRUE(msg) << msg.error().message;
  EXPECT_EQ(msg->capture_id(), 7u);
  EXPECT_EQ(msg->rgb().format(), "rgb8; png compressed bgr8");
  EXPECT_EQ(msg->depth().format(), "16UC1; png compressed mono16");
  // A PNG of the colour in BGR order, as image_transport's compressed transport writes it.
  const cv::Mat bgr = cv::imdecode(msg->rgb().data(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(bgr.type(), CV_8UC3);
  EXPECT_EQ(bgr.at<cv::Vec3b>(2, 3), cv::Vec3b(6, 3, 2));
  auto back = from_message(*msg);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->stamp, p.stamp);
  EXPECT_EQ(back->end_stamp, p.end_stamp);
  EXPECT_EQ(back->projection, p.projection);
  EXPECT_EQ(back->frame_count, 17);
  EXPECT_TRUE(back->pose.isApprox(p.pose, 1e-12));
  EXPECT_EQ(cv::norm(back->rgb, p.rgb, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(back->depth, p.depth, cv::NORM_INF), 0.0);
  // A smooth depth image compresses.
  EXPECT_LT(msg->depth().data().size(), p.depth.total() * 2);
}

TEST(CompressedPanoramaMessageTest, DataThatIsNotThePngOfItsFormatIsRefused) {
  auto msg = to_compressed_message(sample_panorama(), 3);
  ASSERT_TRUE(msg);
  auto wrong = *msg;
  wrong.depth().format("16UC1; compressedDepth png");
  auto r = from_message(wrong);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, PanoramaMessageError::kBadCompression);
  EXPECT_NE(r.error().message.find("compressedDepth"), std::string::npos) << r.error().message;
  wrong = *msg;
  wrong.rgb().data().resize(wrong.rgb().data().size() / 2);  // truncated on the way
  r = from_message(wrong);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, PanoramaMessageError::kBadCompression);
  wrong = *msg;
  wrong.depth(wrong.rgb());  // a colour PNG where the depth belongs
  wrong.depth().format("16UC1; png compressed mono16");
  EXPECT_FALSE(from_message(wrong));
  wrong = *msg;
  wrong.rows(wrong.rows() + 1);  // images that do not fit the projection
  r = from_message(wrong);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, PanoramaMessageError::kBadImage);
}

}  // namespace
}  // namespace vantage::convert
