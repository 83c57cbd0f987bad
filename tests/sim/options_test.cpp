// The options of the simulator describe themselves (names, ranges, units): defaults are valid,
// a value out of range is refused naming the option, and the checks between options stay in
// validate().

#include <cmath>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include <vantage/base/options.hpp>
#include <vantage/sim/simulation.hpp>

namespace vantage::sim {
namespace {

TEST(SimOptionsTest, DefaultsAreValid) {
  EXPECT_TRUE(SimulationOptions{}.validate());
  EXPECT_FALSE(SimulationOptions::schema().check_fields(SimulationOptions{}));
}

TEST(SimOptionsTest, PartsAreNamedAsTheComponentNamesThem) {
  const auto& s = SimulationOptions::schema();
  for (const char* name :
       {"start_clearance", "drive.radius", "drive.cmd_vel_timeout", "drive.physics_rate",
        "odometry.rate", "odometry.start_at_world_pose", "laser.rate", "laser.angle_min",
        "laser.beams", "laser.frame_id", "camera.width", "camera.hfov", "camera.frame_id"}) {
    EXPECT_NE(s.find(name), nullptr) << name;
  }
  EXPECT_EQ(s.find("seed"), nullptr);  // any 64-bit number: the component binds it
  EXPECT_EQ(s.find("laser.mount"), nullptr);
  EXPECT_EQ(s.find("drive.radius")->unit, "m");
  EXPECT_EQ(s.find("drive.cmd_vel_timeout")->unit, "s");
}

TEST(SimOptionsTest, OutOfRangeValuesAreRefusedNamingTheOption) {
  LaserOptions laser;
  laser.rate = 1000.0;
  auto r = laser.validate();
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, SimError::kOption);
  EXPECT_NE(r.error().message.find("laser.rate"), std::string::npos) << r.error().message;

  SimulationOptions o;
  o.camera.width = 8;
  r = o.validate();
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("camera.width"), std::string::npos) << r.error().message;

  // Strict bounds: far_range and noise_clamp must be positive, the fields of view below 170
  // degrees.
  laser = {};
  laser.far_range = 0.0;
  EXPECT_FALSE(laser.validate());
  CameraOptions camera;
  camera.hfov = 170.0 * std::numbers::pi / 180.0;
  EXPECT_FALSE(camera.validate());
  camera.hfov = 169.0 * std::numbers::pi / 180.0;
  EXPECT_TRUE(camera.validate());
}

TEST(SimOptionsTest, CrossChecksStayInValidate) {
  SimulationOptions o;
  o.drive.radius = 0.5;
  o.start_clearance = 0.3;
  EXPECT_FALSE(SimulationOptions::schema().check_fields(o));  // each field is in range
  auto r = o.validate();
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("start_clearance"), std::string::npos) << r.error().message;

  CameraOptions camera;
  camera.depth_min = 3.0;
  camera.depth_max = 2.0;
  EXPECT_FALSE(camera.validate());
  LaserOptions laser;
  laser.mount.z = 0.0;
  EXPECT_FALSE(laser.validate());
}

TEST(SimOptionsTest, DurationsAreSeconds) {
  DriveOptions d;
  const options::Field* timeout = DriveOptions::schema().find("cmd_vel_timeout");
  ASSERT_NE(timeout, nullptr);
  EXPECT_EQ(std::get<double>(timeout->get(&d)), 0.5);
  EXPECT_FALSE(timeout->set(&d, 2.0));
  EXPECT_EQ(d.command_timeout, std::chrono::seconds(2));
  EXPECT_TRUE(timeout->set(&d, 0.0));  // below 10 ms: refused
}

}  // namespace
}  // namespace vantage::sim
