#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/sim/simulation.hpp>

#include "test_worlds.hpp"

namespace vantage::sim {
namespace {

// Only the drive matters here: no camera or laser output is requested.
constexpr SensorDemand kOdometryOnly{.odometry = true, .laser = false, .camera = false};

SimulationOptions quiet_options() {
  SimulationOptions o;
  o.odometry.linear_noise = 0.0;
  o.odometry.angular_noise = 0.0;
  o.odometry.angular_per_linear_noise = 0.0;
  return o;
}

Simulation make_sim(World world, SimulationOptions options) {
  auto sim = Simulation::create(std::move(world), std::move(options));
  EXPECT_TRUE(sim) << (sim ? "" : sim.error().message);
  return std::move(*sim);
}

// Keeps commanding `cmd` every 0.1 s until t_end (like a navigator at 10 Hz).
void drive(Simulation& sim, VelocityCommand cmd, double t_end) {
  for (double t = sim.now().seconds() + 0.1; t <= t_end + 1e-9; t += 0.1) {
    sim.command(cmd);
    sim.advance_to(Time::from_seconds(t), kOdometryOnly);
  }
}

TEST(DriveTest, OdometryMatchesTheIntegratedArc) {
  SimulationOptions o = quiet_options();
  o.drive.max_linear_acceleration = 1e6;  // instantaneous speed changes: motion is one arc
  o.drive.max_angular_acceleration = 1e6;
  Simulation sim = make_sim(testing::make_world(testing::room(20, 20), {}, Pose2{10, 5, 0.3}), o);
  const double v = 0.3, w = 0.2;
  sim.command({v, w});
  StepOutput out;
  for (int i = 1; i <= 50; ++i) {
    sim.command({v, w});
    out = sim.advance_to(Time::from_seconds(0.1 * i), kOdometryOnly);
  }
  // Analytic arc of radius v / w, started at t = 0 in the odom frame (identity at the start).
  const double t = 5.0, r = v / w;
  const double x = r * std::sin(w * t), y = r * (1.0 - std::cos(w * t));
  const OdometrySample& last = out.odometry.back();
  EXPECT_EQ(last.stamp, Time::from_seconds(5.0));
  EXPECT_NEAR(last.pose.x, x, 1e-6);
  EXPECT_NEAR(last.pose.y, y, 1e-6);
  EXPECT_NEAR(last.pose.yaw, w * t, 1e-6);
  EXPECT_NEAR(last.linear_velocity, v, 1e-9);
  EXPECT_NEAR(last.angular_velocity, w, 1e-9);
  // Ground truth is the same motion from the start pose in the world frame.
  const Pose2 truth = Pose2{10, 5, 0.3} * Pose2{x, y, w * t};
  EXPECT_NEAR(last.ground_truth.x, truth.x, 1e-6);
  EXPECT_NEAR(last.ground_truth.y, truth.y, 1e-6);
}

TEST(DriveTest, AccelerationIsLimited) {
  Simulation sim =
      make_sim(testing::make_world(testing::room(20, 20), {}, Pose2{5, 10, 0}), quiet_options());
  sim.command({0.5, 0.0});
  sim.advance_to(Time::from_seconds(0.2), kOdometryOnly);
  // 1 m/s^2 from rest; velocities change at physics steps (5 ms).
  EXPECT_NEAR(sim.velocity().linear, 0.2, 0.0051);
  sim.command({0.5, 0.0});
  sim.advance_to(Time::from_seconds(0.45), kOdometryOnly);
  EXPECT_NEAR(sim.velocity().linear, 0.45, 0.0051);
  // Uniform acceleration covers a t^2 / 2.
  EXPECT_NEAR(sim.ground_truth().x - 5.0, 0.5 * 0.45 * 0.45, 0.003);

  Simulation turn =
      make_sim(testing::make_world(testing::room(20, 20), {}, Pose2{5, 10, 0}), quiet_options());
  turn.command({0.0, 1.5});
  turn.advance_to(Time::from_seconds(0.2), kOdometryOnly);
  EXPECT_NEAR(turn.velocity().angular, 0.6, 0.0151);  // 3 rad/s^2
  EXPECT_NEAR(turn.ground_truth().yaw, 0.5 * 3.0 * 0.2 * 0.2, 0.003);
  EXPECT_NEAR(turn.ground_truth().x, 5.0, 1e-12);  // turning on the spot
}

TEST(DriveTest, SpeedIsClampedToTheLimits) {
  Simulation sim =
      make_sim(testing::make_world(testing::room(40, 10), {}, Pose2{2, 5, 0}), quiet_options());
  drive(sim, {2.0, 0.0}, 3.0);
  EXPECT_DOUBLE_EQ(sim.velocity().linear, 0.5);
  drive(sim, {0.0, -9.0}, 5.0);
  EXPECT_DOUBLE_EQ(sim.velocity().angular, -1.5);
}

TEST(DriveTest, CommandTimeoutStopsTheRobot) {
  Simulation sim =
      make_sim(testing::make_world(testing::room(20, 20), {}, Pose2{5, 10, 0}), quiet_options());
  sim.command({0.4, 0.0});  // once, at t = 0
  sim.advance_to(Time::from_seconds(0.45), kOdometryOnly);
  EXPECT_NEAR(sim.velocity().linear, 0.4, 1e-9);  // still within the 0.5 s timeout
  sim.advance_to(Time::from_seconds(3.0), kOdometryOnly);
  EXPECT_DOUBLE_EQ(sim.velocity().linear, 0.0);
  // Accelerate 0.4 s (0.08 m), cruise to the timeout at 0.5 s (0.04 m), brake 0.4 s (0.08 m).
  EXPECT_NEAR(sim.ground_truth().x - 5.0, 0.20, 0.006);
  const double stopped_at = sim.ground_truth().x;
  sim.advance_to(Time::from_seconds(5.0), kOdometryOnly);
  EXPECT_DOUBLE_EQ(sim.ground_truth().x, stopped_at);
}

TEST(DriveTest, RepeatedCommandsKeepItMoving) {
  Simulation sim =
      make_sim(testing::make_world(testing::room(20, 20), {}, Pose2{2, 10, 0}), quiet_options());
  drive(sim, {0.4, 0.0}, 3.0);
  EXPECT_NEAR(sim.velocity().linear, 0.4, 1e-9);
  EXPECT_NEAR(sim.ground_truth().x - 2.0, 0.4 * 3.0 - 0.08, 0.01);
}

TEST(DriveTest, WallCollisionStopsAndIsCountedOnce) {
  // Wall face at x = 3.95 (room of 4 m); the robot (radius 0.2) drives towards it.
  Simulation sim =
      make_sim(testing::make_world(testing::room(4, 4), {}, Pose2{1.0, 2.0, 0.0}), quiet_options());
  int events = 0;
  for (double t = 0.1; t <= 12.0; t += 0.1) {
    sim.command({0.5, 0.0});
    events +=
        static_cast<int>(sim.advance_to(Time::from_seconds(t), kOdometryOnly).collisions.size());
  }
  EXPECT_EQ(sim.collision_count(), 1);
  EXPECT_EQ(events, 1);
  EXPECT_TRUE(sim.in_contact());
  EXPECT_DOUBLE_EQ(sim.velocity().linear, 0.0);
  EXPECT_LE(sim.ground_truth().x, 3.95 - 0.2);
  EXPECT_GE(sim.ground_truth().x, 3.95 - 0.2 - 0.005);
  // Turning on the spot is allowed; backing off clears the contact; driving in again counts.
  drive(sim, {0.0, 1.5}, sim.now().seconds() + 2.2);
  EXPECT_GT(std::abs(sim.ground_truth().yaw), 1.0);
  Simulation again =
      make_sim(testing::make_world(testing::room(4, 4), {}, Pose2{1.0, 2.0, 0.0}), quiet_options());
  for (double t = 0.1; t <= 12.0; t += 0.1) {
    again.command({t < 8.0 ? 0.5 : -0.3, 0.0});
    if (t > 9.0) again.command({0.5, 0.0});
    again.advance_to(Time::from_seconds(t), kOdometryOnly);
  }
  EXPECT_EQ(again.collision_count(), 2);
}

TEST(DriveTest, ObjectsStopTheRobotButOverheadOnesDoNot) {
  const SimObject crate = testing::box("crate", "", {3.0, 2.0, 0.0}, 0.4, 2.0, 0.5);
  SimObject shelf = testing::box("shelf", "", {2.0, 2.0, 0.0}, 0.4, 2.0, 0.3, 1.5);  // overhead
  Simulation sim =
      make_sim(testing::make_world(testing::room(6, 4), {crate, shelf}, Pose2{0.8, 2.0, 0.0}),
               quiet_options());
  drive(sim, {0.5, 0.0}, 10.0);
  EXPECT_EQ(sim.collision_count(), 1);
  // Stopped at the crate's face (x = 2.8) minus the radius, having passed under the shelf.
  EXPECT_NEAR(sim.ground_truth().x, 2.8 - 0.2, 0.006);
}

TEST(DriveTest, OdometryDriftIsASeededRandomWalk) {
  auto run = [](std::uint64_t seed) {
    SimulationOptions o;
    o.seed = seed;
    Simulation sim = make_sim(testing::make_world(testing::room(30, 30), {}, Pose2{15, 15, 0}), o);
    drive(sim, {0.4, 0.3}, 20.0);
    return std::pair{sim.odometry(), sim.start_pose().inverse() * sim.ground_truth()};
  };
  const auto [odom_a, truth_a] = run(3);
  const auto [odom_b, truth_b] = run(3);
  const auto [odom_c, truth_c] = run(4);
  EXPECT_EQ(odom_a.x, odom_b.x);
  EXPECT_EQ(odom_a.yaw, odom_b.yaw);
  EXPECT_NE(odom_a.x, odom_c.x);
  EXPECT_DOUBLE_EQ(truth_a.x, truth_c.x);  // the true motion does not depend on the seed
  const double error = (odom_a.translation() - truth_a.translation()).norm();
  EXPECT_GT(error, 1e-4);
  EXPECT_LT(error, 1.0);  // 8 m of path with 1-2 % drift
}

TEST(DriveTest, CollisionEventNamesTheObstacle) {
  const SimObject crate = testing::box("crate", "", {3.0, 2.0, 0.0}, 0.4, 2.0, 0.5);
  Simulation sim = make_sim(testing::make_world(testing::room(6, 4), {crate}, Pose2{0.8, 2.0, 0.0}),
                            quiet_options());
  std::vector<CollisionEvent> events;
  for (double t = 0.1; t <= 12.0; t += 0.1) {
    // Into the crate first, then back off, turn around and into the west wall.
    sim.command(t < 6.0 ? VelocityCommand{0.5, 0.0} : VelocityCommand{-0.5, 0.0});
    for (const auto& e : sim.advance_to(Time::from_seconds(t), kOdometryOnly).collisions) {
      events.push_back(e);
    }
  }
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].object, 0);
  EXPECT_NEAR(events[0].pose.x, 2.8 - 0.2, 0.006);
  EXPECT_EQ(events[1].object, -1);
  EXPECT_NEAR(events[1].pose.x, 0.05 + 0.2, 0.006);
  EXPECT_LT(events[0].stamp, events[1].stamp);
}

TEST(DriveTest, OdometryCovarianceMatchesTheSpreadOverSeeds) {
  // Oracle: the empirical covariance of the odometry error over many seeds. The reported
  // covariance is a first-order propagation of the drift model; its sampling error with 400
  // runs is about 7 % on a variance, so 25 % is a 3.5 sigma band.
  constexpr int kRuns = 400;
  const World world = testing::make_world(testing::room(30, 30), {}, Pose2{15, 15, 0});
  std::vector<Eigen::Vector3d> errors;
  std::vector<double> velocity_errors;
  Eigen::Matrix3d predicted = Eigen::Matrix3d::Zero();
  double predicted_velocity_variance = 0.0;
  for (int run = 0; run < kRuns; ++run) {
    SimulationOptions o;
    o.seed = 1000 + static_cast<std::uint64_t>(run);
    Simulation sim = make_sim(world, o);
    OdometrySample last;
    for (double t = 0.1; t <= 10.0 + 1e-9; t += 0.1) {
      sim.command({0.4, 0.3});
      const StepOutput out = sim.advance_to(Time::from_seconds(t), kOdometryOnly);
      if (!out.odometry.empty()) last = out.odometry.back();
    }
    const Pose2 truth = sim.start_pose().inverse() * last.ground_truth;
    errors.emplace_back(last.pose.x - truth.x, last.pose.y - truth.y,
                        angle_diff(last.pose.yaw, truth.yaw));
    velocity_errors.push_back(last.linear_velocity - last.true_linear_velocity);
    predicted += last.pose_covariance / kRuns;
    predicted_velocity_variance += last.linear_velocity_variance / kRuns;
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& e : errors) mean += e / kRuns;
  Eigen::Matrix3d empirical = Eigen::Matrix3d::Zero();
  for (const auto& e : errors) empirical += (e - mean) * (e - mean).transpose() / (kRuns - 1);
  double velocity_variance = 0.0;
  for (double e : velocity_errors) velocity_variance += e * e / kRuns;
  for (int i = 0; i < 3; ++i) {
    EXPECT_GT(predicted(i, i), 0.0);
    EXPECT_NEAR(empirical(i, i) / predicted(i, i), 1.0, 0.25) << "axis " << i;
  }
  // The correlations (x-yaw, y-yaw are strong on a curved path) agree as well.
  const auto correlation = [](const Eigen::Matrix3d& c, int i, int j) {
    return c(i, j) / std::sqrt(c(i, i) * c(j, j));
  };
  EXPECT_NEAR(correlation(empirical, 0, 2), correlation(predicted, 0, 2), 0.12);
  EXPECT_NEAR(correlation(empirical, 1, 2), correlation(predicted, 1, 2), 0.12);
  EXPECT_NEAR(velocity_variance / predicted_velocity_variance, 1.0, 0.25);
}

}  // namespace
}  // namespace vantage::sim
