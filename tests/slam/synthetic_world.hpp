#pragma once
// An analytic 2D world of wall segments for SLAM tests: exact ray casting (independent of the
// grid code under test), simulated laser scans and a rasterised ground-truth map.

#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <vector>

#include <Eigen/Core>

#include <vantage/base/planar_scan.hpp>
#include <vantage/base/pose2.hpp>
#include <vantage/grid/occupancy_grid.hpp>

namespace vantage::slam::testing {

struct Segment {
  Eigen::Vector2d a;
  Eigen::Vector2d b;
};

/// A 12 m x 9 m room with an inner wall, two boxes and a pillar: no symmetry a scan could
/// confuse. Metres, world frame, lower-left corner at (-2, -3).
inline std::vector<Segment> office_world() {
  std::vector<Segment> w;
  const auto box = [&w](double x0, double y0, double x1, double y1) {
    w.push_back({{x0, y0}, {x1, y0}});
    w.push_back({{x1, y0}, {x1, y1}});
    w.push_back({{x1, y1}, {x0, y1}});
    w.push_back({{x0, y1}, {x0, y0}});
  };
  box(-2.0, -3.0, 10.0, 6.0);              // outer walls
  w.push_back({{4.0, -3.0}, {4.0, 1.0}});  // inner wall with a door above y = 1
  w.push_back({{4.0, 2.2}, {4.0, 6.0}});
  box(0.5, 3.5, 1.7, 4.3);                  // a cabinet
  box(6.5, -1.5, 7.3, -0.2);                // a desk
  box(8.2, 3.9, 8.6, 4.3);                  // a pillar
  w.push_back({{-2.0, 1.0}, {-0.8, 2.0}});  // a slanted panel in a corner
  return w;
}

/// Distance along the ray from `origin` in direction `angle` (radians, world frame) to the
/// nearest segment, or nothing within max_range.
inline std::optional<double> cast(const std::vector<Segment>& world, const Eigen::Vector2d& origin,
                                  double angle, double max_range) {
  const Eigen::Vector2d d(std::cos(angle), std::sin(angle));
  double best = max_range;
  bool hit = false;
  for (const Segment& s : world) {
    const Eigen::Vector2d e = s.b - s.a;
    const double denom = d.x() * e.y() - d.y() * e.x();
    if (std::abs(denom) < 1e-12) continue;
    const Eigen::Vector2d w = s.a - origin;
    const double t = (w.x() * e.y() - w.y() * e.x()) / denom;  // along the ray
    const double u = (w.x() * d.y() - w.y() * d.x()) / denom;  // along the segment
    if (t > 1e-9 && u >= 0.0 && u <= 1.0 && t < best) {
      best = t;
      hit = true;
    }
  }
  if (!hit) return std::nullopt;
  return best;
}

struct LaserSpec {
  int beams = 361;
  double fov = std::numbers::pi;  // centred on the laser's x axis
  double range_max = 20.0;
  double noise = 0.0;  // metres, Gaussian
};

/// A scan from a laser at `laser_in_world`; no-return beams are +inf.
inline PlanarScan simulate_scan(const std::vector<Segment>& world, const Pose2& laser_in_world,
                                const LaserSpec& spec, std::mt19937_64* rng = nullptr,
                                Time stamp = {}) {
  PlanarScan scan;
  scan.stamp = stamp;
  scan.angle_min = -0.5 * spec.fov;
  scan.angle_increment = spec.fov / (spec.beams - 1);
  scan.range_min = 0.05;
  scan.range_max = spec.range_max;
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < spec.beams; ++i) {
    const double a = laser_in_world.yaw + scan.angle(static_cast<std::size_t>(i));
    const auto r = cast(world, laser_in_world.translation(), a, spec.range_max);
    double range = r ? *r : std::numeric_limits<double>::infinity();
    if (r && rng && spec.noise > 0.0) range += spec.noise * normal(*rng);
    scan.ranges.push_back(static_cast<float>(range));
  }
  return scan;
}

/// Ground-truth occupancy: cells a wall passes through are occupied, cells inside the outer
/// walls free, the rest unknown. Geometry: origin (-2.5, -3.5), `resolution`.
inline grid::OccupancyGrid rasterize(const std::vector<Segment>& world, double resolution) {
  grid::GridGeometry g;
  g.origin = {-2.5, -3.5};
  g.resolution = resolution;
  g.width = static_cast<int>(std::ceil(13.0 / resolution));
  g.height = static_cast<int>(std::ceil(10.0 / resolution));
  grid::OccupancyGrid out(g, grid::kUnknown);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const Eigen::Vector2d c = g.center({x, y});
      if (c.x() > -2.0 && c.x() < 10.0 && c.y() > -3.0 && c.y() < 6.0) out.at({x, y}) = grid::kFree;
    }
  }
  for (const Segment& s : world) {
    const double length = (s.b - s.a).norm();
    const int steps = static_cast<int>(std::ceil(length / (0.25 * resolution)));
    for (int i = 0; i <= steps; ++i) {
      const Eigen::Vector2d p = s.a + (s.b - s.a) * (static_cast<double>(i) / steps);
      const grid::CellIndex c = g.cell_at(p);
      if (g.contains(c)) out.at(c) = grid::kOccupied;
    }
  }
  return out;
}

/// A closed tour through both rooms (robot poses, world frame), `step` metres apart.
inline std::vector<Pose2> office_tour(double step) {
  const std::vector<Eigen::Vector2d> waypoints = {
      {0.0, -1.5}, {2.5, -1.5}, {2.5, 1.6}, {6.0, 1.6}, {8.5, 1.0},   {8.5, -2.0},
      {5.5, -2.2}, {5.5, 1.6},  {2.5, 1.6}, {0.0, 1.8}, {-0.5, -1.0}, {0.0, -1.5}};
  std::vector<Pose2> tour;
  for (std::size_t k = 0; k + 1 < waypoints.size(); ++k) {
    const Eigen::Vector2d a = waypoints[k], b = waypoints[k + 1];
    const double yaw = std::atan2(b.y() - a.y(), b.x() - a.x());
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(i) / n);
      tour.push_back({p.x(), p.y(), yaw});
    }
  }
  tour.push_back({waypoints.back().x(), waypoints.back().y(), tour.back().yaw});
  return tour;
}

}  // namespace vantage::slam::testing
