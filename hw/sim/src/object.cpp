#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <vantage/sim/object.hpp>

namespace vantage::sim {
namespace {

// The side whose outward normal is closest to a direction given in the object frame.
std::uint8_t side_of_direction(double local_angle) {
  constexpr double kQuarter = 0.25 * std::numbers::pi;
  const double a = normalize_angle(local_angle);
  if (std::abs(a) <= kQuarter) return side::kFront;
  if (std::abs(a) >= 3.0 * kQuarter) return side::kBack;
  return a > 0 ? side::kLeft : side::kRight;
}

double side_angle(std::uint8_t side_bit) {
  switch (side_bit) {
    case side::kBack:
      return std::numbers::pi;
    case side::kLeft:
      return 0.5 * std::numbers::pi;
    case side::kRight:
      return -0.5 * std::numbers::pi;
    default:
      return 0.0;
  }
}

}  // namespace

double SimObject::bounding_radius() const {
  if (shape == Shape::kCylinder) return radius;
  return 0.5 * std::hypot(size_x, size_y);
}

Eigen::Vector2d SimObject::side_normal(std::uint8_t side_bit) const {
  const double a = pose.yaw + side_angle(side_bit);
  return {std::cos(a), std::sin(a)};
}

Eigen::Vector2d SimObject::side_centre(std::uint8_t side_bit) const {
  double half;
  if (shape == Shape::kCylinder) {
    half = radius;
  } else {
    half = (side_bit == side::kFront || side_bit == side::kBack) ? 0.5 * size_x : 0.5 * size_y;
  }
  return pose.translation() + half * side_normal(side_bit);
}

double SimObject::footprint_distance(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d d = p - pose.translation();
  if (shape == Shape::kCylinder) return std::max(0.0, d.norm() - radius);
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const double lx = std::abs(c * d.x() + s * d.y()) - 0.5 * size_x;
  const double ly = std::abs(-s * d.x() + c * d.y()) - 0.5 * size_y;
  return std::hypot(std::max(lx, 0.0), std::max(ly, 0.0));
}

std::optional<FootprintHit> SimObject::intersect(const Eigen::Vector2d& origin,
                                                 const Eigen::Vector2d& direction) const {
  const Eigen::Vector2d rel = origin - pose.translation();
  if (shape == Shape::kCylinder) {
    const double b = rel.dot(direction);
    const double c = rel.squaredNorm() - radius * radius;
    const double disc = b * b - c;
    if (disc < 0.0) return std::nullopt;
    const double root = std::sqrt(disc);
    FootprintHit hit;
    hit.enter = -b - root;
    hit.exit = -b + root;
    if (hit.exit < 0.0) return std::nullopt;
    hit.normal = (rel + hit.enter * direction) / radius;
    const double local = std::atan2(hit.normal.y(), hit.normal.x()) - pose.yaw;
    hit.side = side_of_direction(local);
    hit.along = radius * normalize_angle(local);
    return hit;
  }
  // Slabs in the object frame.
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const double ox = c * rel.x() + s * rel.y(), oy = -s * rel.x() + c * rel.y();
  const double dx = c * direction.x() + s * direction.y();
  const double dy = -s * direction.x() + c * direction.y();
  const double hx = 0.5 * size_x, hy = 0.5 * size_y;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double tx0 = -kInf, tx1 = kInf, ty0 = -kInf, ty1 = kInf;
  if (dx != 0.0) {
    tx0 = (-hx - ox) / dx;
    tx1 = (hx - ox) / dx;
    if (tx0 > tx1) std::swap(tx0, tx1);
  } else if (std::abs(ox) > hx) {
    return std::nullopt;
  }
  if (dy != 0.0) {
    ty0 = (-hy - oy) / dy;
    ty1 = (hy - oy) / dy;
    if (ty0 > ty1) std::swap(ty0, ty1);
  } else if (std::abs(oy) > hy) {
    return std::nullopt;
  }
  FootprintHit hit;
  hit.enter = std::max(tx0, ty0);
  hit.exit = std::min(tx1, ty1);
  if (hit.enter > hit.exit || hit.exit < 0.0) return std::nullopt;
  Eigen::Vector2d local_normal;
  if (tx0 >= ty0) {  // enters through an x face
    local_normal = {dx > 0 ? -1.0 : 1.0, 0.0};
    hit.side = dx > 0 ? side::kBack : side::kFront;
    hit.along = oy + hit.enter * dy + hy;
  } else {
    local_normal = {0.0, dy > 0 ? -1.0 : 1.0};
    hit.side = dy > 0 ? side::kRight : side::kLeft;
    hit.along = ox + hit.enter * dx + hx;
  }
  hit.normal = {c * local_normal.x() - s * local_normal.y(),
                s * local_normal.x() + c * local_normal.y()};
  return hit;
}

}  // namespace vantage::sim
