#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include <vantage/convert/geometry.hpp>

#include "tf_test_support.hpp"

namespace vantage::tf {
namespace {

using testing::isometry_near;
using testing::make_iso;

constexpr double kPi = std::numbers::pi;

TEST(ConversionsTest, TransformMessageRoundTripsAnIsometry) {
  const Eigen::Isometry3d t = make_iso(1.5, -2.0, 0.25, 0.1, -0.4, 2.9);
  EXPECT_TRUE(isometry_near(convert::to_eigen(convert::to_transform_msg(t)), t, 1e-12));
  EXPECT_TRUE(isometry_near(convert::to_eigen(convert::to_pose_msg(t)), t, 1e-12));
}

TEST(ConversionsTest, QuaternionFieldsFollowTheMessageOrder) {
  const auto q = convert::yaw_to_quaternion_msg(kPi / 2);
  EXPECT_NEAR(q.x(), 0.0, 1e-15);
  EXPECT_NEAR(q.y(), 0.0, 1e-15);
  EXPECT_NEAR(q.z(), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(q.w(), std::sqrt(0.5), 1e-15);
  const Eigen::Quaterniond e = convert::to_eigen(q);
  EXPECT_DOUBLE_EQ(e.z(), q.z());
  EXPECT_DOUBLE_EQ(e.w(), q.w());
}

TEST(ConversionsTest, NonUnitQuaternionIsNormalisedIntoARotation) {
  geometry_msgs::msg::Transform m;
  m.rotation().z(3.0);
  m.rotation().w(3.0);
  m.translation().x(1.0);
  const Eigen::Isometry3d t = convert::to_eigen(m);
  EXPECT_TRUE(isometry_near(t, make_iso(1, 0, 0, 0, 0, kPi / 2), 1e-12));
}

TEST(ConversionsTest, DefaultQuaternionMessageIsIdentity) {
  EXPECT_TRUE(
      isometry_near(convert::to_eigen(geometry_msgs::msg::Pose()), Eigen::Isometry3d::Identity(), 0.0));
}

TEST(ConversionsTest, TimeMessageRoundTripsNanoseconds) {
  for (std::int64_t ns : {0LL, 1LL, 999'999'999LL, 1'700'000'000'123'456'789LL, -1'500'000'000LL}) {
    const auto m = convert::to_time_msg(Time(ns));
    EXPECT_LT(m.nanosec(), 1'000'000'000u);
    EXPECT_EQ(convert::from_msg(m), Time(ns));
  }
  const auto m = convert::to_time_msg(Time::from_seconds(12.25));
  EXPECT_EQ(m.sec(), 12);
  EXPECT_EQ(m.nanosec(), 250'000'000u);
}

TEST(ConversionsTest, PlanarPosesConvertBothWays) {
  const Pose2 p{1.0, -2.0, 2.5};
  const Pose2 back = convert::to_pose2(convert::to_pose_msg(p));
  EXPECT_NEAR(back.x, 1.0, 1e-12);
  EXPECT_NEAR(back.y, -2.0, 1e-12);
  EXPECT_NEAR(back.yaw, 2.5, 1e-12);
  const auto tm = convert::to_transform_msg(p);
  EXPECT_DOUBLE_EQ(tm.translation().z(), 0.0);
  EXPECT_NEAR(convert::to_pose2(tm).yaw, 2.5, 1e-12);
  EXPECT_TRUE(isometry_near(convert::to_eigen(tm), p.to_isometry3(), 1e-12));
}

TEST(ConversionsTest, TransformStampedCarriesFramesStampAndValue) {
  const auto m = convert::make_transform_stamped("odom", "base_link", Time::from_seconds(3.5),
                                        make_iso(1, 2, 3, 0, 0, 0.5));
  EXPECT_EQ(m.header().frame_id(), "odom");
  EXPECT_EQ(m.child_frame_id(), "base_link");
  EXPECT_EQ(m.header().stamp().sec(), 3);
  EXPECT_EQ(m.header().stamp().nanosec(), 500'000'000u);
  EXPECT_DOUBLE_EQ(m.transform().translation().y(), 2.0);
  EXPECT_NEAR(convert::to_pose2(m.transform()).yaw, 0.5, 1e-12);
}

}  // namespace
}  // namespace vantage::tf
