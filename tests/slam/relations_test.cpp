#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <vantage/slam/relations.hpp>

namespace vantage::slam {
namespace {

// A straight drive along x at 0.5 m/s, one pose per second.
std::vector<TimedPose> straight_trajectory(int n) {
  std::vector<TimedPose> t;
  for (int i = 0; i < n; ++i) t.push_back({static_cast<double>(i), Pose2{0.5 * i, 0.0, 0.0}});
  return t;
}

TEST(RelationsTest, ParsesKummerlesFormat) {
  auto r = parse_relations(
      "# t1 t2 x y z roll pitch yaw\n"
      "976052905.167303 976052911.885496 -0.056990 -0.128430 0.0 0.0 0.0 -1.682210\n\n",
      "intel.relations");
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_EQ(r->size(), 1u);
  EXPECT_DOUBLE_EQ((*r)[0].t1, 976052905.167303);
  EXPECT_DOUBLE_EQ((*r)[0].delta.y, -0.128430);
  EXPECT_DOUBLE_EQ((*r)[0].delta.yaw, -1.682210);
  EXPECT_EQ((*r)[0].line, 2u);
}

TEST(RelationsTest, MalformedLinesNameTheLine) {
  auto short_line = parse_relations("1 2 0 0 0 0 0 0\n1 2 3\n", "r.txt");
  ASSERT_FALSE(short_line);
  EXPECT_EQ(short_line.error().code, RelationsError::kMalformed);
  EXPECT_NE(short_line.error().message.find("r.txt:2:"), std::string::npos);
  auto bad_number = parse_relations("1 2 0 0 0 0 0 zero\n", "r.txt");
  ASSERT_FALSE(bad_number);
  EXPECT_NE(bad_number.error().message.find("r.txt:1: field 8"), std::string::npos)
      << bad_number.error().message;
  EXPECT_FALSE(read_relations("/nonexistent.relations"));
}

TEST(RelationsTest, PerfectTrajectoryHasZeroError) {
  const auto traj = straight_trajectory(10);
  const std::vector<Relation> rel = {{100.0, 101.0, {0.5, 0.0, 0.0}, 1},
                                     {102.0, 107.0, {2.5, 0.0, 0.0}, 2}};
  RelationsOptions o;
  o.time_offset = 100.0;
  auto report = evaluate_relations(rel, traj, o);
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_EQ(report->relations_used, 2u);
  EXPECT_NEAR(report->trans_mean, 0.0, 1e-12);
  EXPECT_NEAR(report->rot_mean_deg, 0.0, 1e-12);
}

TEST(RelationsTest, ErrorsAreMeasuredInTheFrameOfTheFirstPose) {
  // The robot turned 90 degrees at t = 0: a relation of 1 m straight ahead is 1 m along +y in
  // the world. A trajectory that moved 1.1 m along +y has a 0.1 m error; one rotated by 2
  // degrees at the end has a 2 degree rotational error.
  const std::vector<TimedPose> traj = {
      {0.0, {5.0, 5.0, std::numbers::pi / 2}},
      {1.0, {5.0, 6.1, std::numbers::pi / 2}},
      {2.0, {5.0, 7.1, std::numbers::pi / 2 + 2.0 * std::numbers::pi / 180}}};
  const std::vector<Relation> rel = {{0.0, 1.0, {1.0, 0.0, 0.0}, 1},
                                     {1.0, 2.0, {1.0, 0.0, 0.0}, 2}};
  RelationsOptions o;
  o.time_offset = 0.0;
  auto report = evaluate_relations(rel, traj, o);
  ASSERT_TRUE(report);
  EXPECT_NEAR(report->trans_mean, 0.05, 1e-9);  // errors 0.1 and 0.0
  EXPECT_NEAR(report->trans_std, 0.05, 1e-9);
  EXPECT_NEAR(report->trans_max, 0.1, 1e-9);
  EXPECT_NEAR(report->rot_mean_deg, 1.0, 1e-9);  // errors 0 and 2 degrees
  EXPECT_NEAR(report->rot_max_deg, 2.0, 1e-9);
}

TEST(RelationsTest, EndsOutsideTheToleranceOrOnOnePoseAreNotUsed) {
  const auto traj = straight_trajectory(10);
  const std::vector<Relation> rel = {
      {100.004, 101.0, {0.5, 0.0, 0.0}, 1},  // within 6 ms
      {100.02, 101.0, {0.5, 0.0, 0.0}, 2},   // 20 ms off: unused
      {103.0, 103.004, {0.3, 0.0, 0.0}, 3},  // both ends on the pose at t = 3: unused
      {103.0, 150.0, {0.3, 0.0, 0.0}, 4},    // beyond the trajectory: unused
  };
  RelationsOptions o;
  o.time_offset = 100.0;
  o.tolerance = 0.006;
  auto report = evaluate_relations(rel, traj, o);
  ASSERT_TRUE(report);
  EXPECT_EQ(report->relations_total, 4u);
  EXPECT_EQ(report->relations_used, 1u);
  EXPECT_EQ(report->relations_same_pose, 1u);
}

TEST(RelationsTest, EstimatesTheTimeOffset) {
  // Relation timestamps = trajectory timestamps + 976052857.3372, rounded to 1 ms; plus
  // relations on times the trajectory does not have.
  std::vector<double> times;
  std::vector<Relation> rel;
  for (int i = 0; i < 200; ++i) times.push_back(1.3 * i + 0.01 * (i % 7));
  const double offset = 976052857.3372;
  for (int i = 0; i + 1 < 200; i += 2) {
    rel.push_back({std::round((times[i] + offset) * 1000) / 1000,
                   std::round((times[i + 1] + offset) * 1000) / 1000,
                   {},
                   0});
    rel.push_back({offset + 0.37 * i + 0.5, offset + 0.37 * i + 0.9, {}, 0});
  }
  const auto estimate = estimate_time_offset(rel, times, 0.006);
  ASSERT_TRUE(estimate);
  EXPECT_NEAR(*estimate, offset, 0.001);
  EXPECT_FALSE(estimate_time_offset({}, times, 0.006));
}

TEST(RelationsTest, NoOverlapIsAnError) {
  const auto traj = straight_trajectory(5);
  RelationsOptions o;
  o.time_offset = 0.0;
  auto report = evaluate_relations(std::vector<Relation>{{500.0, 501.0, {}, 1}}, traj, o);
  ASSERT_FALSE(report);
  EXPECT_EQ(report.error().code, RelationsError::kNoOverlap);
}

}  // namespace
}  // namespace vantage::slam
