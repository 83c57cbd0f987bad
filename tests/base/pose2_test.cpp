#include <gtest/gtest.h>

#include <numbers>

#include <vantage/base/pose2.hpp>

namespace vantage {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(AngleTest, NormalizeWrapsIntoHalfOpenInterval) {
  EXPECT_NEAR(normalize_angle(3 * kPi), -kPi, 1e-12);
  EXPECT_NEAR(normalize_angle(-kPi / 2 - 4 * kPi), -kPi / 2, 1e-12);
  EXPECT_NEAR(angle_diff(0.1, 2 * kPi - 0.1), 0.2, 1e-12);
}

TEST(Pose2Test, ComposeThenInverseIsIdentity) {
  const Pose2 a{1.0, 2.0, 0.7};
  const Pose2 b{-0.5, 0.3, -2.0};
  const Pose2 r = (a * b) * b.inverse();
  EXPECT_NEAR(r.x, a.x, 1e-12);
  EXPECT_NEAR(r.y, a.y, 1e-12);
  EXPECT_NEAR(r.yaw, a.yaw, 1e-12);
}

TEST(Pose2Test, TransformRotatesThenTranslates) {
  const Pose2 p{1.0, 0.0, kPi / 2};
  const Eigen::Vector2d q = p.transform({1.0, 0.0});
  EXPECT_NEAR(q.x(), 1.0, 1e-12);
  EXPECT_NEAR(q.y(), 1.0, 1e-12);
}

TEST(Pose2Test, IsometryRoundTrip) {
  const Pose2 p{0.4, -1.2, 2.5};
  const Pose2 q = Pose2::from_isometry3(p.to_isometry3());
  EXPECT_NEAR(q.x, p.x, 1e-12);
  EXPECT_NEAR(q.y, p.y, 1e-12);
  EXPECT_NEAR(q.yaw, p.yaw, 1e-12);
}

TEST(Pose2Test, RelativeMotionInBodyFrame) {
  const Pose2 from{1.0, 1.0, kPi / 2};
  const Pose2 to{1.0, 2.0, kPi / 2};
  const Pose2 d = relative(from, to);
  EXPECT_NEAR(d.x, 1.0, 1e-12);  // one metre straight ahead
  EXPECT_NEAR(d.y, 0.0, 1e-12);
  EXPECT_NEAR(d.yaw, 0.0, 1e-12);
}

}  // namespace
}  // namespace vantage
