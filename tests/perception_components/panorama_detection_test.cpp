#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <vantage/perception/panorama_detection.hpp>

namespace vantage::perception {
namespace {

constexpr double kPi = std::numbers::pi;

mapping::CylindricalProjection projection(int columns = 720) {
  auto p = mapping::CylindricalProjection::from_fov(columns, -0.4, 0.4);
  EXPECT_TRUE(p.has_value());
  return *p;
}

Eigen::Isometry3d pose(double x, double y, double z, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(x, y, z);
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

Box3 box(double x, double y, double z, double sx, double sy, double sz, double yaw = 0.0) {
  Box3 b;
  b.center = {x, y, z};
  b.size = {sx, sy, sz};
  b.yaw = yaw;
  return b;
}

// Oracle: the box's surface sampled densely, each point projected with the panorama's pixel
// formulas (column = (pi - azimuth) / step, row = (top - z / rho) / step), unwrapped around the
// box centre's column; the extremes of those coordinates.
struct Extent {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0;
  double y0 = x0, y1 = -x0;
};
Extent sampled_extent(const Box3& b, const mapping::CylindricalProjection& p,
                      const Eigen::Isometry3d& map_from_panorama) {
  const Eigen::Isometry3d inv = map_from_panorama.inverse();
  const Eigen::Vector3d c = inv * b.center;
  const double centre_x = (kPi - std::atan2(c.y(), c.x())) / p.step();
  Extent e;
  const int n = 60;
  const Eigen::Matrix3d r = Eigen::AngleAxisd(b.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      for (int k = 0; k <= n; ++k) {
        // Only the surface.
        if (i != 0 && i != n && j != 0 && j != n && k != 0 && k != n) continue;
        const Eigen::Vector3d local((i / double(n) - 0.5) * b.size.x(),
                                    (j / double(n) - 0.5) * b.size.y(),
                                    (k / double(n) - 0.5) * b.size.z());
        const Eigen::Vector3d q = inv * (b.center + r * local);
        const double rho = std::hypot(q.x(), q.y());
        double x = (kPi - std::atan2(q.y(), q.x())) / p.step();
        while (x - centre_x > 0.5 * p.columns) x -= p.columns;
        while (centre_x - x > 0.5 * p.columns) x += p.columns;
        const double y = (p.top - q.z() / rho) / p.step();
        e.x0 = std::min(e.x0, x);
        e.x1 = std::max(e.x1, x);
        e.y0 = std::min(e.y0, y);
        e.y1 = std::max(e.y1, y);
      }
    }
  }
  return e;
}

TEST(PanoramaProjectionTest, BoxAheadProjectsToTheAnalyticColumnsAndRows) {
  const auto p = projection();
  // 0.4 m wide box 3 m ahead along the panorama's x axis (azimuth 0 = column 360), 1 m tall
  // from the floor, panorama centre 0.5 m above the floor.
  const Box3 b = box(3.0, 0.0, 0.5, 0.4, 0.4, 1.0);
  const auto got = project_box(b, p, pose(0, 0, 0.5, 0));
  ASSERT_TRUE(got.has_value());
  const double half = std::atan2(0.2, 2.8);  // the near corners set the azimuth extent
  EXPECT_NEAR(got->x_min, (kPi - half) / p.step(), 1e-9);
  EXPECT_NEAR(got->x_max(), (kPi + half) / p.step(), 1e-9);
  // Top edge (0.5 m above the centre) nearest at the face's middle, 2.8 m away; the bottom
  // edge likewise.
  EXPECT_NEAR(got->y_min, (p.top - 0.5 / 2.8) / p.step(), 1e-9);
  EXPECT_NEAR(got->y_max(), (p.top + 0.5 / 2.8) / p.step(), 1e-9);
}

TEST(PanoramaProjectionTest, RotatedBoxesMatchADenselySampledSurface) {
  const auto p = projection(1440);
  const Eigen::Isometry3d at = pose(1.0, -2.0, 0.45, 0.7);
  const std::vector<Box3> boxes = {
      box(3.0, 0.5, 0.3, 0.6, 0.3, 0.6, 0.4), box(-1.0, 1.0, 1.2, 0.5, 0.5, 0.4, -1.1),
      box(1.5, -4.0, 0.2, 1.2, 0.4, 0.4, 2.0), box(2.2, -0.8, 0.9, 0.3, 0.3, 1.8, 0.0)};
  for (const Box3& b : boxes) {
    const auto got = project_box(b, p, at);
    ASSERT_TRUE(got.has_value());
    const Extent e = sampled_extent(b, p, at);
    // The sampled surface lies inside the box and reaches its edges (to sampling resolution).
    EXPECT_NEAR(got->x_min, e.x0, 0.05);
    EXPECT_NEAR(got->x_max(), e.x1, 0.05);
    EXPECT_NEAR(got->y_min, std::clamp(e.y0, 0.0, double(p.rows)), 0.05);
    EXPECT_NEAR(got->y_max(), std::clamp(e.y1, 0.0, double(p.rows)), 0.05);
  }
}

TEST(PanoramaProjectionTest, TheRobotInsideTheFootprintSeesNoBox) {
  EXPECT_FALSE(project_box(box(0.1, 0.0, 0.5, 1.0, 1.0, 1.0), projection(), pose(0, 0, 0.5, 0)));
}

TEST(PanoramaProjectionTest, BoxesAboveTheRowsGiveNothing) {
  // 3 m above the centre at 2 m distance: elevation 56 deg, beyond the 0.4 rad rows.
  EXPECT_FALSE(project_box(box(2.0, 0.0, 3.5, 0.2, 0.2, 0.2), projection(), pose(0, 0, 0.5, 0)));
}

TEST(PanoramaProjectionTest, BoxOverTheSeamKeepsItsLargerPart) {
  const auto p = projection();
  // Behind the panorama frame (azimuth pi: the seam between columns 719 and 0), reaching more
  // to the left (+y, azimuths below pi, the first columns) than to the right.
  const Box3 b = box(-3.0, 0.1, 0.5, 0.4, 0.6, 1.0);
  const auto got = project_box(b, p, pose(0, 0, 0.5, 0));
  ASSERT_TRUE(got.has_value());
  const Extent e = sampled_extent(b, p, pose(0, 0, 0.5, 0));
  ASSERT_LT(e.x0, 0.0);  // the box straddles the seam
  ASSERT_GT(e.x1, 0.0);
  if (-e.x0 > e.x1) {
    EXPECT_NEAR(got->x_min, e.x0 + p.columns, 0.05);
    EXPECT_DOUBLE_EQ(got->x_max(), p.columns);
  } else {
    EXPECT_DOUBLE_EQ(got->x_min, 0.0);
    EXPECT_NEAR(got->x_max(), e.x1, 0.05);
  }
  EXPECT_GT(got->width, 0.0);
}

TEST(PanoramaProjectionTest, CylindricalUnprojectorInvertsThePixelFormulas) {
  const auto p = projection();
  const PixelToPoint unproject = cylindrical_unprojector(p);
  for (const auto& [u, v] : {std::pair{0, 0}, std::pair{359, 50}, std::pair{719, p.rows - 1}}) {
    const auto q = unproject(u, v, 2.5);
    ASSERT_TRUE(q.has_value());
    EXPECT_NEAR(std::hypot(q->x(), q->y()), 2.5, 1e-12);  // depth is the cylinder distance
    EXPECT_NEAR((kPi - std::atan2(q->y(), q->x())) / p.step(), u + 0.5, 1e-9);
    EXPECT_NEAR((p.top - q->z() / 2.5) / p.step(), v + 0.5, 1e-9);
  }
  EXPECT_FALSE(unproject(720, 0, 1.0).has_value());
  EXPECT_FALSE(unproject(0, 0, 0.0).has_value());
}

GroundTruthObservation observation(int id, double distance, double visible, const Box3& b) {
  GroundTruthObservation o;
  o.view.id = id;
  o.view.class_name = "chair";
  o.view.box = {100, 100, 80, 120};
  o.view.visible_fraction = visible;
  o.view.distance = distance;
  o.view.view_angle = 0.0;
  o.view.pixel_area = 8000;
  o.world_box = b;
  return o;
}

TEST(PanoramaGroundTruthTest, EachObjectTakesItsBestViewAndItsProjectedBox) {
  const auto p = projection();
  const Eigen::Isometry3d at = pose(0, 0, 0.5, 0);
  const Box3 chair = box(3.0, 0.0, 0.5, 0.4, 0.4, 1.0);
  const Box3 plant = box(0.0, 2.0, 0.3, 0.3, 0.3, 0.6);
  std::vector<GroundTruthFrame> frames(3);
  frames[0].stamp = Time::from_seconds(1);
  frames[0].objects = {observation(7, 6.0, 1.0, chair), observation(3, 2.0, 0.3, plant)};
  frames[1].stamp = Time::from_seconds(2);
  frames[1].objects = {observation(7, 3.0, 1.0, chair)};  // nearer: the best view of 7
  frames[2].stamp = Time::from_seconds(3);
  frames[2].objects = {observation(3, 2.0, 0.9, plant)};  // less occluded: the best of 3
  const SimDetectorOptions model;
  const auto truth = panorama_ground_truth(frames, p, at, model);
  ASSERT_EQ(truth.size(), 2u);
  EXPECT_EQ(truth[0].id, 7);  // order of first appearance
  EXPECT_DOUBLE_EQ(truth[0].distance, 3.0);
  EXPECT_EQ(truth[1].id, 3);
  EXPECT_DOUBLE_EQ(truth[1].visible_fraction, 0.9);
  const auto chair_box = project_box(chair, p, at);
  ASSERT_TRUE(chair_box.has_value());
  EXPECT_DOUBLE_EQ(truth[0].box.x_min, chair_box->x_min);
  EXPECT_DOUBLE_EQ(truth[0].box.width, chair_box->width);
  // The probabilities come from the chosen views.
  EXPECT_GT(detection_probability(truth[0], model),
            detection_probability(frames[0].objects[0].view, model));
}

TEST(PanoramaGroundTruthTest, ObjectsThatDoNotProjectAreLeftOut) {
  std::vector<GroundTruthFrame> frames(1);
  frames[0].objects = {observation(1, 2.0, 1.0, box(0.0, 0.0, 0.5, 1.0, 1.0, 1.0))};
  EXPECT_TRUE(panorama_ground_truth(frames, projection(), pose(0, 0, 0.5, 0), {}).empty());
}

GroundTruthFrame frame_at(double seconds, int id) {
  GroundTruthFrame f;
  f.stamp = Time::from_seconds(seconds);
  f.objects = {observation(id, 2.0, 1.0, box(3, 0, 0.5, 0.4, 0.4, 1.0))};
  return f;
}

TEST(GroundTruthBufferTest, WindowIsInclusiveAndOrderedWhateverTheArrivalOrder) {
  GroundTruthBuffer buffer(std::chrono::seconds(100));
  for (const double t : {3.0, 1.0, 2.0, 5.0, 4.0}) buffer.add(frame_at(t, static_cast<int>(t)));
  const auto w = buffer.window(Time::from_seconds(2), Time::from_seconds(4));
  ASSERT_EQ(w.size(), 3u);
  EXPECT_EQ(w[0].stamp, Time::from_seconds(2));
  EXPECT_EQ(w[1].stamp, Time::from_seconds(3));
  EXPECT_EQ(w[2].stamp, Time::from_seconds(4));
}

TEST(GroundTruthBufferTest, AFrameWithAKnownStampReplacesIt) {
  GroundTruthBuffer buffer(std::chrono::seconds(100));
  buffer.add(frame_at(1.0, 1));
  buffer.add(frame_at(1.0, 9));
  ASSERT_EQ(buffer.size(), 1u);
  EXPECT_EQ(buffer.window(Time::from_seconds(0), Time::from_seconds(2))[0].objects[0].view.id, 9);
}

TEST(GroundTruthBufferTest, FramesOlderThanKeepBehindTheNewestAreDropped) {
  GroundTruthBuffer buffer(std::chrono::seconds(10));
  for (int t = 0; t <= 30; ++t) buffer.add(frame_at(t, t));
  EXPECT_EQ(buffer.size(), 11u);  // 20 .. 30
  EXPECT_TRUE(buffer.window(Time::from_seconds(0), Time::from_seconds(19.5)).empty());
}

// A real, if simple, detector for the tiling tests: the bounding boxes of the 8-connected
// regions of pure red pixels, each with its mask; score = region area / 1e4.
class RedRegionDetector final : public Detector {
 public:
  std::string_view backend() const override { return "red_regions"; }
  DetectorResult<std::vector<Detection>> detect(const DetectorFrame& frame) override {
    ++calls;
    widths.push_back(frame.rgb.cols);
    cv::Mat red;
    cv::inRange(frame.rgb, cv::Scalar(255, 0, 0), cv::Scalar(255, 0, 0), red);
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(red, labels, stats, centroids, 8, CV_32S);
    std::vector<Detection> out;
    for (int i = 1; i < n; ++i) {
      const cv::Rect r(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                       stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
      Detection d;
      d.box = PixelBox::from_rect(r);
      d.class_name = "red";
      d.score = stats.at<int>(i, cv::CC_STAT_AREA) / 1e4;
      d.mask_roi = r;
      d.mask = (labels(r) == i);
      out.push_back(std::move(d));
    }
    return out;
  }
  int calls = 0;
  std::vector<int> widths;
};

cv::Mat strip_with_squares(const std::vector<cv::Rect>& squares) {
  cv::Mat img(60, 720, CV_8UC3, cv::Scalar(90, 90, 90));
  for (const cv::Rect& r : squares) img(r).setTo(cv::Scalar(255, 0, 0));
  return img;
}

TEST(PanoramaTilingTest, TiledDetectionsEqualTheWholeImageOnes) {
  // Squares of different widths, two of them across tile boundaries.
  const std::vector<cv::Rect> squares = {
      {20, 10, 30, 30}, {150, 5, 50, 40}, {233, 20, 12, 12}, {400, 15, 60, 30}, {610, 10, 25, 25}};
  const cv::Mat img = strip_with_squares(squares);
  RedRegionDetector whole_detector, tiled_detector;
  auto whole = detect_panorama(whole_detector, img, {});
  auto tiled = detect_panorama(tiled_detector, img, {160, 64});
  ASSERT_TRUE(whole && tiled);
  EXPECT_EQ(whole_detector.calls, 1);
  EXPECT_EQ(tiled_detector.calls, 8);  // ceil(720 / (160 - 64))
  for (const int w : tiled_detector.widths) EXPECT_EQ(w, 160);
  ASSERT_EQ(tiled->size(), squares.size());
  ASSERT_EQ(whole->size(), squares.size());
  for (std::size_t i = 0; i < whole->size(); ++i) {
    EXPECT_EQ((*tiled)[i].box.x_min, (*whole)[i].box.x_min) << i;
    EXPECT_EQ((*tiled)[i].box.width, (*whole)[i].box.width) << i;
    EXPECT_EQ((*tiled)[i].mask_roi, (*whole)[i].mask_roi) << i;
    EXPECT_EQ(cv::countNonZero((*tiled)[i].mask), cv::countNonZero((*whole)[i].mask)) << i;
  }
}

TEST(PanoramaTilingTest, AnObjectAcrossTheSeamIsReportedOnceWithItsLargerPart) {
  // 40 columns wide: 30 at the right end, 10 at the left end of the strip.
  const cv::Mat img = strip_with_squares({{690, 10, 30, 20}, {0, 10, 10, 20}});
  RedRegionDetector detector;
  auto tiled = detect_panorama(detector, img, {200, 80});
  ASSERT_TRUE(tiled);
  ASSERT_EQ(tiled->size(), 1u);
  EXPECT_EQ((*tiled)[0].box.x_min, 690);
  EXPECT_EQ((*tiled)[0].box.width, 30);
  EXPECT_EQ((*tiled)[0].mask_roi, cv::Rect(690, 10, 30, 20));
  EXPECT_EQ(cv::countNonZero((*tiled)[0].mask), 30 * 20);
}

TEST(PanoramaTilingTest, AnObjectMostlyAfterTheSeamKeepsThatPart) {
  const cv::Mat img = strip_with_squares({{710, 10, 10, 20}, {0, 10, 30, 20}});
  RedRegionDetector detector;
  auto tiled = detect_panorama(detector, img, {200, 80});
  ASSERT_TRUE(tiled);
  ASSERT_EQ(tiled->size(), 1u);
  EXPECT_EQ((*tiled)[0].box.x_min, 0);
  EXPECT_EQ((*tiled)[0].box.width, 30);
  EXPECT_EQ((*tiled)[0].mask_roi, cv::Rect(0, 10, 30, 20));
}

TEST(PanoramaTilingTest, InvalidTilingAndImagesAreRejected) {
  RedRegionDetector detector;
  const cv::Mat img = strip_with_squares({});
  EXPECT_EQ(detect_panorama(detector, img, {100, 100}).error().code,
            DetectorError::kInvalidOptions);
  EXPECT_EQ(detect_panorama(detector, img, {-1, 0}).error().code, DetectorError::kInvalidOptions);
  EXPECT_EQ(detect_panorama(detector, cv::Mat(10, 10, CV_8UC1), {}).error().code,
            DetectorError::kInvalidInput);
  EXPECT_EQ(detector.calls, 0);
}

}  // namespace
}  // namespace vantage::perception
