#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <vantage/slam/carmen_log.hpp>

namespace vantage::slam {
namespace {

CarmenResult<CarmenLog> parse(const std::string& text) {
  std::istringstream in(text);
  return parse_carmen_log(in, "test.log");
}

std::string flaser(int n, double range, const Pose2& laser, const Pose2& robot, double t) {
  std::string line = fmt::format("FLASER {}", n);
  for (int i = 0; i < n; ++i) line += fmt::format(" {}", range);
  line += fmt::format(" {} {} {} {} {} {} {} host {}\n", laser.x, laser.y, laser.yaw, robot.x,
                      robot.y, robot.yaw, t, t);
  return line;
}

std::string odom(const Pose2& p, double t) {
  return fmt::format("ODOM {:.9f} {:.9f} {:.9f} 0 0 0 {} host {}\n", p.x, p.y, p.yaw, t, t);
}

TEST(CarmenLogTest, ReadsMessagesInOrderAndSkipsOthers) {
  const std::string text =
      "# a comment\n"
      "PARAM robot_front_laser_max 81.83 0 host 0\n" +
      odom({1.0, 2.0, 0.5}, 10.0) + "NEFF 15\n" +
      flaser(180, 1.5, {1.0, 2.0, 0.5}, {1.0, 2.0, 0.5}, 10.0) + "RAWLASER1 whatever\n\n";
  auto log = parse(text);
  ASSERT_TRUE(log) << log.error().message;
  ASSERT_EQ(log->messages.size(), 2u);
  EXPECT_EQ(log->odometry_count, 1u);
  EXPECT_EQ(log->laser_count, 1u);
  EXPECT_EQ(log->lines, 7u);
  EXPECT_EQ(log->skipped_lines, 5u);
  EXPECT_EQ(log->skipped_types.at("NEFF"), 1u);
  EXPECT_EQ(log->params.at("robot_front_laser_max"), "81.83");
  EXPECT_TRUE(written_by_gmapping(*log));
  const auto& o = std::get<CarmenOdometry>(log->messages[0]);
  EXPECT_EQ(o.line, 3u);
  EXPECT_DOUBLE_EQ(o.pose.y, 2.0);
  EXPECT_DOUBLE_EQ(o.timestamp, 10.0);
  const auto& l = std::get<CarmenLaser>(log->messages[1]);
  EXPECT_EQ(l.line, 5u);
  EXPECT_EQ(l.scan.ranges.size(), 180u);
  EXPECT_FLOAT_EQ(l.scan.ranges[17], 1.5F);
}

TEST(CarmenLogTest, FlaserGeometryIsCarmensGuess) {
  for (const auto& [n, increment] :
       {std::pair{180, 1.0}, std::pair{181, 1.0}, std::pair{361, 0.5}, std::pair{401, 0.25}}) {
    auto log = parse(flaser(n, 2.0, {}, {}, 1.0));
    ASSERT_TRUE(log) << log.error().message;
    const auto& scan = std::get<CarmenLaser>(log->messages[0]).scan;
    EXPECT_NEAR(scan.angle_min, -std::numbers::pi / 2, 1e-12) << n;
    EXPECT_NEAR(scan.angle_increment, increment * std::numbers::pi / 180.0, 1e-12) << n;
    EXPECT_DOUBLE_EQ(scan.range_max, 80.0);
  }
}

TEST(CarmenLogTest, MaximumRangeReadingsBecomeNoReturn) {
  auto log = parse(flaser(3, 81.83, {}, {}, 1.0));
  ASSERT_TRUE(log);
  const auto& scan = std::get<CarmenLaser>(log->messages[0]).scan;
  EXPECT_TRUE(scan.is_no_return(0));
  EXPECT_FALSE(scan.is_hit(0));
}

TEST(CarmenLogTest, ReadsRobotLaser1) {
  const std::string line =
      "ROBOTLASER1 0 -1.5 3.0 0.75 30.0 0.01 0 5 1 2 3 4 31 0 "
      "1.2 0.0 0.1 1.0 0.0 0.1 0.3 0.02 0.5 0.5 0 12.5 host 12.5\n";
  auto log = parse(line);
  ASSERT_TRUE(log) << log.error().message;
  const auto& l = std::get<CarmenLaser>(log->messages[0]);
  EXPECT_EQ(l.kind, CarmenLaser::Kind::kRobotLaser1);
  EXPECT_DOUBLE_EQ(l.scan.angle_min, -1.5);
  EXPECT_DOUBLE_EQ(l.scan.angle_increment, 0.75);
  EXPECT_DOUBLE_EQ(l.scan.range_max, 30.0);
  ASSERT_EQ(l.scan.ranges.size(), 5u);
  EXPECT_TRUE(l.scan.is_no_return(4));
  EXPECT_DOUBLE_EQ(l.laser_pose.x, 1.2);
  EXPECT_DOUBLE_EQ(l.robot_pose.x, 1.0);
  EXPECT_DOUBLE_EQ(l.timestamp, 12.5);
}

void expect_malformed(const std::string& text, const std::string& where, const std::string& what) {
  auto log = parse(text);
  ASSERT_FALSE(log) << "accepted: " << text;
  EXPECT_EQ(log.error().code, CarmenError::kMalformed);
  EXPECT_NE(log.error().message.find(where), std::string::npos) << log.error().message;
  EXPECT_NE(log.error().message.find(what), std::string::npos) << log.error().message;
}

TEST(CarmenLogTest, MalformedLinesNameFileAndLine) {
  const std::string good = odom({}, 1.0);
  expect_malformed(good + good + "ODOM 1 2 x 0 0 0 3 host 3\n", "test.log:3:", "not a number: 'x'");
  expect_malformed(good + "ODOM 1 2 3 0 0\n", "test.log:2:", "ends after");
  expect_malformed("ODOM 1 2 3 0 0 0 4 host 4 surplus\n", "test.log:1:", "unexpected");
  expect_malformed(good + "FLASER 4 1 2 3\n", "test.log:2:", "range readings");
  expect_malformed("\n\nFLASER -2 1 2\n", "test.log:3:", "count");
  expect_malformed("FLASER 2 1 1 0 0 0 0 0 0\n", "test.log:1:", "ipc_timestamp");
  expect_malformed("ROBOTLASER1 0 -1.5 3.0 0.75 30.0 0.01 0 2 1 2\n",
                   "test.log:1:", "num_remissions");
}

TEST(CarmenLogTest, MissingFileIsAFileError) {
  auto log = read_carmen_log("/nonexistent/dir/x.log");
  ASSERT_FALSE(log);
  EXPECT_EQ(log.error().code, CarmenError::kFile);
  EXPECT_NE(log.error().message.find("/nonexistent/dir/x.log"), std::string::npos);
}

// A log as GMapping writes it: raw odometry R(t), a correction C_k (map <- odom) after each
// scan k; ODOM lines carry C_{k-1} * R(t), the laser line and the ODOM line after it the
// corrected pose C_k * R_k.
std::string gmapping_style_log(const std::vector<Pose2>& raw, const std::vector<Pose2>& corr) {
  std::string text;
  Pose2 correction;  // before the first scan
  for (std::size_t k = 0; k < raw.size(); ++k) {
    const double t = 10.0 + static_cast<double>(k);
    if (k > 0) text += odom(correction * (raw[k - 1] * Pose2{0.01, 0.0, 0.001}), t - 0.5);
    text += odom(correction * raw[k], t);
    correction = corr[k];
    const Pose2 corrected = correction * raw[k];
    text += flaser(5, 2.0, corrected, corrected, t);
    text += odom(corrected, 0.0);
    text += "NEFF 10\n";
  }
  return text;
}

TEST(CarmenLogTest, UncorrectedOdometryUndoesGmappingsRebasing) {
  const std::vector<Pose2> raw = {
      {0.0, 0.0, 0.0}, {1.0, 0.1, 0.2}, {1.8, 0.9, 0.9}, {2.0, 2.0, 1.6}, {1.1, 2.6, 2.5}};
  const std::vector<Pose2> corr = {{0.02, -0.01, 0.01},
                                   {0.1, 0.05, -0.03},
                                   {-0.2, 0.3, 0.08},
                                   {-0.35, 0.4, 0.12},
                                   {-0.5, 0.6, 0.2}};
  auto log = parse(gmapping_style_log(raw, corr));
  ASSERT_TRUE(log) << log.error().message;
  auto uncorrected = carmen_scans(*log, OdometrySource::kUncorrected);
  auto preceding = carmen_scans(*log, OdometrySource::kPrecedingOdom);
  auto laser_line = carmen_scans(*log, OdometrySource::kLaserLine);
  ASSERT_TRUE(uncorrected && preceding && laser_line);
  ASSERT_EQ(uncorrected->size(), raw.size());
  for (std::size_t k = 0; k < raw.size(); ++k) {
    const Pose2 u = (*uncorrected)[k].odometry;
    EXPECT_NEAR(u.x, raw[k].x, 1e-6) << k;
    EXPECT_NEAR(u.y, raw[k].y, 1e-6) << k;
    EXPECT_NEAR(angle_diff(u.yaw, raw[k].yaw), 0.0, 1e-6) << k;
    const Pose2 corrected = corr[k] * raw[k];
    EXPECT_NEAR((*laser_line)[k].odometry.x, corrected.x, 1e-6) << k;
    EXPECT_NEAR((*uncorrected)[k].log_pose.x, corrected.x, 1e-6) << k;
  }
  // The preceding ODOM line carries the previous scan's correction.
  const Pose2 p3 = (*preceding)[3].odometry;
  const Pose2 expected3 = corr[2] * raw[3];
  EXPECT_NEAR(p3.x, expected3.x, 1e-6);
  EXPECT_NEAR(p3.y, expected3.y, 1e-6);
}

TEST(CarmenLogTest, PrecedingOdometryMustShareTheTimestamp) {
  auto log = parse(odom({}, 1.0) + odom({}, 2.0) + flaser(3, 1.0, {}, {}, 2.5));
  ASSERT_TRUE(log);
  auto scans = carmen_scans(*log, OdometrySource::kPrecedingOdom);
  ASSERT_FALSE(scans);
  EXPECT_EQ(scans.error().code, CarmenError::kNoOdometry);
  EXPECT_NE(scans.error().message.find("line 3"), std::string::npos) << scans.error().message;
  EXPECT_NE(scans.error().message.find("line 2"), std::string::npos) << scans.error().message;
  EXPECT_TRUE(carmen_scans(*log, OdometrySource::kLaserLine));
}

TEST(CarmenLogTest, LaserMountIsTheLaserPoseInTheRobotFrame) {
  auto log = parse(
      flaser(3, 1.0, {1.0, 1.2, std::numbers::pi / 2}, {1.0, 1.0, std::numbers::pi / 2}, 1.0));
  ASSERT_TRUE(log);
  auto scans = carmen_scans(*log, OdometrySource::kLaserLine);
  ASSERT_TRUE(scans);
  EXPECT_NEAR((*scans)[0].laser_mount.x, 0.2, 1e-12);
  EXPECT_NEAR((*scans)[0].laser_mount.y, 0.0, 1e-12);
  EXPECT_NEAR((*scans)[0].laser_mount.yaw, 0.0, 1e-12);
}

TEST(CarmenLogTest, IntelLogHasGmappingsStructure) {
  auto log = read_carmen_log(std::string(VANTAGE_SOURCE_DIR) + "/tests/data/slam/intel.gfs.log");
  ASSERT_TRUE(log) << log.error().message;
  EXPECT_EQ(log->laser_count, 910u);
  EXPECT_EQ(log->odometry_count, 14541u);
  EXPECT_EQ(log->skipped_types.at("NEFF"), 910u);
  EXPECT_TRUE(written_by_gmapping(*log));
  auto raw = carmen_scans(*log, OdometrySource::kUncorrected);
  auto rebased = carmen_scans(*log, OdometrySource::kPrecedingOdom);
  ASSERT_TRUE(raw) << raw.error().message;
  ASSERT_TRUE(rebased) << rebased.error().message;
  ASSERT_EQ(raw->size(), 910u);
  EXPECT_EQ((*raw)[0].scan.ranges.size(), 180u);
  // The robot ends where it started; corrected poses and the rebased ODOM lines know it, the
  // raw odometry has drifted tens of metres.
  const Pose2 end_corrected = raw->back().log_pose;
  EXPECT_LT(std::hypot(end_corrected.x, end_corrected.y), 1.0);
  EXPECT_LT(std::hypot(rebased->back().odometry.x, rebased->back().odometry.y), 1.0);
  EXPECT_GT(std::hypot(raw->back().odometry.x, raw->back().odometry.y), 20.0);
}

}  // namespace
}  // namespace vantage::slam
