#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/perception/sim_detector.hpp>

namespace vantage::perception {
namespace {

// A perfect view under the default options: every factor is 1.
ObjectInView perfect_view(int id = 0) {
  ObjectInView o;
  o.id = id;
  o.class_name = "chair";
  o.box = {100.0, 100.0, 80.0, 80.0};
  o.visible_fraction = 1.0;
  o.distance = 1.0;
  o.view_angle = 0.0;
  o.pixel_area = 6400.0;
  return o;
}

SimDetectorOptions no_false_positives() {
  SimDetectorOptions o;
  o.false_positives_per_frame = 0.0;
  return o;
}

// Detection frequency over `frames` frames of `copies` identical objects.
double detection_rate(const ObjectInView& object, std::uint64_t seed, int frames, int copies) {
  SimDetectorOptions options = no_false_positives();
  options.seed = seed;
  auto detector = SimDetector::create(options);
  EXPECT_TRUE(detector.has_value());
  std::vector<ObjectInView> objects(static_cast<std::size_t>(copies), object);
  for (int i = 0; i < copies; ++i) objects[static_cast<std::size_t>(i)].id = i;
  long hits = 0;
  for (int f = 0; f < frames; ++f) {
    DetectorFrame frame;
    frame.size = {640, 480};
    frame.ground_truth = objects;
    auto dets = detector->detect(frame);
    EXPECT_TRUE(dets.has_value());
    hits += static_cast<long>(dets->size());
  }
  return static_cast<double>(hits) / (static_cast<double>(frames) * copies);
}

TEST(SimDetectorTest, ProbabilityOfPerfectViewIsMaxProbability) {
  const SimDetectorOptions o;
  EXPECT_DOUBLE_EQ(detection_probability(perfect_view(), o), 0.95);
}

TEST(SimDetectorTest, ProbabilityFallsLinearlyWithDistance) {
  const SimDetectorOptions o;  // full up to 2.5 m, zero from 8 m
  ObjectInView v = perfect_view();
  v.distance = 2.5;
  EXPECT_DOUBLE_EQ(detection_probability(v, o), 0.95);
  v.distance = 5.25;
  EXPECT_NEAR(detection_probability(v, o), 0.95 * 0.5, 1e-12);
  v.distance = 6.625;
  EXPECT_NEAR(detection_probability(v, o), 0.95 * 0.25, 1e-12);
  v.distance = 8.0;
  EXPECT_DOUBLE_EQ(detection_probability(v, o), 0.0);
}

TEST(SimDetectorTest, ProbabilityFallsWithViewingAngleAndIsZeroFromBehind) {
  const SimDetectorOptions o;  // full up to 30 deg, zero from 80 deg
  ObjectInView v = perfect_view();
  v.view_angle = 55.0 * std::numbers::pi / 180.0;
  EXPECT_NEAR(detection_probability(v, o), 0.95 * 0.5, 1e-3);
  v.view_angle = std::numbers::pi;
  EXPECT_DOUBLE_EQ(detection_probability(v, o), 0.0);
  v.view_angle = std::numeric_limits<double>::quiet_NaN();  // no recognisable side
  EXPECT_DOUBLE_EQ(detection_probability(v, o), 0.95);
}

TEST(SimDetectorTest, ProbabilityRisesWithVisibleFractionAndLogPixelArea) {
  const SimDetectorOptions o;  // visible 0.2 .. 0.8, area 150 .. 2500 px (log)
  ObjectInView v = perfect_view();
  v.visible_fraction = 0.5;
  EXPECT_NEAR(detection_probability(v, o), 0.95 * 0.5, 1e-12);
  v.visible_fraction = 0.1;
  EXPECT_DOUBLE_EQ(detection_probability(v, o), 0.0);
  v = perfect_view();
  v.pixel_area = std::sqrt(150.0 * 2500.0);  // geometric midpoint
  EXPECT_NEAR(detection_probability(v, o), 0.95 * 0.5, 1e-12);
  v.pixel_area = 100.0;
  EXPECT_DOUBLE_EQ(detection_probability(v, o), 0.0);
}

TEST(SimDetectorTest, ProbabilityIsTheProductOfTheFactors) {
  const SimDetectorOptions o;
  ObjectInView v = perfect_view();
  v.distance = 5.25;                         // 0.5
  v.visible_fraction = 0.65;                 // 0.75
  v.pixel_area = std::sqrt(150.0 * 2500.0);  // 0.5
  EXPECT_NEAR(detection_probability(v, o), 0.95 * 0.5 * 0.75 * 0.5, 1e-12);
}

TEST(SimDetectorTest, DetectionFrequencyFollowsTheModel) {
  struct Case {
    ObjectInView object;
    std::uint64_t seed;
  };
  std::vector<Case> cases;
  cases.push_back({perfect_view(), 11});
  ObjectInView far = perfect_view();
  far.distance = 5.25;
  cases.push_back({far, 12});
  ObjectInView poor = perfect_view();
  poor.distance = 6.625;
  poor.visible_fraction = 0.5;
  cases.push_back({poor, 13});
  ObjectInView oblique = perfect_view();
  oblique.view_angle = 70.0 * std::numbers::pi / 180.0;
  cases.push_back({oblique, 14});
  ObjectInView behind = perfect_view();
  behind.view_angle = 2.0;
  cases.push_back({behind, 15});

  constexpr int kFrames = 1000;
  constexpr int kCopies = 20;
  constexpr double kTrials = static_cast<double>(kFrames) * kCopies;
  const SimDetectorOptions model;
  for (const Case& c : cases) {
    const double p = detection_probability(c.object, model);
    const double rate = detection_rate(c.object, c.seed, kFrames, kCopies);
    const double sigma = std::sqrt(p * (1.0 - p) / kTrials);
    EXPECT_NEAR(rate, p, 4.5 * sigma + 1e-12) << "p = " << p;
  }
}

TEST(SimDetectorTest, DetectionsCarryClassTruthIdAndModelScore) {
  auto detector = SimDetector::create(no_false_positives());
  ASSERT_TRUE(detector.has_value());
  ObjectInView v = perfect_view(7);
  v.class_name = "tv";
  DetectorFrame frame;
  frame.size = {640, 480};
  frame.ground_truth = std::span<const ObjectInView>(&v, 1);
  int seen = 0;
  for (int i = 0; i < 50; ++i) {
    auto dets = detector->detect(frame);
    ASSERT_TRUE(dets.has_value());
    for (const Detection& d : *dets) {
      ++seen;
      EXPECT_EQ(d.class_name, "tv");
      EXPECT_EQ(d.truth_id, 7);
      EXPECT_DOUBLE_EQ(d.score, 0.95);
      EXPECT_GT(box_iou(d.box, v.box), 0.6);
    }
  }
  EXPECT_GT(seen, 35);
}

TEST(SimDetectorTest, BoxJitterIsUnbiasedWithTheConfiguredSpread) {
  SimDetectorOptions o = no_false_positives();
  o.max_probability = 1.0;
  o.box_jitter = 0.1;
  auto detector = SimDetector::create(o);
  ASSERT_TRUE(detector.has_value());
  ObjectInView v = perfect_view();  // 80 px box, edge sigma 8 px
  DetectorFrame frame;
  frame.size = {640, 480};
  frame.ground_truth = std::span<const ObjectInView>(&v, 1);
  double sum = 0.0, sum_sq = 0.0;
  constexpr int kN = 4000;
  for (int i = 0; i < kN; ++i) {
    auto dets = detector->detect(frame);
    ASSERT_EQ(dets->size(), 1u);
    const double dx = (*dets)[0].box.x_min - v.box.x_min;
    sum += dx;
    sum_sq += dx * dx;
  }
  const double mean = sum / kN;
  const double sd = std::sqrt(sum_sq / kN - mean * mean);
  EXPECT_NEAR(mean, 0.0, 4.5 * 8.0 / std::sqrt(kN));
  EXPECT_NEAR(sd, 8.0, 0.5);
}

TEST(SimDetectorTest, FalsePositiveRateScalesWithImageArea) {
  SimDetectorOptions o;
  o.false_positives_per_frame = 0.5;
  o.seed = 21;
  auto detector = SimDetector::create(o);
  ASSERT_TRUE(detector.has_value());
  constexpr int kFrames = 4000;
  for (const auto& [size, mean] :
       {std::pair{cv::Size(640, 480), 0.5}, std::pair{cv::Size(1280, 960), 2.0}}) {
    long count = 0;
    for (int i = 0; i < kFrames; ++i) {
      DetectorFrame frame;
      frame.size = size;
      auto dets = detector->detect(frame);
      ASSERT_TRUE(dets.has_value());
      for (const Detection& d : *dets) {
        ++count;
        EXPECT_EQ(d.truth_id, -1);
        EXPECT_GE(d.box.x_min, 0.0);
        EXPECT_GE(d.box.y_min, 0.0);
        EXPECT_LE(d.box.x_max(), size.width + 1e-9);
        EXPECT_LE(d.box.y_max(), size.height + 1e-9);
        EXPECT_GE(d.score, o.fp_score_min);
        EXPECT_LE(d.score, o.fp_score_max);
        EXPECT_NE(std::find(o.false_positive_classes.begin(), o.false_positive_classes.end(),
                            d.class_name),
                  o.false_positive_classes.end());
      }
    }
    const double rate = static_cast<double>(count) / kFrames;
    EXPECT_NEAR(rate, mean, 4.5 * std::sqrt(mean / kFrames)) << size.width;
  }
}

TEST(SimDetectorTest, SameSeedGivesSameDetectionsDifferentSeedDiffers) {
  auto run = [](std::uint64_t seed) {
    SimDetectorOptions o;
    o.false_positives_per_frame = 1.0;
    o.seed = seed;
    auto detector = SimDetector::create(o);
    std::vector<ObjectInView> objects;
    for (int i = 0; i < 5; ++i) {
      ObjectInView v = perfect_view(i);
      v.distance = 2.0 + i;
      objects.push_back(v);
    }
    std::vector<double> trace;
    for (int f = 0; f < 30; ++f) {
      DetectorFrame frame;
      frame.size = {640, 480};
      frame.ground_truth = objects;
      const auto dets = detector->detect(frame);
      for (const Detection& d : *dets) {
        trace.push_back(d.box.x_min);
        trace.push_back(d.truth_id);
      }
    }
    return trace;
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));
}

TEST(SimDetectorTest, InvalidOptionsAndInputAreErrors) {
  SimDetectorOptions o;
  o.distance_full = 9.0;
  auto bad = SimDetector::create(o);
  ASSERT_FALSE(bad.has_value());
  EXPECT_EQ(bad.error().code, DetectorError::kInvalidOptions);
  EXPECT_NE(bad.error().message.find("distance_full"), std::string::npos);

  o = SimDetectorOptions();
  o.false_positive_classes.clear();
  EXPECT_FALSE(SimDetector::create(o).has_value());

  auto detector = SimDetector::create(SimDetectorOptions());
  ASSERT_TRUE(detector.has_value());
  auto no_size = detector->detect(DetectorFrame{});
  ASSERT_FALSE(no_size.has_value());
  EXPECT_EQ(no_size.error().code, DetectorError::kInvalidInput);
}

}  // namespace
}  // namespace vantage::perception
