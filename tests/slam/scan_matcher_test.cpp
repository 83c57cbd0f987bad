#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include <vantage/slam/scan_matcher.hpp>

#include "synthetic_world.hpp"

namespace vantage::slam {
namespace {

using testing::LaserSpec;
using testing::office_world;
using testing::simulate_scan;

constexpr double kResolution = 0.05;

PrepareOptions prepare_options() {
  PrepareOptions p;
  p.max_range = 19.99;
  p.max_urange = 19.99;
  return p;
}

/// A map of the office from exact scans at a few known poses.
TileMap office_map() {
  TileMap map(kResolution, {-5.0, -5.0}, {12.0, 8.0});
  const auto world = office_world();
  for (const Pose2& pose : {Pose2{0.0, -1.5, 0.0}, Pose2{2.5, 1.5, 1.2}, Pose2{1.0, 0.0, 2.8},
                            Pose2{3.0, -2.0, -1.0}}) {
    const PreparedScan s =
        prepare_scan(simulate_scan(world, pose, LaserSpec{}), {}, prepare_options());
    integrate_scan(map, s, pose);
  }
  return map;
}

MatcherOptions matcher_options() {
  MatcherOptions m;
  m.resolution = kResolution;
  return m;
}

TEST(PrepareScanTest, DropsInvalidAndOutOfRangeReadings) {
  PlanarScan scan;
  scan.angle_min = 0.0;
  scan.angle_increment = 0.1;
  scan.range_min = 0.2;
  scan.range_max = 10.0;
  scan.ranges = {1.0F, std::numeric_limits<float>::quiet_NaN(), 0.1F,
                 0.0F, std::numeric_limits<float>::infinity(),  9.0F,
                 5.0F};
  PrepareOptions o;
  o.max_range = 9.5;
  o.max_urange = 6.0;
  const PreparedScan p = prepare_scan(scan, Pose2{0.5, 0.0, 0.0}, o);
  ASSERT_EQ(p.rays.size(), 3u) << "NaN, short, zero and no-return readings are dropped";
  EXPECT_TRUE(p.rays[0].hit);
  EXPECT_FALSE(p.rays[1].hit) << "9 m is cropped at max_urange 6 m";
  EXPECT_NEAR((p.rays[1].end - p.origin).norm(), 6.0, 1e-9);
  ASSERT_EQ(p.match.size(), 2u) << "only beams within max_urange are matched";
  EXPECT_NEAR(p.match[0].end.x(), 1.5, 1e-9) << "end points are in the base frame";
}

TEST(IntegrateScanTest, RayClearsCellsAndHitsTheEndCell) {
  TileMap map(0.1, {0.0, 0.0}, {5.0, 5.0});
  PlanarScan scan;
  scan.angle_min = 0.0;
  scan.angle_increment = 0.01;
  scan.range_min = 0.0;
  scan.range_max = 10.0;
  scan.ranges = {2.03F};
  PrepareOptions o;
  o.max_range = 9.0;
  o.max_urange = 9.0;
  integrate_scan(map, prepare_scan(scan, {}, o), Pose2{0.55, 0.55, 0.0});
  // From x = 0.55 to 2.58 along y = 0.55: cells 5..24 free, cell 25 the hit.
  for (int x = 5; x < 25; ++x) {
    EXPECT_EQ(map.cell({x, 5}).visits, 1) << x;
    EXPECT_EQ(map.cell({x, 5}).hits, 0) << x;
  }
  EXPECT_EQ(map.cell({25, 5}).hits, 1);
  EXPECT_TRUE(map.occupied({25, 5}));
  EXPECT_NEAR(map.cell({25, 5}).mean_offset().x(), 0.3, 0.01) << "hit at 2.58 in cell [2.5, 2.6)";
  EXPECT_FALSE(map.cell({26, 5}).known());
  EXPECT_FALSE(map.cell({25, 6}).known());
}

TEST(IntegrateScanTest, CroppedRayLeavesNoHit) {
  TileMap map(0.1, {0.0, 0.0}, {5.0, 5.0});
  PlanarScan scan;
  scan.angle_min = 0.0;
  scan.angle_increment = 0.01;
  scan.range_max = 10.0;
  scan.ranges = {4.0F};
  PrepareOptions o;
  o.max_range = 9.0;
  o.max_urange = 1.0;
  integrate_scan(map, prepare_scan(scan, {}, o), Pose2{0.05, 0.05, 0.0});
  for (int x = 0; x < 20; ++x) EXPECT_FALSE(map.occupied({x, 0})) << x;
  EXPECT_TRUE(map.cell({5, 0}).known());
  EXPECT_FALSE(map.cell({11, 0}).known());
}

TEST(ScanMatcherTest, ScoreAndLikelihoodPeakAtTheTruePose) {
  const TileMap map = office_map();
  const ScanMatcher matcher(matcher_options());
  const Pose2 truth{1.7, -0.4, 0.3};
  const PreparedScan scan =
      prepare_scan(simulate_scan(office_world(), truth, LaserSpec{}), {}, prepare_options());
  const auto at_truth = matcher.evaluate(map, scan, truth);
  EXPECT_GT(at_truth.matched, static_cast<int>(0.9 * scan.match.size()));
  for (const Pose2& off : {Pose2{0.05, 0.0, 0.0}, Pose2{0.0, -0.05, 0.0}, Pose2{0.0, 0.0, 0.03}}) {
    const Pose2 p = truth * off;
    const auto e = matcher.evaluate(map, scan, p);
    EXPECT_LT(e.score, at_truth.score);
    EXPECT_LT(e.log_likelihood, at_truth.log_likelihood);
  }
}

TEST(ScanMatcherTest, HillClimbingRecoversAKnownOffset) {
  const TileMap map = office_map();
  const ScanMatcher matcher(matcher_options());
  std::mt19937_64 rng(7);
  LaserSpec noisy;
  noisy.noise = 0.01;
  const Pose2 truth{1.4, 0.6, -0.7};
  const PreparedScan scan =
      prepare_scan(simulate_scan(office_world(), truth, noisy, &rng), {}, prepare_options());
  for (const Pose2& start :
       {Pose2{1.52, 0.52, -0.66}, Pose2{1.31, 0.7, -0.75}, Pose2{1.45, 0.5, -0.62}}) {
    const ScanMatcher::Match m = matcher.optimize(map, scan, start);
    EXPECT_NEAR(m.pose.x, truth.x, 0.02);
    EXPECT_NEAR(m.pose.y, truth.y, 0.02);
    EXPECT_NEAR(angle_diff(m.pose.yaw, truth.yaw), 0.0, 0.01);
    EXPECT_GT(m.score, matcher.score(map, scan, start));
    EXPECT_GT(m.evaluations, 6);
  }
}

TEST(ScanMatcherTest, MountOffsetIsApplied) {
  // The same physical scan seen through a laser mounted 0.3 m ahead and rotated matches the
  // robot pose, not the laser pose.
  const TileMap map = office_map();
  const ScanMatcher matcher(matcher_options());
  const Pose2 robot{2.0, -1.0, 0.4};
  const Pose2 mount{0.3, 0.0, 0.2};
  const PreparedScan scan = prepare_scan(simulate_scan(office_world(), robot * mount, LaserSpec{}),
                                         mount, prepare_options());
  const ScanMatcher::Match m = matcher.optimize(map, scan, Pose2{2.04, -0.97, 0.43});
  EXPECT_NEAR(m.pose.x, robot.x, 0.02);
  EXPECT_NEAR(m.pose.y, robot.y, 0.02);
  EXPECT_NEAR(angle_diff(m.pose.yaw, robot.yaw), 0.0, 0.01);
}

TEST(ScanMatcherTest, EmptyMapScoresZero) {
  const TileMap empty(kResolution, {0.0, 0.0}, {1.0, 1.0});
  const ScanMatcher matcher(matcher_options());
  const PreparedScan scan = prepare_scan(
      simulate_scan(office_world(), Pose2{1.0, 0.0, 0.0}, LaserSpec{}), {}, prepare_options());
  const auto e = matcher.evaluate(empty, scan, Pose2{1.0, 0.0, 0.0});
  EXPECT_EQ(e.score, 0.0);
  EXPECT_EQ(e.matched, 0);
  EXPECT_NEAR(e.log_likelihood, -0.5 / 0.075 * static_cast<double>(scan.match.size()), 1e-6);
}

}  // namespace
}  // namespace vantage::slam
