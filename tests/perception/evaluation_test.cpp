#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/perception/evaluation.hpp>

namespace vantage::perception {
namespace {

Box3 cube(double x, double y, double z, double side = 1.0, double yaw = 0.0) {
  return {{x, y, z}, {side, side, side}, yaw};
}

FusedObject fused(const std::string& cls, const Box3& box, double confidence) {
  FusedObject o;
  o.class_name = cls;
  o.box = box;
  o.confidence = confidence;
  return o;
}

TEST(EvaluationTest, BoxIouOfAxisAlignedBoxes) {
  EXPECT_NEAR(box_iou(cube(0, 0, 0), cube(0, 0, 0)), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(box_iou(cube(0, 0, 0), cube(3, 0, 0)), 0.0);
  EXPECT_NEAR(box_iou(cube(0, 0, 0), cube(0.5, 0, 0)), 0.5 / 1.5, 1e-12);
  // Half the height overlaps and a quarter of the footprint: 1/8 of each cube.
  EXPECT_NEAR(box_iou(cube(0, 0, 0), cube(0.5, 0.5, 0.5)), 0.125 / 1.875, 1e-12);
  // A box inside another: the ratio of volumes.
  EXPECT_NEAR(box_iou(cube(0, 0, 0, 2.0), cube(0.2, 0.1, 0.0, 1.0)), 1.0 / 8.0, 1e-12);
}

TEST(EvaluationTest, BoxIouOfRotatedBoxesIsExact) {
  // A unit square and the same square turned 45 deg overlap in a regular octagon of area
  // 2 (sqrt 2 - 1).
  const double octagon = 2.0 * (std::sqrt(2.0) - 1.0);
  EXPECT_NEAR(box_iou(cube(0, 0, 0), cube(0, 0, 0, 1.0, std::numbers::pi / 4)),
              octagon / (2.0 - octagon), 1e-9);
  // Turning by 90 deg changes nothing for a square.
  EXPECT_NEAR(box_iou(cube(1, 2, 0), cube(1, 2, 0, 1.0, std::numbers::pi / 2)), 1.0, 1e-9);
}

TEST(EvaluationTest, PrecisionAndRecallOnAConstructedCase) {
  const std::vector<GroundTruthObject> truth = {
      {"a", "chair", cube(0, 0, 0)}, {"b", "tv", cube(5, 0, 0)}, {"c", "cup", cube(10, 0, 0)}};
  const std::vector<FusedObject> found = {
      fused("chair", cube(0.1, 0, 0), 0.9),  // matches a
      fused("tv", cube(5.2, 0.1, 0), 0.8),   // matches b
      fused("chair", cube(10, 0, 0), 0.7),   // right place, wrong class
      fused("chair", cube(20, 0, 0), 0.6)};  // nothing there
  const auto r = evaluate_objects(found, truth, EvaluationOptions());
  EXPECT_EQ(r.true_positives, 2u);
  EXPECT_EQ(r.false_positives, 2u);
  EXPECT_EQ(r.false_negatives, 1u);
  EXPECT_DOUBLE_EQ(r.precision, 0.5);
  EXPECT_DOUBLE_EQ(r.recall, 2.0 / 3.0);
  EXPECT_NEAR(r.f1, 2 * 0.5 * (2.0 / 3.0) / (0.5 + 2.0 / 3.0), 1e-12);
  EXPECT_EQ(r.unmatched_truth, (std::vector<std::size_t>{2}));
  EXPECT_EQ(r.unmatched_fused, (std::vector<std::size_t>{2, 3}));

  EvaluationOptions any_class;
  any_class.match_class = false;
  EXPECT_EQ(evaluate_objects(found, truth, any_class).true_positives, 3u);
}

TEST(EvaluationTest, MatchingIsOneToOneInConfidenceOrder) {
  const std::vector<GroundTruthObject> truth = {{"a", "chair", cube(0, 0, 0)}};
  const std::vector<FusedObject> found = {fused("chair", cube(0.3, 0, 0), 0.5),
                                          fused("chair", cube(0.05, 0, 0), 0.9)};
  const auto r = evaluate_objects(found, truth, EvaluationOptions());
  ASSERT_EQ(r.matches.size(), 1u);
  EXPECT_EQ(r.matches[0].fused, 1u);  // the more confident one, though both overlap enough
  EXPECT_EQ(r.false_positives, 1u);
}

TEST(EvaluationTest, IouThresholdIsInclusive) {
  // A unit cube inside a 2 x 2 x 1 box: IoU exactly 1/4.
  const std::vector<GroundTruthObject> truth = {{"a", "chair", {{0, 0, 0}, {2, 2, 1}, 0.0}}};
  EXPECT_DOUBLE_EQ(box_iou(truth[0].box, cube(0.5, 0.5, 0)), 0.25);
  EXPECT_EQ(evaluate_objects(std::vector{fused("chair", cube(0.5, 0.5, 0), 1.0)}, truth, {})
                .true_positives,
            1u);
  EXPECT_EQ(evaluate_objects(std::vector{fused("chair", cube(0.5, 0.5, 0.25), 1.0)}, truth, {})
                .true_positives,
            0u);
}

TEST(EvaluationTest, CenterMarginMatchesAThinObjectWhoseIouIsLow) {
  // A TV 8 cm thick, turned by 90 degrees, seen as a box three voxels thick around it.
  const Box3 tv{{14.45, -2.2, 1.05}, {0.08, 1.0, 0.6}, std::numbers::pi / 2};
  const Box3 seen{{14.4, -2.25, 1.1}, {1.1, 0.2, 0.9}, 0.0};
  const std::vector<GroundTruthObject> truth = {{"tv", "tv", tv}};
  ASSERT_LT(box_iou(seen, tv), 0.25);
  EXPECT_EQ(evaluate_objects(std::vector{fused("tv", seen, 1.0)}, truth, {}).true_positives, 0u);
  EvaluationOptions margin;
  margin.center_margin = 0.2;
  EXPECT_EQ(evaluate_objects(std::vector{fused("tv", seen, 1.0)}, truth, margin).true_positives,
            1u);
  // The grown box is taken in the object's own frame: 0.25 m behind the screen is outside.
  const Box3 behind{{14.45, -2.2 + 0.04 + 0.25, 1.05}, {0.1, 0.1, 0.1}, 0.0};
  EXPECT_FALSE(center_within(behind.center, tv, 0.2));
  EXPECT_EQ(evaluate_objects(std::vector{fused("tv", behind, 1.0)}, truth, margin).true_positives,
            0u);
  // The class still has to agree.
  EXPECT_EQ(evaluate_objects(std::vector{fused("chair", seen, 1.0)}, truth, margin).true_positives,
            0u);
}

TEST(EvaluationTest, EmptyInputsGiveZeroRatios) {
  const auto none = evaluate_objects({}, {}, EvaluationOptions());
  EXPECT_EQ(none.true_positives, 0u);
  EXPECT_DOUBLE_EQ(none.precision, 0.0);
  EXPECT_DOUBLE_EQ(none.recall, 0.0);
  const std::vector<GroundTruthObject> truth = {{"a", "chair", cube(0, 0, 0)}};
  const auto missed = evaluate_objects({}, truth, EvaluationOptions());
  EXPECT_EQ(missed.false_negatives, 1u);
  EXPECT_DOUBLE_EQ(missed.recall, 0.0);
}

}  // namespace
}  // namespace vantage::perception
