#pragma once
// Hokuyo UTM-30LX model: 1081 beams over 270 degrees (0.25 degree steps, beam 540 straight
// ahead), 0.023-30 m, 40 Hz, frame `laser`. Ranges carry Gaussian noise (sigma 10 mm up to 10 m
// and 16.7 mm beyond, clamped at 3 sigma: the +-30 mm / +-50 mm accuracy of the data sheet).
// No return within range_max is +inf, a return closer than range_min is NaN (the driver's
// "too near" error). Walls and objects whose vertical extent contains the laser's height are hit.
// All beams of a scan are cast from the pose at the scan's stamp.

#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <vantage/base/options_fwd.hpp>
#include <vantage/base/planar_scan.hpp>
#include <vantage/base/pose2.hpp>
#include <vantage/sim/error.hpp>
#include <vantage/sim/mount.hpp>
#include <vantage/sim/world.hpp>

namespace vantage::sim {

struct LaserOptions {
  double rate = 40.0;  ///< Hz
  int beams = 1081;
  double angle_min = -0.75 * std::numbers::pi;             ///< radians, beam 0
  double angle_increment = 2.0 * std::numbers::pi / 1440;  ///< radians
  double range_min = 0.023;                                ///< metres
  double range_max = 30.0;                                 ///< metres
  double noise_stddev = 0.010;                             ///< metres, ranges <= far_range
  double far_noise_stddev = 0.0167;                        ///< metres, ranges > far_range
  double far_range = 10.0;                                 ///< metres
  double noise_clamp = 3.0;                                ///< errors clamped at this many sigma
  double scan_time = 0.025;                                ///< seconds per mirror revolution
  int steps_per_revolution = 1440;                         ///< time_increment = scan_time / this
  SensorMount mount{0.05, 0.0, 0.20, 0.0};
  std::string frame_id = "laser";

  /// Every option but steps_per_revolution and mount (a SensorMount, no parameter type).
  static const options::Schema<LaserOptions>& schema();
  SimResult<void> validate() const;
};

class Laser {
 public:
  static SimResult<Laser> create(LaserOptions options);

  const LaserOptions& options() const { return options_; }
  /// A scan from the robot at `base_pose` (world frame), stamped `stamp`; noise drawn from rng.
  PlanarScan scan(const World& world, const Pose2& base_pose, Time stamp,
                  std::mt19937_64& rng) const;
  /// The same scan without noise (exact ranges).
  PlanarScan exact_scan(const World& world, const Pose2& base_pose, Time stamp) const;

 private:
  explicit Laser(LaserOptions options);
  PlanarScan scan_impl(const World& world, const Pose2& base_pose, Time stamp,
                       std::mt19937_64* rng) const;
  LaserOptions options_;
  std::vector<Eigen::Vector2d> beam_directions_;  ///< unit vectors, laser frame
};

}  // namespace vantage::sim
