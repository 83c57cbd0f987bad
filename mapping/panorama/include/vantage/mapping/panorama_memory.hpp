#pragma once
// Memory of a mission's panoramas against a voxel grid of the same detail (the seed's
// memory-efficiency claim).

#include <cstddef>
#include <span>

#include <Eigen/Geometry>

#include <vantage/base/options_fwd.hpp>
#include <vantage/base/result.hpp>
#include <vantage/mapping/panorama.hpp>

namespace vantage::mapping {

struct VoxelComparisonOptions {
  /// Voxel edge, metres; 0 = the panoramas' own detail: the median footprint of a pixel
  /// (3D range times the angular step) over all pixels with data.
  double voxel_size = 0.0;
  /// Bytes of one voxel of a dense coloured grid (occupancy byte + RGB).
  std::size_t dense_voxel_bytes = 4;
  /// Bytes of one occupied voxel in a sparse map (8-byte key, occupancy, RGB, padding).
  std::size_t sparse_voxel_bytes = 16;
  /// Also PNG-encode every panorama (as save_panorama does) and report those bytes.
  bool encode_png = false;

  /// voxel_size and encode_png with their ranges and descriptions (the voxel byte counts are
  /// the model's, not options a user sets).
  static const options::Schema<VoxelComparisonOptions>& schema();
};

struct MemoryComparison {
  std::size_t panoramas = 0;
  std::size_t pixels = 0;              ///< pixels with depth, all panoramas
  std::size_t panorama_bytes = 0;      ///< raw colour + depth images
  std::size_t panorama_png_bytes = 0;  ///< PNG-encoded (when encode_png)
  double voxel_size = 0.0;             ///< metres
  Eigen::AlignedBox3d bounds;          ///< of all points, metres, map frame
  std::size_t dense_voxels = 0;        ///< voxels of the grid spanning `bounds`
  std::size_t dense_bytes = 0;
  std::size_t occupied_voxels = 0;  ///< distinct voxels containing a panorama point
  std::size_t sparse_bytes = 0;     ///< occupied voxels only
};

/// Bytes of the colour and depth images PNG-encoded as save_panorama writes them (compression
/// level 3).
std::size_t png_bytes(const Panorama& panorama);

/// The memory of `panoramas` against voxel grids over the space their points span. Time and
/// memory grow with the pixels of all panoramas (one sort of a 64-bit key per pixel).
Result<MemoryComparison, PanoramaError> compare_memory(std::span<const Panorama> panoramas,
                                                       const VoxelComparisonOptions& options = {});

}  // namespace vantage::mapping
