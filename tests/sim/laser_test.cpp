#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>

#include <vantage/sim/laser.hpp>

#include "test_worlds.hpp"

namespace vantage::sim {
namespace {

// Distance from p along unit d to the inside of the box [x0, x1] x [y0, y1].
double to_box_boundary(Eigen::Vector2d p, Eigen::Vector2d d, double x0, double x1, double y0,
                       double y1) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double tx = d.x() > 0 ? (x1 - p.x()) / d.x() : (d.x() < 0 ? (x0 - p.x()) / d.x() : kInf);
  const double ty = d.y() > 0 ? (y1 - p.y()) / d.y() : (d.y() < 0 ? (y0 - p.y()) / d.y() : kInf);
  return std::min(tx, ty);
}

Laser make_laser(LaserOptions o = {}) {
  auto laser = Laser::create(std::move(o));
  EXPECT_TRUE(laser) << (laser ? "" : laser.error().message);
  return std::move(*laser);
}

TEST(LaserTest, HasTheUtm30lxGeometry) {
  const World world = testing::make_world(testing::room(10, 8));
  const PlanarScan scan = make_laser().exact_scan(world, {4, 3, 0}, Time(7));
  EXPECT_EQ(scan.ranges.size(), 1081u);
  EXPECT_NEAR(scan.angle_min, -135.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_NEAR(scan.angle(1080), 135.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_NEAR(scan.angle(540), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(scan.range_min, 0.023);
  EXPECT_DOUBLE_EQ(scan.range_max, 30.0);
  EXPECT_NEAR(scan.time_increment, 0.025 / 1440, 1e-15);
  EXPECT_EQ(scan.stamp, Time(7));
}

TEST(LaserTest, RangesMatchAnalyticWallDistances) {
  const World world = testing::make_world(testing::room(10, 8));
  const Pose2 base{4.0, 3.0, 0.4};
  const Laser laser = make_laser();
  const PlanarScan scan = laser.exact_scan(world, base, Time(0));
  const Pose2 sensor = base * laser.options().mount.planar();
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double a = sensor.yaw + scan.angle(i);
    const double expected =
        to_box_boundary(sensor.translation(), {std::cos(a), std::sin(a)}, 0.05, 9.95, 0.05, 7.95);
    ASSERT_NEAR(scan.ranges[i], expected, 2e-6) << "beam " << i;
  }
}

TEST(LaserTest, NoiseMatchesTheDataSheetAccuracy) {
  const World world = testing::make_world(testing::room(10, 8));
  const Laser laser = make_laser();
  const Pose2 base{4.0, 3.0, 0.4};
  const PlanarScan exact = laser.exact_scan(world, base, Time(0));
  std::mt19937_64 rng(11);
  double sum = 0, sum2 = 0, worst = 0;
  int n = 0;
  for (int k = 0; k < 20; ++k) {
    const PlanarScan noisy = laser.scan(world, base, Time(0), rng);
    for (std::size_t i = 0; i < exact.ranges.size(); ++i) {
      const double e = noisy.ranges[i] - exact.ranges[i];
      sum += e;
      sum2 += e * e;
      worst = std::max(worst, std::abs(e));
      ++n;
    }
  }
  const double mean = sum / n, stddev = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.001);
  EXPECT_NEAR(stddev, 0.010, 0.001);
  EXPECT_LE(worst, 0.030 + 1e-6);  // +-30 mm up to 10 m
}

TEST(LaserTest, NoReturnWithinRangeIsInfinity) {
  const World world = testing::make_world(testing::room(10, 8));
  LaserOptions o;
  o.range_max = 3.0;
  const Laser laser = make_laser(o);
  const Pose2 base{5.0, 4.0, 0.0};
  const PlanarScan scan = laser.exact_scan(world, base, Time(0));
  const Pose2 sensor = base * o.mount.planar();
  int infinite = 0;
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double a = sensor.yaw + scan.angle(i);
    const double d =
        to_box_boundary(sensor.translation(), {std::cos(a), std::sin(a)}, 0.05, 9.95, 0.05, 7.95);
    if (d > 3.0 + 1e-6) {
      EXPECT_TRUE(scan.is_no_return(i)) << i;
      ++infinite;
    } else if (d < 3.0 - 1e-6) {
      EXPECT_TRUE(scan.is_hit(i)) << i;
    }
  }
  EXPECT_GT(infinite, 100);
}

TEST(LaserTest, TooNearIsInvalid) {
  const World world = testing::make_world(testing::room(10, 8));
  LaserOptions o;
  o.mount = {0.0, 0.0, 0.2, 0.0};
  const PlanarScan scan = make_laser(o).exact_scan(world, {9.94, 4.0, 0.0}, Time(0));
  EXPECT_TRUE(std::isnan(scan.ranges[540]));  // 10 mm from the wall
}

TEST(LaserTest, ObjectsAreHitOnlyWhenTheyReachTheLaserPlane) {
  const SimObject low = testing::box("low", "", {7.0, 3.0, 0.0}, 0.4, 0.4, 0.1);
  const SimObject tall = testing::box("tall", "", {7.0, 5.0, 0.0}, 0.4, 0.4, 0.5);
  const SimObject high = testing::box("high", "", {7.0, 1.0, 0.0}, 0.4, 0.4, 0.5, 1.0);
  const World world = testing::make_world(testing::room(10, 8), {low, tall, high});
  LaserOptions o;
  o.mount = {0.0, 0.0, 0.2, 0.0};
  const Laser laser = make_laser(o);
  EXPECT_NEAR(laser.exact_scan(world, {4.0, 3.0, 0.0}, Time(0)).ranges[540], 9.95 - 4.0, 1e-6);
  EXPECT_NEAR(laser.exact_scan(world, {4.0, 5.0, 0.0}, Time(0)).ranges[540], 6.8 - 4.0, 1e-6);
  EXPECT_NEAR(laser.exact_scan(world, {4.0, 1.0, 0.0}, Time(0)).ranges[540], 9.95 - 4.0, 1e-6);
}

TEST(LaserTest, CylinderRangeIsAnalytic) {
  SimObject post = testing::box("post", "", {7.0, 4.0, 0.0}, 0.0, 0.0, 1.0);
  post.shape = Shape::kCylinder;
  post.radius = 0.3;
  const World world = testing::make_world(testing::room(10, 8), {post});
  LaserOptions o;
  o.mount = {0.0, 0.0, 0.2, 0.0};
  const PlanarScan scan = make_laser(o).exact_scan(world, {4.0, 4.2, 0.0}, Time(0));
  // The straight-ahead beam passes 0.2 m off the axis: it meets the circle at x = 7 - sqrt(0.05).
  EXPECT_NEAR(scan.ranges[540], 3.0 - std::sqrt(0.3 * 0.3 - 0.2 * 0.2), 1e-6);
}

TEST(LaserTest, InvalidOptionsAreRejected) {
  LaserOptions o;
  o.range_min = 40.0;
  auto laser = Laser::create(o);
  ASSERT_FALSE(laser);
  EXPECT_EQ(laser.error().code, SimError::kOption);
}

}  // namespace
}  // namespace vantage::sim
