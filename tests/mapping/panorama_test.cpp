#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <vantage/mapping/angle_grid.hpp>
#include <vantage/mapping/panorama.hpp>
#include <vantage/mapping/panorama_io.hpp>
#include <vantage/mapping/panorama_memory.hpp>
#include <vantage/mapping/panorama_scan.hpp>

#include "synthetic_room.hpp"

namespace vantage::mapping {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

const testing::BoxRoom kRoom{};
const Eigen::Vector2d kBase{0.2, 0.1};
constexpr double kForward = 0.1;  // camera ahead of the rotation axis: parallax must be handled
constexpr double kHeight = 1.0;
const Eigen::Vector3d kCentre{kBase.x(), kBase.y(), kHeight};

PinholeCamera test_camera() {
  return PinholeCamera::from_fov(320, 240, 58 * kDeg, 45 * kDeg);
}

PanoramaOptions test_options() {
  PanoramaOptions o;
  o.columns = 1440;
  return o;
}

Eigen::Isometry3d centre_pose() {
  Eigen::Isometry3d c = Eigen::Isometry3d::Identity();
  c.translation() = kCentre;
  return c;
}

const std::vector<RgbdFrame>& room_frames() {
  static const std::vector<RgbdFrame> frames =
      testing::spin(kRoom, test_camera(), kBase, kForward, kHeight, 36);
  return frames;
}

const Panorama& room_panorama() {
  static const Panorama panorama = [] {
    auto builder = PanoramaBuilder::create(test_camera(), centre_pose(), test_options());
    EXPECT_TRUE(builder.has_value());
    for (const RgbdFrame& f : room_frames()) EXPECT_TRUE(builder->add_frame(f).value());
    return *builder->finish();
  }();
  return panorama;
}

Eigen::Vector3d direction(const CylindricalProjection& p, double column, double row) {
  const double a = p.azimuth(column);
  return {std::cos(a), std::sin(a), p.height(row)};
}

// The room face seen by pixel (c, r) and by the pixels `margin` away around it, or -1 when
// they see more than one face.
int single_face(const CylindricalProjection& p, int c, int r, double margin) {
  int face = -1;
  for (double dc : {-margin, 0.0, margin}) {
    for (double dr : {-margin, 0.0, margin}) {
      int f = -1;
      kRoom.exit(kCentre, direction(p, c + dc, r + dr), &f);
      if (face == -1) face = f;
      if (f != face) return -1;
    }
  }
  return face;
}

// Range of the analytic cylinder distance over a pixel's footprint (5 x 5 samples).
std::pair<double, double> analytic_rho(const CylindricalProjection& p, int c, int r) {
  double lo = 1e9, hi = 0.0;
  for (int i = 0; i <= 4; ++i) {
    for (int j = 0; j <= 4; ++j) {
      const double rho = kRoom.exit(kCentre, direction(p, c - 0.5 + 0.25 * i, r - 0.5 + 0.25 * j));
      lo = std::min(lo, rho);
      hi = std::max(hi, rho);
    }
  }
  return {lo, hi};
}

TEST(PanoramaTest, ProjectionCoversTheElevationRange) {
  auto p = CylindricalProjection::from_fov(720, -0.3, 0.4);
  ASSERT_TRUE(p.has_value());
  EXPECT_DOUBLE_EQ(p->top, std::tan(0.4));
  EXPECT_LE(p->top - p->rows * p->step(), std::tan(-0.3));
  EXPECT_GT(p->top - (p->rows - 1) * p->step(), std::tan(-0.3));
  EXPECT_NEAR(p->azimuth(0), kPi - 0.5 * p->step(), 1e-12);
  EXPECT_NEAR(p->azimuth(359.5), 0.0, 1e-12);  // the middle column looks along +x
  EXPECT_FALSE(CylindricalProjection::from_fov(4, -0.3, 0.3).has_value());
  EXPECT_FALSE(CylindricalProjection::from_fov(720, 0.3, -0.3).has_value());
  EXPECT_FALSE(CylindricalProjection::from_fov(720, -1.5, 0.3).has_value());
}

TEST(PanoramaTest, OptionsAreValidated) {
  const auto invalid = [](auto change) {
    PanoramaOptions o;
    change(o);
    auto r = PanoramaBuilder::create(test_camera(), centre_pose(), o);
    return !r.has_value() && r.error().code == PanoramaError::kInvalidOptions;
  };
  EXPECT_TRUE(PanoramaOptions{}.validate().has_value());
  EXPECT_TRUE(invalid([](PanoramaOptions& o) { o.columns = 2; }));
  EXPECT_TRUE(invalid([](PanoramaOptions& o) { o.min_depth = 0.0; }));
  EXPECT_TRUE(invalid([](PanoramaOptions& o) { o.max_depth = 0.2; }));
  EXPECT_TRUE(invalid([](PanoramaOptions& o) { o.max_depth = 90.0; }));
  EXPECT_TRUE(invalid([](PanoramaOptions& o) { o.fusion_tolerance = -0.1; }));
  EXPECT_TRUE(invalid([](PanoramaOptions& o) { o.min_frame_spacing = 4.0; }));
  EXPECT_TRUE(invalid([](PanoramaOptions& o) { o.frame_id = ""; }));
  PinholeCamera bad = test_camera();
  bad.fx = 0.0;
  EXPECT_FALSE(PanoramaBuilder::create(bad, centre_pose(), PanoramaOptions{}).has_value());
}

TEST(PanoramaTest, StitchedBoxRoomHasAnalyticCylinderDistances) {
  const Panorama& pano = room_panorama();
  const CylindricalProjection& p = pano.projection;
  ASSERT_EQ(pano.depth.rows, p.rows);
  ASSERT_EQ(pano.depth.cols, p.columns);
  EXPECT_EQ(pano.frame_count, 36);
  int checked = 0, outside = 0;
  double worst = 0.0;
  for (int r = 0; r < p.rows; ++r) {
    for (int c = 0; c < p.columns; ++c) {
      const std::uint16_t mm = pano.depth.at<std::uint16_t>(r, c);
      if (mm == 0) continue;
      const auto [lo, hi] = analytic_rho(p, c, r);
      const double rho = mm * 1e-3;
      // Depth frames and the panorama store millimetres: 2 mm plus 0.1 % of slack.
      const double slack = 0.002 + 0.001 * hi;
      const double error = std::max({lo - rho, rho - hi, 0.0});
      worst = std::max(worst, error);
      ++checked;
      outside += error > slack;
    }
  }
  EXPECT_GT(checked, p.columns * p.rows * 8 / 10);
  EXPECT_EQ(outside, 0) << "worst error beyond the pixel's analytic range: " << worst << " m";
}

TEST(PanoramaTest, StitchedBoxRoomCoversTheCameraFieldOfView) {
  const Panorama& pano = room_panorama();
  const CylindricalProjection& p = pano.projection;
  int inside = 0, covered = 0;
  for (int r = 0; r < p.rows; ++r) {
    if (std::abs(std::atan(p.height(r))) > 19 * kDeg) continue;  // well inside +-22.5 deg
    for (int c = 0; c < p.columns; ++c) {
      ++inside;
      covered += pano.depth.at<std::uint16_t>(r, c) != 0;
    }
  }
  EXPECT_GT(inside, p.columns * 100);
  EXPECT_EQ(covered, inside);
}

TEST(PanoramaTest, ColoursComeFromTheFaceSeen) {
  const Panorama& pano = room_panorama();
  const CylindricalProjection& p = pano.projection;
  int checked = 0, wrong = 0;
  for (int r = 0; r < p.rows; r += 3) {
    for (int c = 0; c < p.columns; c += 3) {
      if (pano.depth.at<std::uint16_t>(r, c) == 0) continue;
      // Only pixels whose whole footprint (with a margin for parallax) sees one face.
      const int face = single_face(p, c, r, 1.5);
      if (face < 0) continue;
      ++checked;
      wrong += pano.rgb.at<cv::Vec3b>(r, c) != kRoom.colours[static_cast<std::size_t>(face)];
    }
  }
  EXPECT_GT(checked, 10000);
  EXPECT_EQ(wrong, 0);
}

// A camera that measures no depth beyond 1.5 m (the room's far walls): the panorama still shows
// their colour, as a person standing there would see them; only their depth is missing.
TEST(PanoramaTest, PixelsWithoutDepthKeepTheColourTheCameraSaw) {
  auto builder = PanoramaBuilder::create(test_camera(), centre_pose(), test_options());
  ASSERT_TRUE(builder.has_value());
  for (RgbdFrame f : room_frames()) {
    f.depth = f.depth.clone();
    f.depth.setTo(0, f.depth > 1500);
    ASSERT_TRUE(builder->add_frame(f).value());
  }
  const Panorama pano = *builder->finish();
  const CylindricalProjection& p = pano.projection;
  int without_depth = 0, black = 0, checked = 0, wrong = 0;
  for (int r = 0; r < p.rows; ++r) {
    if (std::abs(std::atan(p.height(r))) > 19 * kDeg) continue;
    for (int c = 0; c < p.columns; ++c) {
      if (pano.depth.at<std::uint16_t>(r, c) != 0) continue;
      ++without_depth;
      const cv::Vec3b colour = pano.rgb.at<cv::Vec3b>(r, c);
      black += colour == cv::Vec3b(0, 0, 0);
      // Colour is placed as if the surface were at max_depth: allow for the parallax of a
      // camera 0.1 m off the axis.
      const int face = single_face(p, c, r, 12.0);
      if (face < 0) continue;
      ++checked;
      wrong += colour != kRoom.colours[static_cast<std::size_t>(face)];
    }
  }
  EXPECT_GT(without_depth, p.columns * 20);
  EXPECT_EQ(black, 0);
  EXPECT_GT(checked, without_depth / 4);
  EXPECT_LE(wrong, checked / 100);
}

TEST(PanoramaTest, PointsLieOnTheRoomSurfacesInTheMapFrame) {
  const std::vector<ColoredPoint> points = panorama_points(room_panorama(), 2);
  ASSERT_GT(points.size(), 50000u);
  for (const ColoredPoint& pt : points) {
    ASSERT_LT(kRoom.distance_to_surface(pt.position.cast<double>()), 0.02)
        << pt.position.transpose();
  }
}

TEST(PanoramaTest, FramesWithinSpacingAreSkippedAndSweepIsTracked) {
  PanoramaOptions o = test_options();
  o.min_frame_spacing = 25 * kDeg;
  auto builder = PanoramaBuilder::create(test_camera(), centre_pose(), o);
  ASSERT_TRUE(builder.has_value());
  std::vector<bool> used;
  for (const RgbdFrame& f : room_frames()) used.push_back(*builder->add_frame(f));
  // Frames every 10 deg: used at 0, 30, 60, ... deg.
  for (std::size_t k = 0; k < used.size(); ++k) EXPECT_EQ(used[k], k % 3 == 0) << k;
  EXPECT_EQ(builder->frames_used(), 12u);
  EXPECT_NEAR(builder->swept_yaw(), 35 * 10 * kDeg, 1e-9);
  const Panorama p = *builder->finish();
  EXPECT_EQ(p.frame_count, 12);
  EXPECT_EQ(p.stamp, room_frames().front().stamp);
}

TEST(PanoramaTest, FramesExactlyOneSpacingApartAreAllUsed) {
  PanoramaOptions o = test_options();
  o.min_frame_spacing = 10 * kDeg;  // the frames are 10 deg apart
  auto builder = PanoramaBuilder::create(test_camera(), centre_pose(), o);
  ASSERT_TRUE(builder.has_value());
  for (const RgbdFrame& f : room_frames()) EXPECT_TRUE(*builder->add_frame(f));
  EXPECT_EQ(builder->frames_used(), room_frames().size());
}

TEST(PanoramaTest, BadFramesAndEmptyPanoramasAreRejected) {
  auto builder = PanoramaBuilder::create(test_camera(), centre_pose(), test_options());
  ASSERT_TRUE(builder.has_value());
  auto empty = builder->finish();
  ASSERT_FALSE(empty.has_value());
  EXPECT_EQ(empty.error().code, PanoramaError::kNoFrames);

  RgbdFrame f = room_frames().front();
  f.depth.convertTo(f.depth, CV_32FC1);
  auto wrong_type = builder->add_frame(f);
  ASSERT_FALSE(wrong_type.has_value());
  EXPECT_EQ(wrong_type.error().code, PanoramaError::kBadFrame);

  RgbdFrame small = room_frames().front();
  small.rgb = cv::Mat(10, 10, CV_8UC3);
  EXPECT_FALSE(builder->add_frame(small).has_value());
  RgbdFrame nan_pose = room_frames().front();
  nan_pose.camera_pose.translation().x() = std::nan("");
  EXPECT_FALSE(builder->add_frame(nan_pose).has_value());
  EXPECT_EQ(builder->frames_used(), 0u);
}

std::filesystem::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir = std::filesystem::path(VANTAGE_BINARY_DIR) / "test_scratch" /
                                    (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

bool images_equal(const cv::Mat& a, const cv::Mat& b) {
  return a.type() == b.type() && a.size() == b.size() &&
         cv::countNonZero(a.reshape(1) != b.reshape(1)) == 0;
}

TEST(PanoramaIoTest, SaveLoadRoundTripIsExact) {
  Panorama p = room_panorama();
  p.pose =
      Eigen::Translation3d(1.25, -3.5, 0.75) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ());
  p.stamp = Time(1234567890123456789);
  p.frame_id = "map \"quoted\"";
  const std::filesystem::path dir = scratch_dir();
  auto files = save_panorama(p, dir / "pano_000");
  ASSERT_TRUE(files.has_value()) << files.error().message;
  EXPECT_TRUE(std::filesystem::exists(dir / "pano_000.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "pano_000_rgb.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "pano_000_depth.png"));
  EXPECT_EQ(cv::imread(files->depth.string(), cv::IMREAD_UNCHANGED).type(), CV_16UC1);

  auto back = load_panorama(files->metadata);
  ASSERT_TRUE(back.has_value()) << back.error().message;
  EXPECT_EQ(back->stamp, p.stamp);
  EXPECT_EQ(back->frame_id, p.frame_id);
  EXPECT_EQ(back->frame_count, p.frame_count);
  EXPECT_EQ(back->projection, p.projection);
  EXPECT_TRUE(back->pose.isApprox(p.pose, 1e-12));
  EXPECT_TRUE(images_equal(back->rgb, p.rgb));
  EXPECT_TRUE(images_equal(back->depth, p.depth));
}

TEST(PanoramaIoTest, LoadErrorsNameTheProblem) {
  const std::filesystem::path dir = scratch_dir();
  auto files = save_panorama(room_panorama(), dir / "p");
  ASSERT_TRUE(files.has_value());
  std::stringstream text;
  text << std::ifstream(files->metadata).rdbuf();
  const std::string json = text.str();

  auto missing = load_panorama(dir / "nope.json");
  ASSERT_FALSE(missing.has_value());
  EXPECT_EQ(missing.error().code, PanoramaError::kRead);

  std::string extra = json;
  extra.insert(extra.find("\"version\""), "\"colour_space\": \"srgb\",\n  ");
  std::ofstream(dir / "extra.json") << extra;
  auto unknown = load_panorama(dir / "extra.json");
  ASSERT_FALSE(unknown.has_value());
  EXPECT_EQ(unknown.error().code, PanoramaError::kMetadata);
  EXPECT_NE(unknown.error().message.find("colour_space"), std::string::npos)
      << unknown.error().message;

  std::filesystem::remove(files->depth);
  auto no_depth = load_panorama(files->metadata);
  ASSERT_FALSE(no_depth.has_value());
  EXPECT_EQ(no_depth.error().code, PanoramaError::kRead);

  cv::imwrite(files->depth.string(), cv::Mat(5, 5, CV_16UC1, cv::Scalar::all(1000)));
  auto wrong_size = load_panorama(files->metadata);
  ASSERT_FALSE(wrong_size.has_value());
  EXPECT_EQ(wrong_size.error().code, PanoramaError::kMetadata);
}

TEST(PanoramaScanTest, HorizonScanReadsTheNearestWallDistance) {
  const Panorama& pano = room_panorama();
  PanoramaScanOptions o;
  o.columns_per_beam = 4;
  o.range_max = 10.0;
  auto scan = to_planar_scan(pano, o);
  ASSERT_TRUE(scan.has_value()) << scan.error().message;
  ASSERT_EQ(scan->ranges.size(), 360u);
  EXPECT_NEAR(scan->angle_increment, kPi / 180, 1e-12);
  EXPECT_NEAR(scan->angle_min, -kPi + kPi / 360, 1e-12);
  const CylindricalProjection& p = pano.projection;
  const int horizon = static_cast<int>(std::floor(p.top / p.step()));  // h = 0 lies in this row
  for (std::size_t i = 0; i < scan->ranges.size(); ++i) {
    // The nearest of the beam's four pixels: between the smallest lower and upper bounds of
    // their analytic footprints (walls are vertical, so one row stands for the band).
    double lo = 1e9, hi = 1e9;
    for (int j = 4 * static_cast<int>(i); j < 4 * static_cast<int>(i) + 4; ++j) {
      const auto [a, b] = analytic_rho(p, p.columns - 1 - j, horizon);
      lo = std::min(lo, a);
      hi = std::min(hi, b);
    }
    ASSERT_TRUE(std::isfinite(scan->ranges[i])) << i;
    EXPECT_GE(scan->ranges[i], lo - 0.003) << "beam " << i;
    EXPECT_LE(scan->ranges[i], hi + 0.003) << "beam " << i;
  }
  // Beyond range_max there is nothing to hit: +inf; no sample at all: NaN.
  o.range_max = 1.0;
  EXPECT_TRUE(std::isinf(to_planar_scan(pano, o)->ranges[0]));
  Panorama blank = pano;
  blank.depth = cv::Mat(pano.depth.size(), CV_16UC1, cv::Scalar::all(0));
  EXPECT_TRUE(std::isnan(to_planar_scan(blank, o)->ranges[0]));
  o.columns_per_beam = 7;
  EXPECT_FALSE(to_planar_scan(pano, o).has_value());
}

// A camera sees no depth beyond its range: a wide sector without readings between readings at
// the end of the range, or one through which the floor was seen that far, looked into open
// space and clears to range_max; a narrow one, one next to a near wall (too near to measure)
// and a surface without depth on a wall nearer than the end of the range (a screen: the floor
// ends at the wall) stay unknown.
TEST(PanoramaScanTest, WideRunsWithoutDepthClearOnlyWithEvidenceOfOpenSpace) {
  auto projection = CylindricalProjection::from_fov(720, -0.2, 0.2);
  ASSERT_TRUE(projection);
  Panorama p;
  p.projection = *projection;
  p.rgb = cv::Mat(projection->rows, projection->columns, CV_8UC3, cv::Scalar::all(90));
  // A room with walls 3 m away (range 0.8-3.5 m: the end of the range is 3.23-3.5 m).
  p.depth = cv::Mat(projection->rows, projection->columns, CV_16UC1, cv::Scalar::all(3000));
  const auto floor_rows = [&](int from, int to, std::uint16_t mm) {
    for (int r = 0; r < projection->rows; ++r) {
      if (std::atan(projection->height(r)) < -0.05) p.depth.row(r).colRange(from, to).setTo(mm);
    }
  };
  // Columns (scan beams run against them, 1 per column here):
  // a wide gap between readings at the end of the range,
  p.depth.colRange(95, 100).setTo(3400);
  p.depth.colRange(100, 140).setTo(0);
  p.depth.colRange(140, 145).setTo(3300);
  // a screen on the wall: no depth where it hangs, the floor and the wall below it at 3 m,
  p.depth.colRange(200, 240).setTo(0);
  floor_rows(200, 240, 3000);
  // a gap of one column,
  p.depth.colRange(300, 301).setTo(0);
  // a wide gap next to a near reading,
  p.depth.colRange(500, 540).setTo(0);
  p.depth.colRange(540, 545).setTo(900);
  // and an opening between near walls: no depth at the horizon, the floor seen 3.4 m away.
  p.depth.colRange(600, 640).setTo(0);
  p.depth.colRange(640, 645).setTo(700);
  floor_rows(600, 640, 3400);
  PanoramaScanOptions o;
  o.columns_per_beam = 1;
  o.range_min = 0.8;
  o.range_max = 3.5;
  auto scan = to_planar_scan(p, o);
  ASSERT_TRUE(scan.has_value()) << scan.error().message;
  const auto beam = [&](int column) { return scan->ranges[719 - column]; };
  for (int c = 100; c < 140; ++c) EXPECT_TRUE(std::isinf(beam(c))) << c;
  for (int c = 200; c < 240; ++c) EXPECT_TRUE(std::isnan(beam(c))) << c;
  EXPECT_TRUE(std::isnan(beam(300)));
  for (int c = 500; c < 540; ++c) EXPECT_TRUE(std::isnan(beam(c))) << c;
  for (int c = 600; c < 640; ++c) EXPECT_TRUE(std::isinf(beam(c))) << c;
  EXPECT_NEAR(beam(50), 3.0, 1e-3);
  // Off: every gap stays unknown.
  o.no_return_min_width = 0.0;
  EXPECT_TRUE(std::isnan(to_planar_scan(p, o)->ranges[719 - 120]));
}

TEST(PanoramaScanTest, InsertedIntoTheAngleGridTheWallsFaceTheCentre) {
  const Panorama& pano = room_panorama();
  auto scan = to_planar_scan(pano, {});
  ASSERT_TRUE(scan.has_value());
  AngleGridOptions go;
  go.resolution = 0.05;
  auto grid = AngleGrid::create(go);
  ASSERT_TRUE(grid.has_value());
  grid->insert_scan(*scan, panorama_scan_pose(pano));
  const auto wall_bin = [&](double x, double y, int bin) {
    float best = 0.0f;
    for (int dx = -1; dx <= 0; ++dx) {
      const grid::CellIndex c = grid->cell_at({x, y});
      best = std::max(best, grid->log_odds({c.x + dx, c.y}, bin));
    }
    return best;
  };
  // +x wall (3.5 m) at y = 0.13, seen travelling at +0.5 deg: bin 0 of 4 only.
  EXPECT_GT(wall_bin(3.5 + 1e-3, 0.13, 0), 0.0f);
  for (int b : {1, 2, 3}) EXPECT_EQ(wall_bin(3.5 + 1e-3, 0.13, b), 0.0f) << b;
  // -x wall (-2.5 m) at y = 0.08, seen travelling at 180.5 deg: bin 2 only.
  EXPECT_GT(wall_bin(-2.5 + 1e-3, 0.08, 2), 0.0f);
  for (int b : {0, 1, 3}) EXPECT_EQ(wall_bin(-2.5 + 1e-3, 0.08, b), 0.0f) << b;
  for (int b = 0; b < 4; ++b) EXPECT_LT(grid->log_odds(grid->cell_at({1.0, 0.1}), b), 0.0f);
}

TEST(PanoramaMemoryTest, HandMadePanoramaHasKnownVoxelCounts) {
  Panorama p;
  p.projection.columns = 8;
  p.projection.rows = 1;
  p.projection.top = 0.5 * p.projection.step();  // row 0 looks at the horizon
  p.rgb = cv::Mat(1, 8, CV_8UC3, cv::Scalar::all(7));
  p.depth = cv::Mat(1, 8, CV_16UC1, cv::Scalar::all(1000));  // a circle of radius 1 m
  VoxelComparisonOptions o;
  o.voxel_size = 0.5;
  auto m = compare_memory(std::span(&p, 1), o);
  ASSERT_TRUE(m.has_value()) << m.error().message;
  EXPECT_EQ(m->panoramas, 1u);
  EXPECT_EQ(m->pixels, 8u);
  EXPECT_EQ(m->panorama_bytes, 8u * 3 + 8u * 2);
  // Points at azimuths +-22.5, +-67.5, ... deg: x, y in {+-0.924, +-0.383} -> voxels -2 .. 1.
  EXPECT_EQ(m->dense_voxels, 4u * 4u * 1u);
  EXPECT_EQ(m->dense_bytes, 16u * 4u);
  EXPECT_EQ(m->occupied_voxels, 8u);
  EXPECT_EQ(m->sparse_bytes, 8u * 16u);
  EXPECT_NEAR(m->bounds.max().x(), std::cos(22.5 * kDeg), 1e-6);

  auto natural = compare_memory(std::span(&p, 1), {});
  ASSERT_TRUE(natural.has_value());
  EXPECT_NEAR(natural->voxel_size, 1.0 * p.projection.step(), 1e-6);  // 1 m times pi / 4
  VoxelComparisonOptions png;
  png.encode_png = true;
  EXPECT_GT(compare_memory(std::span(&p, 1), png)->panorama_png_bytes, 0u);
}

TEST(PanoramaMemoryTest, RoomPanoramaIsSmallerThanADenseGridOfItsDetail) {
  const Panorama& pano = room_panorama();
  auto m = compare_memory(std::span(&pano, 1), {});
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->panorama_bytes, static_cast<std::size_t>(pano.projection.columns) *
                                   static_cast<std::size_t>(pano.projection.rows) * 5u);
  // Median pixel footprint: walls 1.3 .. 3.8 m away at 0.25 deg.
  EXPECT_GT(m->voxel_size, 1.3 * pano.projection.step());
  EXPECT_LT(m->voxel_size, 4.0 * pano.projection.step());
  EXPECT_LT(m->panorama_bytes, m->dense_bytes);
  EXPECT_LE(m->occupied_voxels, m->pixels);
}

}  // namespace
}  // namespace vantage::mapping
