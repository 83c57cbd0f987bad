#pragma once
// Objects of a simulated world: upright prisms (a box or a cylinder footprint extruded from a
// base elevation `z` to `z + height`), posed in the world frame (the frame of the world's map).
// The object's own x axis is its "front"; `sides` says from which sides it can be recognised.

#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Core>

#include <vantage/base/pose2.hpp>

namespace vantage::sim {

enum class Shape : std::uint8_t { kBox, kCylinder };

/// Surface pattern of an object's recognisable sides (the other sides are plain).
enum class Texture : std::uint8_t { kPlain, kStripes, kChecker, kDots, kNoise };

/// Sides of an object, as bits: the outward normals +x (front), -x (back), +y (left), -y (right)
/// of the object frame. For a cylinder a side is the quarter of its mantle around that normal.
namespace side {
inline constexpr std::uint8_t kNone = 0;
inline constexpr std::uint8_t kFront = 1;
inline constexpr std::uint8_t kBack = 2;
inline constexpr std::uint8_t kLeft = 4;
inline constexpr std::uint8_t kRight = 8;
inline constexpr std::uint8_t kAll = 15;
}  // namespace side

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb&) const = default;
};

/// Where a horizontal ray enters and leaves an object's footprint.
struct FootprintHit {
  double enter = 0.0;      ///< metres along the ray (may be negative: origin inside)
  double exit = 0.0;       ///< metres along the ray
  Eigen::Vector2d normal;  ///< outward unit normal of the footprint at the entry point
  std::uint8_t side = 0;   ///< the side (one bit of side::) the ray enters through
  double along = 0.0;      ///< metres along the entered face (texture coordinate)
};

struct SimObject {
  std::string name;          ///< unique within the world
  std::string object_class;  ///< COCO class name, or "" for clutter (an obstacle only)
  Pose2 pose;                ///< footprint centre and yaw of the object's x axis, world frame
  Shape shape = Shape::kBox;
  double size_x = 0.0;  ///< box: extent along the object's x axis, metres
  double size_y = 0.0;  ///< box: extent along the object's y axis, metres
  double radius = 0.0;  ///< cylinder radius, metres
  double z = 0.0;       ///< base elevation above the floor, metres
  double height = 0.0;  ///< vertical extent from z, metres
  Rgb colour{128, 128, 128};
  Texture texture = Texture::kPlain;
  std::uint8_t sides = side::kAll;  ///< recognisable sides

  double top() const { return z + height; }
  /// Radius of a circle around pose that holds the whole footprint, metres.
  double bounding_radius() const;
  /// Outward unit normal (world frame) of one side (a single side:: bit).
  Eigen::Vector2d side_normal(std::uint8_t side_bit) const;
  /// Centre of one side's face on the footprint boundary, world frame.
  Eigen::Vector2d side_centre(std::uint8_t side_bit) const;
  /// Distance (metres) from a point to the footprint; 0 inside.
  double footprint_distance(const Eigen::Vector2d& p) const;
  /// Intersection of the horizontal ray origin + t * direction (unit) with the footprint,
  /// or nothing when the line misses it or the footprint lies wholly behind the origin.
  std::optional<FootprintHit> intersect(const Eigen::Vector2d& origin,
                                        const Eigen::Vector2d& direction) const;
};

}  // namespace vantage::sim
