#pragma once
// A simulated world: a map_server map extruded to a wall height (occupied AND unknown cells are
// solid, and so is everything outside the map) plus upright objects. All coordinates are in
// the world frame, the frame of the map (metres, radians).
//
// A world on disk is a folder:
//   world.yaml    optional; keys: name, map (default map.yaml), wall_height (default 2.5 m),
//                 start [x, y, yaw], carve_objects (metres), objects (default objects.yaml),
//                 appearance {wall_colour, floor_colour, ceiling_colour} as [r, g, b]
//   map.yaml      the map_server map (and its PGM/PNG image)
//   objects.yaml  optional; `objects:` a list of objects, `placements:` a list of trials, each
//                 with optional `start` and `poses: {name: [x, y, yaw]}` (see config/worlds/).
// Placement n (1-based) poses the objects for trial n; placement 1 is the default.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <vantage/base/pose2.hpp>
#include <vantage/grid/line_iterator.hpp>
#include <vantage/grid/occupancy_grid.hpp>
#include <vantage/sim/error.hpp>
#include <vantage/sim/object.hpp>

namespace vantage::sim {

struct WorldAppearance {
  Rgb wall{214, 208, 196};
  Rgb floor{150, 138, 120};
  Rgb ceiling{236, 236, 232};
};

struct WorldProperties {
  std::string name;
  double wall_height = 2.5;  ///< metres; walls reach the ceiling
  WorldAppearance appearance;
  /// When >= 0: map cells inside an object's footprint grown by this margin (metres) become
  /// free, so furniture that a lidar map drew as walls is represented by the object alone.
  double carve_objects = -1.0;
};

/// The first thing a horizontal ray meets: a wall cell or an object.
struct RayHit {
  double distance = std::numeric_limits<double>::infinity();  ///< metres; +inf = nothing
  int object = -1;                   ///< index into objects(), or -1 for a wall
  Eigen::Vector2d normal{0.0, 0.0};  ///< outward unit normal of the surface hit
  bool hit() const { return distance < std::numeric_limits<double>::infinity(); }
};

class World {
 public:
  /// Loads a world folder with the objects of placement `placement` (1-based).
  static SimResult<World> load(const std::filesystem::path& folder, int placement = 1);
  /// Builds a world from parts (tests, tools). Objects must lie inside the map.
  static SimResult<World> create(grid::OccupancyGrid map, WorldProperties properties,
                                 std::vector<SimObject> objects,
                                 std::optional<Pose2> start = std::nullopt);

  const WorldProperties& properties() const { return properties_; }
  const grid::OccupancyGrid& map() const { return map_; }
  const grid::GridGeometry& geometry() const { return map_.geometry; }
  double wall_height() const { return properties_.wall_height; }
  const std::vector<SimObject>& objects() const { return objects_; }
  /// The start pose named by the world or its placement, if any.
  const std::optional<Pose2>& start_pose() const { return start_; }
  int placement() const { return placement_; }
  int placement_count() const { return placement_count_; }
  /// The map file a loaded world was read from (empty for a world built from parts).
  const std::filesystem::path& map_file() const { return map_file_; }

  /// A wall cell: occupied or unknown in the map, or outside it.
  bool solid(grid::CellIndex c) const {
    return !map_.geometry.contains(c) || (cell_flags_[map_.geometry.linear(c)] & kSolidFlag) != 0;
  }

  /// Walks the horizontal ray origin + t * direction (unit) through the grid for at most
  /// max_range metres. `on_object(index)` is called for each object whose cells the ray crosses
  /// (possibly more than once for the same object) and returns the distance at which the ray
  /// hits it, or +inf. The walk stops at the first wall or at the nearest object hit.
  template <typename OnObject>
  RayHit trace(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction, double max_range,
               OnObject&& on_object) const;

  /// The first surface at elevation `height` (metres above the floor): walls, and objects
  /// whose vertical extent contains `height`. Nothing (+inf) beyond max_range.
  RayHit cast(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction, double max_range,
              double height) const;

  /// What a disc (centre and radius in metres) overlaps: nothing, a wall cell (-1) or the
  /// footprint of an object whose base is below `body_height` (its index into objects()).
  /// The first obstacle found is returned when the disc overlaps several.
  std::optional<int> disc_contact(const Eigen::Vector2d& centre, double radius,
                                  double body_height) const;
  /// Whether the disc overlaps a wall cell or such an object footprint (see disc_contact).
  bool disc_collides(const Eigen::Vector2d& centre, double radius, double body_height) const {
    return disc_contact(centre, radius, body_height).has_value();
  }

  /// A start pose in the largest connected free region where the disc of radius `clearance`
  /// fits, at a cell and yaw drawn from `seed` (same seed, same pose).
  SimResult<Pose2> choose_start(double clearance, std::uint64_t seed) const;

 private:
  World() = default;
  void index_objects();
  /// Outward normal of the face of cell c nearest to point p on its boundary.
  Eigen::Vector2d face_normal(grid::CellIndex c, const Eigen::Vector2d& p) const {
    const Eigen::Vector2d local = p - map_.geometry.center(c);
    const double half = 0.5 * map_.geometry.resolution;
    if (std::abs(std::abs(local.x()) - half) < std::abs(std::abs(local.y()) - half)) {
      return {local.x() >= 0 ? 1.0 : -1.0, 0.0};
    }
    return {0.0, local.y() >= 0 ? 1.0 : -1.0};
  }
  template <typename F>
  void for_each_object_in(grid::CellIndex c, F&& f) const {
    const std::size_t i = map_.geometry.linear(c);
    for (std::uint32_t k = object_offsets_[i]; k < object_offsets_[i + 1]; ++k) f(object_ids_[k]);
  }

  static constexpr std::uint8_t kSolidFlag = 1;
  static constexpr std::uint8_t kObjectFlag = 2;
  static constexpr int kCoarseFactor = 8;  ///< fine cells per coarse cell side

  WorldProperties properties_;
  grid::OccupancyGrid map_;
  std::vector<std::uint8_t> cell_flags_;    ///< per cell: kSolidFlag | kObjectFlag
  grid::GridGeometry coarse_;               ///< kCoarseFactor x coarser, same origin
  std::vector<std::uint8_t> coarse_flags_;  ///< per coarse cell: any fine flag inside
  std::vector<SimObject> objects_;
  std::optional<Pose2> start_;
  int placement_ = 1;
  int placement_count_ = 1;
  std::filesystem::path map_file_;
  // Objects per cell (compressed rows): the objects whose footprint box overlaps cell i are
  // object_ids_[object_offsets_[i] .. object_offsets_[i + 1]).
  std::vector<std::uint32_t> object_offsets_;
  std::vector<std::uint32_t> object_ids_;
};

template <typename OnObject>
RayHit World::trace(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction,
                    double max_range, OnObject&& on_object) const {
  // Two levels: the ray walks the coarse grid, and the fine grid only inside coarse cells that
  // hold a wall or an object (both walks with GridLine).
  const grid::GridGeometry& g = map_.geometry;
  RayHit best;
  const Eigen::Vector2d end = origin + direction * max_range;
  for (const grid::LineStep& coarse : grid::GridLine(coarse_, origin, end)) {
    if (best.distance <= coarse.enter) return best;
    if (coarse_.contains(coarse.cell) && coarse_flags_[coarse_.linear(coarse.cell)] == 0) {
      continue;
    }
    // Start a hair before the coarse boundary so that no fine cell is skipped by rounding.
    const double start = std::max(coarse.enter - 1e-9, 0.0);
    const Eigen::Vector2d a = origin + direction * start;
    const Eigen::Vector2d b = origin + direction * coarse.exit;
    for (const grid::LineStep& step : grid::GridLine(g, a, b)) {
      const double enter = start + step.enter;
      if (best.distance <= enter) return best;
      if (!g.contains(step.cell)) {
        RayHit wall;
        wall.distance = enter;
        wall.normal = -direction;
        return wall;
      }
      const std::size_t i = g.linear(step.cell);
      const std::uint8_t flags = cell_flags_[i];
      if (flags & kSolidFlag) {
        RayHit wall;
        wall.distance = enter;
        wall.normal = enter <= 0.0 ? Eigen::Vector2d(-direction)
                                   : face_normal(step.cell, origin + direction * enter);
        return wall;
      }
      if (flags & kObjectFlag) {
        for (std::uint32_t k = object_offsets_[i]; k < object_offsets_[i + 1]; ++k) {
          const double d = on_object(static_cast<int>(object_ids_[k]));
          if (d < best.distance) {
            best.distance = d;
            best.object = static_cast<int>(object_ids_[k]);
          }
        }
      }
    }
  }
  if (best.distance > max_range) return RayHit{};
  return best;
}

}  // namespace vantage::sim
