#pragma once
// A coloured 3D occupancy map (OctoMap ColorOcTree) built from panoramas' depth, in the
// panoramas' frame (map). OctoMap stays out of this header: tree() hands out the tree for
// callers that include <octomap/ColorOcTree.h> themselves.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include <vantage/base/options_fwd.hpp>
#include <vantage/base/result.hpp>
#include <vantage/mapping/panorama.hpp>

namespace octomap {
class ColorOcTree;
}

namespace vantage::mapping {

enum class Map3dError {
  kInvalidOptions,  ///< an option is out of range
  kWrite,           ///< a map or cloud file cannot be written
};

struct ColorOctreeOptions {
  double resolution = 0.05;  ///< metres, leaf voxel edge
  /// Metres of 3D range from the panorama centre: farther points only clear space up to it
  /// (OctoMap's max range); 0 = unlimited.
  double max_range = 5.0;
  double probability_hit = 0.7;  ///< OctoMap's defaults
  double probability_miss = 0.4;
  double clamping_min = 0.1192;
  double clamping_max = 0.971;
  /// Every stride-th panorama pixel in both directions becomes a point.
  int pixel_stride = 2;
  /// Clear the voxels between the centre and each point (ray casting); off = occupied only.
  bool clear_free_space = true;
  /// OctoMap's discretised insertion: one ray per end voxel instead of one per point.
  bool discretize = true;

  /// The ranges of schema() (ColorOctreeMap::create() checks them).
  Result<void, Map3dError> validate() const;
  /// Each option with its range, unit and description.
  static const options::Schema<ColorOctreeOptions>& schema();
};

/// One occupied leaf of the map.
struct OccupiedVoxel {
  Eigen::Vector3d center;  ///< metres
  double size = 0.0;       ///< metres, edge
  float occupancy = 0.0f;  ///< probability
  std::uint8_t r = 0, g = 0, b = 0;
};

struct OctreeInsertStats {
  std::size_t points = 0;           ///< points inserted
  std::size_t coloured_voxels = 0;  ///< voxels whose colour this panorama set or updated
};

class ColorOctreeMap {
 public:
  static Result<ColorOctreeMap, Map3dError> create(const ColorOctreeOptions& options);
  ColorOctreeMap(ColorOctreeMap&&) noexcept;
  ColorOctreeMap& operator=(ColorOctreeMap&&) noexcept;
  ~ColorOctreeMap();

  /// Inserts a panorama's points (sensor origin: its centre). A voxel's colour is the mean of
  /// the points this panorama put in it, averaged with its colour from earlier panoramas.
  OctreeInsertStats insert(const Panorama& panorama);

  /// Writes the map as an OctoMap .ot file (keeps colours; .bt would drop them).
  Result<void, Map3dError> save(const std::filesystem::path& path) const;

  /// Leaves with occupancy above 0.5, in tree order.
  std::vector<OccupiedVoxel> occupied_voxels() const;
  /// Occupancy probability at a point; nothing where the map has no information.
  std::optional<double> occupancy_at(const Eigen::Vector3d& point) const;
  std::size_t leaf_count() const;
  /// Bytes OctoMap reports for the tree.
  std::size_t memory_bytes() const;

  const octomap::ColorOcTree& tree() const { return *tree_; }
  const ColorOctreeOptions& options() const { return options_; }

 private:
  explicit ColorOctreeMap(const ColorOctreeOptions& options);
  ColorOctreeOptions options_;
  std::unique_ptr<octomap::ColorOcTree> tree_;
};

}  // namespace vantage::mapping
