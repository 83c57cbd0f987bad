#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Geometry>

#include <vantage/base/options.hpp>
#include <vantage/sim/laser.hpp>

namespace vantage::sim {

const options::Schema<LaserOptions>& LaserOptions::schema() {
  constexpr double kPi = std::numbers::pi;
  static const options::Schema<LaserOptions> schema = [] {
    options::Schema<LaserOptions> s;
    s.add("rate", &LaserOptions::rate, {1.0, 200.0}, "Hz", "Scans per second")
        .add("beams", &LaserOptions::beams, {1, 100000}, "", "Beams of a scan")
        .add("angle_min", &LaserOptions::angle_min, {-kPi, kPi}, "rad",
             "Angle of the first beam, counter-clockwise from x")
        .add("angle_increment", &LaserOptions::angle_increment, {1e-4, 0.5}, "rad",
             "Angle between beams")
        .add("range_min", &LaserOptions::range_min, {0.0, 100.0}, "m",
             "Shortest range; closer returns are NaN")
        .add("range_max", &LaserOptions::range_max, {0.1, 200.0}, "m",
             "Longest range; no return within it is +inf")
        .add("noise_stddev", &LaserOptions::noise_stddev, {0.0, 1.0}, "m",
             "Range noise sigma up to far_range")
        .add("far_noise_stddev", &LaserOptions::far_noise_stddev, {0.0, 1.0}, "m",
             "Range noise sigma beyond far_range")
        .add("far_range", &LaserOptions::far_range, {0.0, 200.0, true}, "m",
             "Range where the far noise starts")
        .add("noise_clamp", &LaserOptions::noise_clamp, {0.0, 10.0, true}, "",
             "Range errors are clamped at this many sigma")
        .add("scan_time", &LaserOptions::scan_time, {1e-3, 1.0}, "s",
             "Time of one mirror revolution (LaserScan scan_time)")
        .add("frame_id", &LaserOptions::frame_id, "Frame of the scans");
    return s;
  }();
  return schema;
}

SimResult<void> LaserOptions::validate() const {
  if (auto e = schema().check_fields(*this)) return fail(SimError::kOption, "laser.{}", *e);
  if (!(angle_increment * (beams - 1) <= 2.0 * std::numbers::pi + 1e-9)) {
    return fail(SimError::kOption, "laser beams must cover at most 360 degrees");
  }
  if (!(range_min < range_max)) {
    return fail(SimError::kOption, "laser needs range_min < range_max (got {}, {})", range_min,
                range_max);
  }
  if (steps_per_revolution < beams) {
    return fail(SimError::kOption,
                "laser.steps_per_revolution ({}) must be at least the beams ({})",
                steps_per_revolution, beams);
  }
  if (!(mount.z > 0.0)) {
    return fail(SimError::kOption, "laser.mount.z must be above the floor, got {}", mount.z);
  }
  if (frame_id.empty()) return fail(SimError::kOption, "laser.frame_id must not be empty");
  return {};
}

Laser::Laser(LaserOptions options) : options_(std::move(options)) {
  beam_directions_.reserve(static_cast<std::size_t>(options_.beams));
  for (int i = 0; i < options_.beams; ++i) {
    const double a = options_.angle_min + i * options_.angle_increment;
    beam_directions_.emplace_back(std::cos(a), std::sin(a));
  }
}

SimResult<Laser> Laser::create(LaserOptions options) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  return Laser(std::move(options));
}

PlanarScan Laser::scan(const World& world, const Pose2& base_pose, Time stamp,
                       std::mt19937_64& rng) const {
  return scan_impl(world, base_pose, stamp, &rng);
}

PlanarScan Laser::exact_scan(const World& world, const Pose2& base_pose, Time stamp) const {
  return scan_impl(world, base_pose, stamp, nullptr);
}

PlanarScan Laser::scan_impl(const World& world, const Pose2& base_pose, Time stamp,
                            std::mt19937_64* rng) const {
  const LaserOptions& o = options_;
  PlanarScan scan;
  scan.stamp = stamp;
  scan.angle_min = o.angle_min;
  scan.angle_increment = o.angle_increment;
  scan.time_increment = o.scan_time / o.steps_per_revolution;
  scan.range_min = o.range_min;
  scan.range_max = o.range_max;
  scan.ranges.resize(static_cast<std::size_t>(o.beams));
  const Pose2 sensor = base_pose * o.mount.planar();
  const Eigen::Vector2d origin = sensor.translation();
  std::normal_distribution<double> unit(0.0, 1.0);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  const Eigen::Rotation2Dd to_world(sensor.yaw);
  for (int i = 0; i < o.beams; ++i) {
    const Eigen::Vector2d dir = to_world * beam_directions_[static_cast<std::size_t>(i)];
    const RayHit hit = world.cast(origin, dir, o.range_max, o.mount.z);
    float range;
    if (!hit.hit()) {
      range = kInf;
    } else {
      double r = hit.distance;
      if (rng) {
        const double sigma = r <= o.far_range ? o.noise_stddev : o.far_noise_stddev;
        r += sigma * std::clamp(unit(*rng), -o.noise_clamp, o.noise_clamp);
      }
      if (r < o.range_min) {
        range = kNaN;
      } else if (r > o.range_max) {
        range = kInf;
      } else {
        range = static_cast<float>(r);
      }
    }
    scan.ranges[static_cast<std::size_t>(i)] = range;
  }
  return scan;
}

}  // namespace vantage::sim
