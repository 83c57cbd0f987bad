#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <vantage/perception/saliency.hpp>

namespace vantage::perception {
namespace {

// A plain grey background with slight seeded noise (a camera image is never perfectly flat).
cv::Mat plain_background(cv::Size size, std::uint64_t seed) {
  cv::Mat img(size, CV_8UC3, cv::Scalar(128, 128, 128));
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> noise(-3, 3);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      auto& px = img.at<cv::Vec3b>(y, x);
      const int n = noise(rng);
      for (int c = 0; c < 3; ++c) px[c] = static_cast<std::uint8_t>(128 + n);
    }
  }
  return img;
}

// A cone of saliency: peak at `centre`, falling linearly to 0 at `radius`.
void add_cone(cv::Mat& sal, cv::Point centre, double radius, double peak) {
  for (int y = 0; y < sal.rows; ++y) {
    for (int x = 0; x < sal.cols; ++x) {
      const double r = std::hypot(x - centre.x, y - centre.y);
      const double v = peak * std::max(0.0, 1.0 - r / radius);
      auto& px = sal.at<std::uint8_t>(y, x);
      px = static_cast<std::uint8_t>(std::max<double>(px, std::round(v)));
    }
  }
}

// Brute-force oracle: pixels of a single cone with value >= fraction * peak.
int cone_pixels_at_least(const cv::Mat& sal, double threshold) {
  int n = 0;
  for (int y = 0; y < sal.rows; ++y) {
    for (int x = 0; x < sal.cols; ++x) n += sal.at<std::uint8_t>(y, x) >= threshold ? 1 : 0;
  }
  return n;
}

double mask_fraction_inside(const Detection& d, const cv::Rect& object) {
  int inside = 0, total = 0;
  for (int y = 0; y < d.mask.rows; ++y) {
    for (int x = 0; x < d.mask.cols; ++x) {
      if (d.mask.at<std::uint8_t>(y, x) == 0) continue;
      ++total;
      inside += object.contains(cv::Point(x, y) + d.mask_roi.tl()) ? 1 : 0;
    }
  }
  return total > 0 ? static_cast<double>(inside) / total : 0.0;
}

TEST(SaliencyTest, MapIsNormalisedAndPeaksOnAColouredObject) {
  cv::Mat img = plain_background({320, 240}, 1);
  const cv::Rect object(200, 90, 40, 40);
  cv::rectangle(img, object, cv::Scalar(220, 30, 30), cv::FILLED);  // red in RGB order
  const cv::Mat sal = compute_saliency_map(img, SaliencyOptions());
  ASSERT_EQ(sal.type(), CV_32FC1);
  ASSERT_EQ(sal.size(), img.size());
  double lo = 0, hi = 0;
  cv::Point peak;
  cv::minMaxLoc(sal, &lo, &hi, nullptr, &peak);
  EXPECT_NEAR(lo, 0.0, 1e-6);
  EXPECT_NEAR(hi, 1.0, 1e-6);
  cv::Rect near_object = object;
  near_object -= cv::Point(8, 8);
  near_object += cv::Size(16, 16);
  EXPECT_TRUE(near_object.contains(peak)) << peak;
  EXPECT_GT(cv::mean(sal(object))[0], 4.0 * cv::mean(sal(cv::Rect(10, 10, 60, 60)))[0]);
}

TEST(SaliencyTest, MaxFusionAlsoPeaksOnTheObject) {
  cv::Mat img = plain_background({320, 240}, 5);
  const cv::Rect object(60, 120, 30, 30);
  cv::rectangle(img, object, cv::Scalar(30, 40, 230), cv::FILLED);  // blue
  SaliencyOptions options;
  options.fusion = SaliencyFusion::kMax;
  const cv::Mat sal = compute_saliency_map(img, options);
  cv::Point peak;
  cv::minMaxLoc(sal, nullptr, nullptr, nullptr, &peak);
  cv::Rect near_object = object;
  near_object -= cv::Point(8, 8);
  near_object += cv::Size(16, 16);
  EXPECT_TRUE(near_object.contains(peak)) << peak;
}

TEST(SaliencyTest, FindsAColouredObjectOnAPlainBackground) {
  cv::Mat img = plain_background({320, 240}, 2);
  const cv::Rect object(200, 90, 40, 40);
  cv::rectangle(img, object, cv::Scalar(220, 30, 30), cv::FILLED);
  auto detector = SaliencyDetector::create(SaliencyOptions());
  ASSERT_TRUE(detector.has_value());
  DetectorFrame frame;
  frame.rgb = img;
  auto dets = detector->detect(frame);
  ASSERT_TRUE(dets.has_value());
  ASSERT_FALSE(dets->empty());
  const Detection& best = dets->front();
  EXPECT_EQ(best.class_name, "object");
  EXPECT_GE(best.score, 120.0 / 255.0);
  EXPECT_GT(box_iou(best.box, PixelBox::from_rect(object)), 0.7);
  ASSERT_TRUE(best.has_mask());
  EXPECT_EQ(best.mask.size(), best.mask_roi.size());
  EXPECT_GT(mask_fraction_inside(best, object), 0.9);
  // Every detection is the object: the background is not salient.
  for (const Detection& d : *dets) {
    EXPECT_GT(box_iou(d.box, PixelBox::from_rect(object)), 0.5);
  }
}

TEST(SaliencyTest, FindsNothingOnABlankImage) {
  const cv::Mat blank(240, 320, CV_8UC3, cv::Scalar(90, 140, 200));
  const SaliencyOptions options;
  EXPECT_EQ(cv::countNonZero(compute_saliency_map(blank, options)), 0);
  auto detector = SaliencyDetector::create(options);
  DetectorFrame frame;
  frame.rgb = blank;
  auto dets = detector->detect(frame);
  ASSERT_TRUE(dets.has_value());
  EXPECT_TRUE(dets->empty());
}

TEST(SaliencyTest, FindsNothingOnAPlainImageWithSensorNoise) {
  cv::Mat noisy(240, 320, CV_8UC3);
  std::mt19937_64 rng(4);
  std::normal_distribution<double> noise(0.0, 5.0);
  for (int y = 0; y < noisy.rows; ++y) {
    for (int x = 0; x < noisy.cols; ++x) {
      auto& px = noisy.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) px[c] = cv::saturate_cast<std::uint8_t>(128.0 + noise(rng));
    }
  }
  auto detector = SaliencyDetector::create(SaliencyOptions());
  DetectorFrame frame;
  frame.rgb = noisy;
  auto dets = detector->detect(frame);
  ASSERT_TRUE(dets.has_value());
  EXPECT_TRUE(dets->empty());
}

TEST(SaliencyTest, FindsEachObjectOfAPanoramaAtInputResolution) {
  cv::Mat pano = plain_background({1440, 240}, 3);
  const cv::Rect left(150, 100, 50, 60), right(1100, 80, 40, 40);
  cv::rectangle(pano, left, cv::Scalar(30, 60, 220), cv::FILLED);   // blue
  cv::rectangle(pano, right, cv::Scalar(40, 200, 40), cv::FILLED);  // green
  SaliencyOptions options;
  options.image_scale = 0.5;
  auto detector = SaliencyDetector::create(options);
  ASSERT_TRUE(detector.has_value());
  DetectorFrame frame;
  frame.rgb = pano;
  auto dets = detector->detect(frame);
  ASSERT_TRUE(dets.has_value());
  bool found_left = false, found_right = false;
  for (const Detection& d : *dets) {
    found_left = found_left || box_iou(d.box, PixelBox::from_rect(left)) > 0.6;
    found_right = found_right || box_iou(d.box, PixelBox::from_rect(right)) > 0.6;
    EXPECT_EQ(d.mask.size(), d.mask_roi.size());
  }
  EXPECT_TRUE(found_left);
  EXPECT_TRUE(found_right);
}

TEST(SaliencyTest, BlobsGrowToTheFractionOfTheSeedAndKeepTheBetterOfDuplicates) {
  cv::Mat sal = cv::Mat::zeros(200, 300, CV_8UC1);
  add_cone(sal, {80, 100}, 40.0, 255.0);
  const SaliencyOptions options;
  const auto blobs = find_salient_blobs(sal, options);
  ASSERT_EQ(blobs.size(), 1u);  // the 60% and 70% blobs of one cone overlap by IoU > 0.5
  const SalientBlob& b = blobs[0];
  EXPECT_EQ(b.seed, cv::Point(80, 100));
  // Of the two, the 60% blob has the higher mean * sqrt(area) on a cone.
  EXPECT_DOUBLE_EQ(b.growth_threshold, 0.6);
  EXPECT_EQ(b.area, cone_pixels_at_least(sal, 0.6 * 255.0));
  EXPECT_EQ(cv::countNonZero(b.mask), b.area);
  EXPECT_NEAR(b.score, b.mean_saliency * std::sqrt(b.area), 1e-9);
  EXPECT_GE(b.mean_saliency, 120.0);
}

TEST(SaliencyTest, EveryLocalMaximumSeedsABlobAndWeakRegionsAreDropped) {
  cv::Mat sal = cv::Mat::zeros(200, 400, CV_8UC1);
  add_cone(sal, {70, 100}, 40.0, 255.0);
  add_cone(sal, {220, 100}, 30.0, 200.0);
  add_cone(sal, {340, 100}, 30.0, 140.0);  // blob mean < 120 at both thresholds
  const auto blobs = find_salient_blobs(sal, SaliencyOptions());
  ASSERT_EQ(blobs.size(), 2u);
  std::vector<cv::Point> seeds = {blobs[0].seed, blobs[1].seed};
  EXPECT_NE(std::find(seeds.begin(), seeds.end(), cv::Point(70, 100)), seeds.end());
  EXPECT_NE(std::find(seeds.begin(), seeds.end(), cv::Point(220, 100)), seeds.end());
  EXPECT_GE(blobs[0].score, blobs[1].score);
  for (const SalientBlob& b : blobs) EXPECT_GE(b.mean_saliency, 120.0);
}

TEST(SaliencyTest, CandidateIsTheUnionOfSegmentsAtLeastThirtyPercentInsideTheBlob) {
  // Segments: 0 background, 1 fully inside the blob, 2 with 40% inside, 3 with 20% inside.
  cv::Mat segments(100, 100, CV_32SC1, cv::Scalar(0));
  segments(cv::Rect(40, 40, 20, 20)).setTo(1);
  segments(cv::Rect(60, 40, 10, 20)).setTo(2);  // blob covers x 60..63: 4 of 10 columns
  segments(cv::Rect(20, 40, 20, 20)).setTo(3);  // blob covers x 36..39: 4 of 20 columns
  SalientBlob blob;
  blob.roi = cv::Rect(36, 40, 28, 20);
  blob.mask = cv::Mat(blob.roi.size(), CV_8UC1, cv::Scalar(255));
  blob.area = blob.roi.area();
  const auto candidates = object_candidates({blob}, segments, SaliencyOptions());
  ASSERT_EQ(candidates.size(), 1u);
  const ObjectCandidate& c = candidates[0];
  EXPECT_EQ(c.segments, (std::vector<int>{1, 2}));
  EXPECT_EQ(c.roi, cv::Rect(40, 40, 30, 20));
  EXPECT_EQ(cv::countNonZero(c.mask), 20 * 20 + 10 * 20);
  EXPECT_DOUBLE_EQ(c.overlap_threshold, 0.3);
}

TEST(SaliencyTest, CandidateThresholdFallsBackToAQuarterAndNoFurther) {
  cv::Mat segments(100, 100, CV_32SC1, cv::Scalar(0));
  segments(cv::Rect(20, 20, 40, 10)).setTo(1);  // the blob covers 11 of 40 columns: 27.5%
  SalientBlob near_blob;
  near_blob.roi = cv::Rect(20, 20, 11, 10);
  near_blob.mask = cv::Mat(near_blob.roi.size(), CV_8UC1, cv::Scalar(255));
  auto candidates = object_candidates({near_blob}, segments, SaliencyOptions());
  ASSERT_EQ(candidates.size(), 1u);
  EXPECT_EQ(candidates[0].segments, (std::vector<int>{1}));
  EXPECT_NEAR(candidates[0].overlap_threshold, 0.275, 1e-9);

  SalientBlob weak_blob;  // 8 of 40 columns: 20%, below the 25% floor
  weak_blob.roi = cv::Rect(20, 20, 8, 10);
  weak_blob.mask = cv::Mat(weak_blob.roi.size(), CV_8UC1, cv::Scalar(255));
  candidates = object_candidates({weak_blob}, segments, SaliencyOptions());
  EXPECT_TRUE(candidates.empty());
}

TEST(SaliencyTest, MaskIouCountsPixels) {
  const cv::Mat a(10, 10, CV_8UC1, cv::Scalar(255));
  const cv::Mat b(10, 10, CV_8UC1, cv::Scalar(255));
  EXPECT_DOUBLE_EQ(mask_iou({0, 0, 10, 10}, a, {5, 0, 10, 10}, b), 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(mask_iou({0, 0, 10, 10}, a, {20, 0, 10, 10}, b), 0.0);
}

TEST(SaliencyTest, InvalidOptionsAndInputAreErrors) {
  SaliencyOptions o;
  o.surround_sigma = 2.0;
  auto bad = SaliencyDetector::create(o);
  ASSERT_FALSE(bad.has_value());
  EXPECT_EQ(bad.error().code, DetectorError::kInvalidOptions);
  o = SaliencyOptions();
  o.growth_thresholds = {0.6, 1.5};
  EXPECT_FALSE(SaliencyDetector::create(o).has_value());

  auto detector = SaliencyDetector::create(SaliencyOptions());
  DetectorFrame grey;
  grey.rgb = cv::Mat(10, 10, CV_8UC1, cv::Scalar(0));
  auto result = detector->detect(grey);
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, DetectorError::kInvalidInput);
}

}  // namespace
}  // namespace vantage::perception
