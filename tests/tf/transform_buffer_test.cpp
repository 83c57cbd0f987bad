#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>
#include <random>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vantage/tf/transform_buffer.hpp>

#include "tf_test_support.hpp"

namespace vantage::tf {
namespace {

using ::testing::HasSubstr;
using testing::isometry_near;
using testing::make_iso;
using testing::vector_near;

constexpr double kPi = std::numbers::pi;

TransformBufferOptions with_cache(Duration d) {
  TransformBufferOptions o;
  o.cache_duration = d;
  return o;
}

Time sec(double s) {
  return Time::from_seconds(s);
}

// map -> odom -> base_link (dynamic, at t = 1 s) -> laser (static), with numbers simple enough
// to compose by hand.
void add_robot_chain(TransformBuffer& buffer) {
  ASSERT_TRUE(buffer.set_transform("map", "odom", sec(1), make_iso(1, 0, 0, 0, 0, kPi / 2), false));
  ASSERT_TRUE(buffer.set_transform("odom", "base_link", sec(1), make_iso(2, 0, 0), false));
  ASSERT_TRUE(
      buffer.set_transform("base_link", "laser", sec(0), make_iso(0.5, 0, 0.2, 0, 0, kPi), true));
}

TEST(TransformBufferTest, ChainLookupMatchesHandComposedAnswer) {
  TransformBuffer buffer;
  add_robot_chain(buffer);
  auto map_T_laser = buffer.lookup("map", "laser", sec(1));
  ASSERT_TRUE(map_T_laser) << map_T_laser.error().message;
  // Laser origin: (0.5, 0, 0.2) in base_link, (2.5, 0, 0.2) in odom, rotated a quarter turn and
  // shifted by 1 in x: (1, 2.5, 0.2) in map; its yaw is 90 + 0 + 180 = 270 degrees.
  EXPECT_TRUE(isometry_near(*map_T_laser, make_iso(1, 2.5, 0.2, 0, 0, -kPi / 2)));
  // A return 1 m ahead of the laser lands 1 m further along -y of the map.
  EXPECT_TRUE(vector_near(*map_T_laser * Eigen::Vector3d(1, 0, 0), {1, 1.5, 0.2}));
}

TEST(TransformBufferTest, InverseDirectionGivesTheInverseTransform) {
  TransformBuffer buffer;
  add_robot_chain(buffer);
  auto laser_T_map = buffer.lookup("laser", "map", sec(1));
  ASSERT_TRUE(laser_T_map) << laser_T_map.error().message;
  EXPECT_TRUE(isometry_near(*laser_T_map, make_iso(1, 2.5, 0.2, 0, 0, -kPi / 2).inverse()));
  EXPECT_TRUE(vector_near(*laser_T_map * Eigen::Vector3d(1, 1.5, 0.2), {1, 0, 0}));
}

TEST(TransformBufferTest, LookupBetweenLeavesGoesThroughTheCommonAncestor) {
  TransformBuffer buffer;
  add_robot_chain(buffer);
  ASSERT_TRUE(
      buffer.set_transform("base_link", "camera_link", sec(0), make_iso(0.1, 0, 1.0), true));
  // REP 103 optical frame: z forward, x right, y down.
  ASSERT_TRUE(buffer.set_transform("camera_link", "camera_rgb_optical_frame", sec(0),
                                   make_iso(0, 0, 0, -kPi / 2, 0, -kPi / 2), true));
  auto laser_T_optical = buffer.lookup("laser", "camera_rgb_optical_frame", sec(1));
  ASSERT_TRUE(laser_T_optical) << laser_T_optical.error().message;
  // 2 m in front of the camera: (2.1, 0, 1.0) in base_link; the laser faces backwards from
  // (0.5, 0, 0.2), so the point is 1.6 m behind it and 0.8 m above.
  EXPECT_TRUE(vector_near(*laser_T_optical * Eigen::Vector3d(0, 0, 2), {-1.6, 0, 0.8}));
  // The optical y axis (down) is -z of the laser.
  EXPECT_TRUE(vector_near(laser_T_optical->linear() * Eigen::Vector3d::UnitY(), {0, 0, -1}));
}

TEST(TransformBufferTest, SameFrameIsIdentityAndUnknownSameFrameIsAnError) {
  TransformBuffer buffer;
  add_robot_chain(buffer);
  auto same = buffer.lookup("odom", "odom", sec(123));
  ASSERT_TRUE(same);
  EXPECT_TRUE(isometry_near(*same, Eigen::Isometry3d::Identity(), 0.0));
  auto unknown = buffer.lookup("nowhere", "nowhere", Time());
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().code, TfError::kUnknownFrame);
}

TEST(TransformBufferTest, InterpolatesTranslationLinearlyAndYawAtTheMidpoint) {
  TransformBuffer buffer;
  ASSERT_TRUE(buffer.set_transform("odom", "base_link", sec(0), make_iso(0, 0, 0), false));
  ASSERT_TRUE(
      buffer.set_transform("odom", "base_link", sec(2), make_iso(2, 4, 0, 0, 0, kPi / 2), false));
  auto mid = buffer.lookup_pose2("odom", "base_link", sec(1));
  ASSERT_TRUE(mid) << mid.error().message;
  EXPECT_NEAR(mid->x, 1.0, 1e-12);
  EXPECT_NEAR(mid->y, 2.0, 1e-12);
  EXPECT_NEAR(mid->yaw, kPi / 4, 1e-12);
  auto quarter = buffer.lookup_pose2("odom", "base_link", sec(0.5));
  ASSERT_TRUE(quarter);
  EXPECT_NEAR(quarter->x, 0.5, 1e-12);
  EXPECT_NEAR(quarter->y, 1.0, 1e-12);
  EXPECT_NEAR(quarter->yaw, kPi / 8, 1e-12);
}

TEST(TransformBufferTest, InterpolatesRotationAlongTheGeodesic) {
  // From a to b = a * Rot(axis, 1.2 rad): slerp at 1/4 is a * Rot(axis, 0.3 rad).
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, 3).normalized();
  const Eigen::Quaterniond a(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0, 1, 1).normalized()));
  const Eigen::Quaterniond b = a * Eigen::Quaterniond(Eigen::AngleAxisd(1.2, axis));
  Eigen::Isometry3d ta = Eigen::Isometry3d::Identity();
  ta.linear() = a.toRotationMatrix();
  Eigen::Isometry3d tb = Eigen::Isometry3d::Identity();
  tb.linear() = b.toRotationMatrix();
  TransformBuffer buffer;
  ASSERT_TRUE(buffer.set_transform("base_link", "pan_tilt", sec(10), ta, false));
  ASSERT_TRUE(buffer.set_transform("base_link", "pan_tilt", sec(14), tb, false));
  auto r = buffer.lookup("base_link", "pan_tilt", sec(11));
  ASSERT_TRUE(r) << r.error().message;
  const Eigen::Matrix3d expected =
      (a * Eigen::Quaterniond(Eigen::AngleAxisd(0.3, axis))).toRotationMatrix();
  EXPECT_LT((r->linear() - expected).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(TransformBufferTest, ExactSampleTimesReturnTheSamples) {
  TransformBuffer buffer;
  ASSERT_TRUE(buffer.set_transform("odom", "base_link", sec(1), make_iso(1, 0, 0), false));
  ASSERT_TRUE(
      buffer.set_transform("odom", "base_link", sec(2), make_iso(5, 0, 0, 0, 0, 1.0), false));
  EXPECT_TRUE(isometry_near(*buffer.lookup("odom", "base_link", sec(1)), make_iso(1, 0, 0), 1e-15));
  EXPECT_TRUE(isometry_near(*buffer.lookup("odom", "base_link", sec(2)),
                            make_iso(5, 0, 0, 0, 0, 1.0), 1e-15));
}

TEST(TransformBufferTest, TimeZeroUsesTheLatestTimeCommonToTheDynamicEdges) {
  TransformBuffer buffer;
  for (int t = 1; t <= 5; ++t) {
    ASSERT_TRUE(buffer.set_transform("map", "odom", sec(t), make_iso(t, 0, 0), false));
  }
  for (int t = 1; t <= 3; ++t) {
    ASSERT_TRUE(buffer.set_transform("odom", "base_link", sec(t), make_iso(0, t, 0), false));
  }
  ASSERT_TRUE(buffer.set_transform("base_link", "laser", sec(100), make_iso(0, 0, 1), true));
  auto latest = buffer.lookup_stamped("map", "laser", Time());
  ASSERT_TRUE(latest) << latest.error().message;
  EXPECT_EQ(latest->stamp, sec(3));
  EXPECT_EQ(latest->target_frame, "map");
  EXPECT_EQ(latest->source_frame, "laser");
  EXPECT_TRUE(vector_near(latest->transform.translation(), {3, 3, 1}));
  EXPECT_EQ(*buffer.latest_common_time("map", "laser"), sec(3));
  EXPECT_EQ(*buffer.latest_common_time("map", "odom"), sec(5));
  // Static edges only: any time, reported as Time().
  auto fixed = buffer.lookup_stamped("base_link", "laser", Time());
  ASSERT_TRUE(fixed);
  EXPECT_EQ(fixed->stamp, Time());
  EXPECT_EQ(*buffer.latest_common_time("laser", "base_link"), Time());
}

TEST(TransformBufferTest, StaticEdgeHoldsForAllTimeAndDynamicOnlyWithinItsData) {
  TransformBuffer buffer;
  add_robot_chain(buffer);
  for (Time t : {Time(1), sec(-50), sec(1e9)}) {
    auto r = buffer.lookup("base_link", "laser", t);
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_TRUE(isometry_near(*r, make_iso(0.5, 0, 0.2, 0, 0, kPi)));
  }
  EXPECT_FALSE(buffer.can_transform("odom", "base_link", sec(1.5)));
  EXPECT_TRUE(buffer.can_transform("odom", "base_link", sec(1)));
}

TEST(TransformBufferTest, StaticEdgeKeepsItsLatestValue) {
  TransformBuffer buffer;
  ASSERT_TRUE(buffer.set_transform("base_link", "laser", sec(5), make_iso(1, 0, 0), true));
  ASSERT_TRUE(buffer.set_transform("base_link", "laser", sec(2), make_iso(2, 0, 0), true));
  EXPECT_TRUE(isometry_near(*buffer.lookup("base_link", "laser", sec(3)), make_iso(2, 0, 0)));
}

TEST(TransformBufferTest, UnknownFrameIsReportedWithItsName) {
  TransformBuffer buffer;
  add_robot_chain(buffer);
  auto r = buffer.lookup("map", "sonar", sec(1));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, TfError::kUnknownFrame);
  EXPECT_THAT(r.error().message, HasSubstr("'sonar'"));
  EXPECT_THAT(r.error().message, HasSubstr("source"));
  std::string why;
  EXPECT_FALSE(buffer.can_transform("sonar", "map", sec(1), &why));
  EXPECT_THAT(why, HasSubstr("target frame 'sonar'"));
}

TEST(TransformBufferTest, FramesInTwoTreesAreNotConnected) {
  TransformBuffer buffer;
  add_robot_chain(buffer);
  ASSERT_TRUE(buffer.set_transform("world", "dock", sec(0), make_iso(0, 0, 0), true));
  auto r = buffer.lookup("laser", "dock", sec(1));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, TfError::kNotConnected);
  EXPECT_THAT(r.error().message, HasSubstr("'laser'"));
  EXPECT_THAT(r.error().message, HasSubstr("'dock'"));
  EXPECT_THAT(r.error().message, HasSubstr("rooted at 'map'"));
  EXPECT_THAT(r.error().message, HasSubstr("rooted at 'world'"));
}

TEST(TransformBufferTest, ExtrapolationIntoThePastSaysByHowMuch) {
  TransformBuffer buffer;
  ASSERT_TRUE(buffer.set_transform("odom", "base_link", sec(1), make_iso(0, 0, 0), false));
  ASSERT_TRUE(buffer.set_transform("odom", "base_link", sec(2), make_iso(1, 0, 0), false));
  auto r = buffer.lookup("odom", "base_link", sec(0.5));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, TfError::kExtrapolationPast);
  EXPECT_THAT(r.error().message, HasSubstr("0.500000000 s into the past"));
  EXPECT_THAT(r.error().message, HasSubstr("edge odom -> base_link has data from 1.000000000"));
}

TEST(TransformBufferTest, ExtrapolationIntoTheFutureNamesTheEdgeThatLags) {
  TransformBuffer buffer;
  for (int t = 1; t <= 5; ++t) {
    ASSERT_TRUE(buffer.set_transform("map", "odom", sec(t), make_iso(t, 0, 0), false));
  }
  ASSERT_TRUE(buffer.set_transform("odom", "base_link", sec(1), make_iso(0, 0, 0), false));
  ASSERT_TRUE(buffer.set_transform("odom", "base_link", sec(3), make_iso(0, 0, 0), false));
  auto r = buffer.lookup("map", "base_link", sec(3.25));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, TfError::kExtrapolationFuture);
  EXPECT_THAT(r.error().message, HasSubstr("0.250000000 s into the future"));
  EXPECT_THAT(r.error().message, HasSubstr("'map' <- 'base_link' at 3.250000000"));
  EXPECT_THAT(r.error().message, HasSubstr("edge odom -> base_link"));
}

TEST(TransformBufferTest, SingleDynamicSampleIsValidOnlyAtItsStamp) {
  TransformBuffer buffer;
  ASSERT_TRUE(buffer.set_transform("odom", "base_link", sec(4), make_iso(1, 0, 0), false));
  EXPECT_TRUE(buffer.can_transform("odom", "base_link", sec(4)));
  EXPECT_TRUE(buffer.can_transform("odom", "base_link", Time()));
  EXPECT_EQ(buffer.lookup("odom", "base_link", sec(3.9)).error().code, TfError::kExtrapolationPast);
  EXPECT_EQ(buffer.lookup("odom", "base_link", sec(4.1)).error().code,
            TfError::kExtrapolationFuture);
}

TEST(TransformBufferTest, SecondParentIsRejectedNamingBothParents) {
  TransformBuffer buffer;
  add_robot_chain(buffer);
  auto r = buffer.set_transform("odom", "laser", sec(1), make_iso(0, 0, 0), true, "rogue_node");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, TfError::kSecondParent);
  EXPECT_THAT(r.error().message, HasSubstr("'laser' already has parent 'base_link'"));
  EXPECT_THAT(r.error().message, HasSubstr("second parent 'odom' (authority 'rogue_node')"));
  EXPECT_EQ(*buffer.parent_of("laser"), "base_link");
  EXPECT_TRUE(isometry_near(*buffer.lookup("base_link", "laser", Time()),
                            make_iso(0.5, 0, 0.2, 0, 0, kPi)));
}

TEST(TransformBufferTest, EdgeThatClosesALoopIsRejected) {
  TransformBuffer buffer;
  add_robot_chain(buffer);
  auto r = buffer.set_transform("laser", "map", sec(1), make_iso(0, 0, 0), false);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, TfError::kLoop);
  EXPECT_THAT(r.error().message, HasSubstr("map -> odom -> base_link -> laser"));
  EXPECT_FALSE(buffer.parent_of("map").has_value());
  auto self = buffer.set_transform("odom", "odom", sec(1), make_iso(0, 0, 0), false);
  ASSERT_FALSE(self);
  EXPECT_EQ(self.error().code, TfError::kInvalidFrame);
}

TEST(TransformBufferTest, ChangingAnEdgeBetweenStaticAndDynamicIsRejected) {
  TransformBuffer buffer;
  add_robot_chain(buffer);
  auto r = buffer.set_transform("base_link", "laser", sec(1), make_iso(0, 0, 0), false);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, TfError::kStaticMismatch);
  EXPECT_THAT(r.error().message, HasSubstr("edge base_link -> laser is static"));
  auto d = buffer.set_transform("odom", "base_link", sec(1), make_iso(0, 0, 0), true);
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().code, TfError::kStaticMismatch);
}

TEST(TransformBufferTest, InvalidNamesAndValuesAreRejected) {
  TransformBuffer buffer;
  EXPECT_EQ(buffer.set_transform("", "a", sec(1), make_iso(0, 0, 0), false).error().code,
            TfError::kInvalidFrame);
  auto slash = buffer.set_transform("/map", "odom", sec(1), make_iso(0, 0, 0), false);
  EXPECT_EQ(slash.error().code, TfError::kInvalidFrame);
  EXPECT_THAT(slash.error().message, HasSubstr("'/map' starts with '/'"));
  Eigen::Isometry3d nan = make_iso(0, 0, 0);
  nan.translation().x() = std::nan("");
  auto n = buffer.set_transform("map", "odom", sec(1), nan, false);
  EXPECT_EQ(n.error().code, TfError::kInvalidTransform);
  EXPECT_THAT(n.error().message, HasSubstr("map -> odom"));
  Eigen::Isometry3d scaled = make_iso(0, 0, 0);
  scaled.linear() *= 1.01;
  EXPECT_EQ(buffer.set_transform("map", "odom", sec(1), scaled, false).error().code,
            TfError::kInvalidTransform);
  Eigen::Isometry3d mirrored = make_iso(0, 0, 0);
  mirrored.linear()(2, 2) = -1.0;
  EXPECT_EQ(buffer.set_transform("map", "odom", sec(1), mirrored, false).error().code,
            TfError::kInvalidTransform);
  EXPECT_TRUE(buffer.frames().empty());
  EXPECT_EQ(buffer.lookup("", "map", Time()).error().code, TfError::kInvalidFrame);
}

TEST(TransformBufferTest, OptionsAreValidated) {
  TransformBufferOptions bad;
  bad.cache_duration = Duration::zero();
  auto r = TransformBuffer::create(bad);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, TfError::kInvalidOptions);
  EXPECT_THAT(r.error().message, HasSubstr("cache_duration"));
  TransformBufferOptions tolerance;
  tolerance.rotation_tolerance = -1.0;
  EXPECT_EQ(TransformBuffer::create(tolerance).error().code, TfError::kInvalidOptions);
  auto ok = TransformBuffer::create(with_cache(std::chrono::seconds(3)));
  ASSERT_TRUE(ok);
  EXPECT_EQ((*ok)->options().cache_duration, std::chrono::seconds(3));
  EXPECT_EQ(TransformBuffer().options().cache_duration, std::chrono::seconds(10));
}

TEST(TransformBufferTest, HistoryIsPrunedByTheNewestStamp) {
  auto buffer = *TransformBuffer::create(with_cache(std::chrono::seconds(1)));
  for (double t : {0.0, 0.5, 1.0, 1.5, 2.0}) {
    ASSERT_TRUE(buffer->set_transform("odom", "base_link", sec(t), make_iso(t, 0, 0), false));
  }
  auto pruned = buffer->lookup("odom", "base_link", sec(0.9));
  ASSERT_FALSE(pruned);
  EXPECT_EQ(pruned.error().code, TfError::kExtrapolationPast);
  EXPECT_THAT(pruned.error().message, HasSubstr("0.100000000 s into the past"));
  EXPECT_TRUE(buffer->can_transform("odom", "base_link", sec(1.0)));
  auto old = buffer->set_transform("odom", "base_link", sec(0.8), make_iso(0, 0, 0), false);
  ASSERT_FALSE(old);
  EXPECT_EQ(old.error().code, TfError::kOldData);
  // Late but inside the window: inserted in order.
  ASSERT_TRUE(buffer->set_transform("odom", "base_link", sec(1.2), make_iso(7, 0, 0), false));
  EXPECT_TRUE(vector_near(buffer->lookup("odom", "base_link", sec(1.2))->translation(), {7, 0, 0}));
  EXPECT_TRUE(vector_near(buffer->lookup("odom", "base_link", sec(1.1))->translation(), {4, 0, 0}));
  EXPECT_THAT(buffer->all_frames_as_yaml(), HasSubstr("buffer_length: 1.000"));
  // Statics are never pruned.
  ASSERT_TRUE(buffer->set_transform("base_link", "laser", sec(0), make_iso(0, 0, 1), true));
  ASSERT_TRUE(buffer->set_transform("odom", "base_link", sec(100), make_iso(0, 0, 0), false));
  EXPECT_TRUE(buffer->can_transform("base_link", "laser", sec(100)));
  EXPECT_FALSE(buffer->can_transform("odom", "base_link", sec(2.0)));
}

TEST(TransformBufferTest, RepeatedStampReplacesTheSample) {
  TransformBuffer buffer;
  ASSERT_TRUE(buffer.set_transform("map", "odom", sec(1), make_iso(1, 0, 0), false));
  ASSERT_TRUE(buffer.set_transform("map", "odom", sec(2), make_iso(2, 0, 0), false));
  ASSERT_TRUE(buffer.set_transform("map", "odom", sec(1), make_iso(3, 0, 0), false));
  EXPECT_TRUE(vector_near(buffer.lookup("map", "odom", sec(1))->translation(), {3, 0, 0}));
  EXPECT_TRUE(vector_near(buffer.lookup("map", "odom", sec(1.5))->translation(), {2.5, 0, 0}));
}

TEST(TransformBufferTest, TimeTravelGoesThroughTheFixedFrame) {
  TransformBuffer buffer;
  ASSERT_TRUE(buffer.set_transform("odom", "base_link", sec(1), make_iso(1, 0, 0), false));
  ASSERT_TRUE(buffer.set_transform("odom", "base_link", sec(2), make_iso(3, 0, 0), false));
  ASSERT_TRUE(
      buffer.set_transform("base_link", "laser", sec(0), make_iso(0.5, 0, 0.2, 0, 0, kPi), true));
  // Where the laser was at t = 1, seen from base_link at t = 2: the robot moved 2 m forward.
  auto r = buffer.lookup("base_link", sec(2), "laser", sec(1), "odom");
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_TRUE(isometry_near(*r, make_iso(-1.5, 0, 0.2, 0, 0, kPi)));
  EXPECT_TRUE(buffer.can_transform("base_link", sec(2), "laser", sec(1), "odom"));
  std::string why;
  EXPECT_FALSE(buffer.can_transform("base_link", sec(2), "laser", sec(0.5), "odom", &why));
  EXPECT_THAT(why, HasSubstr("into the past"));
  EXPECT_EQ(buffer.lookup("base_link", sec(2), "laser", sec(1), "mars").error().code,
            TfError::kUnknownFrame);
}

TEST(TransformBufferTest, FramesAndDebugViewsListTheTree) {
  TransformBuffer buffer;
  add_robot_chain(buffer);
  EXPECT_EQ(buffer.frames(), (std::vector<std::string>{"base_link", "laser", "map", "odom"}));
  EXPECT_EQ(buffer.all_frames_as_string(),
            "Frame base_link exists with parent odom.\n"
            "Frame laser exists with parent base_link.\n"
            "Frame odom exists with parent map.\n");
  const std::string yaml = buffer.all_frames_as_yaml();
  EXPECT_THAT(yaml, HasSubstr("laser:\n  parent: 'base_link'\n  broadcaster: 'default_authority'\n"
                              "  rate: 10000.000\n"));
  EXPECT_THAT(yaml, HasSubstr("odom:\n  parent: 'map'\n"));
  EXPECT_TRUE(buffer.has_frame("map"));
  EXPECT_FALSE(buffer.has_frame("sonar"));
  EXPECT_FALSE(buffer.parent_of("map").has_value());
}

TEST(TransformBufferTest, ClearDropsDynamicEdgesAndKeepsStaticOnes) {
  TransformBuffer buffer;
  add_robot_chain(buffer);
  buffer.clear();
  EXPECT_EQ(buffer.lookup("map", "base_link", Time()).error().code, TfError::kNotConnected);
  EXPECT_TRUE(buffer.can_transform("base_link", "laser", Time()));
  EXPECT_TRUE(buffer.has_frame("odom"));
  // After a clear (e.g. time jumped back) the robot may be re-attached, even at an older time.
  ASSERT_TRUE(buffer.set_transform("odom", "base_link", sec(0.1), make_iso(1, 0, 0), false));
  EXPECT_TRUE(buffer.can_transform("odom", "laser", sec(0.1)));
}

TEST(TransformBufferTest, SameInsertionsGiveBitIdenticalLookupsWhateverTheOrder) {
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> value(-3.0, 3.0);
  struct Sample {
    std::string parent, child;
    Time stamp;
    Eigen::Isometry3d transform;
  };
  std::vector<Sample> samples;
  const std::pair<const char*, const char*> edges[] = {{"map", "odom"}, {"odom", "base_link"}};
  for (int k = 0; k < 200; ++k) {
    for (const auto& [p, c] : edges) {
      samples.push_back(
          {p, c, Time(k * 20'000'000LL + (std::string(c) == "odom" ? 5'000'000 : 0)),
           make_iso(value(rng), value(rng), value(rng), value(rng), value(rng), value(rng))});
    }
  }
  TransformBuffer in_order;
  for (const auto& s : samples) {
    ASSERT_TRUE(in_order.set_transform(s.parent, s.child, s.stamp, s.transform, false));
  }
  std::shuffle(samples.begin(), samples.end(), rng);
  TransformBuffer shuffled_a;
  TransformBuffer shuffled_b;
  for (const auto& s : samples) {
    ASSERT_TRUE(shuffled_a.set_transform(s.parent, s.child, s.stamp, s.transform, false));
    ASSERT_TRUE(shuffled_b.set_transform(s.parent, s.child, s.stamp, s.transform, false));
  }
  std::uniform_int_distribution<std::int64_t> when(5'000'000, 199 * 20'000'000LL);
  for (int q = 0; q < 100; ++q) {
    const Time t(when(rng));
    auto a = in_order.lookup("map", "base_link", t);
    auto b = shuffled_a.lookup("map", "base_link", t);
    auto c = shuffled_b.lookup("map", "base_link", t);
    ASSERT_TRUE(a && b && c);
    EXPECT_TRUE(a->matrix() == b->matrix());
    EXPECT_TRUE(b->matrix() == c->matrix());
  }
}

TEST(TransformBufferTest, ConcurrentLookupsSeeConsistentSamplesWhileAWriterInserts) {
  TransformBuffer buffer;
  ASSERT_TRUE(buffer.set_transform("base_link", "laser", sec(0), make_iso(0, 0, 0), true));
  ASSERT_TRUE(buffer.set_transform("odom", "base_link", Time(1'000'000), make_iso(1, 0, 0), false));
  std::atomic<bool> go{false};
  std::atomic<bool> writing{true};
  std::atomic<int> failures{0};
  std::atomic<int> lookups{0};
  // Each sample at k ms has x = k: a Time() lookup must agree with its own resolved stamp.
  auto read = [&] {
    while (!go.load()) std::this_thread::yield();
    for (int i = 0; writing.load() || i < 100; ++i) {
      auto s = buffer.lookup_stamped("odom", "laser", Time());
      if (!s || std::abs(s->transform.translation().x() - s->stamp.seconds() * 1000.0) > 1e-6) {
        ++failures;
      }
      ++lookups;
    }
  };
  std::thread first(read);
  std::thread second(read);
  go = true;
  for (int k = 2; k <= 3000; ++k) {
    EXPECT_TRUE(
        buffer.set_transform("odom", "base_link", Time(k * 1'000'000LL), make_iso(k, 0, 0), false));
  }
  writing = false;
  first.join();
  second.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_GE(lookups.load(), 200);
  EXPECT_EQ(buffer.lookup_stamped("odom", "laser", Time())->stamp, Time(3'000'000'000LL));
}

TEST(TransformBufferTest, ErrorCodesHaveNames) {
  EXPECT_EQ(to_string(TfError::kExtrapolationPast), "extrapolation into the past");
  EXPECT_EQ(to_string(TfError::kSecondParent), "second parent");
  EXPECT_EQ(to_string(TfError::kLoop), "loop");
}

}  // namespace
}  // namespace vantage::tf
