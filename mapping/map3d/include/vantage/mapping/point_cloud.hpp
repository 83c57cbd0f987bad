#pragma once
// Point clouds of panoramas in the map frame, without PCL in the interface: the packed layout
// is that of a sensor_msgs/PointCloud2 with fields x, y, z, rgb (float32 each, rgb holding the
// bytes 0x00RRGGBB as PCL and RViz expect), 16 bytes per point, little-endian, one row.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include <vantage/base/options_fwd.hpp>
#include <vantage/base/result.hpp>
#include <vantage/mapping/color_octree.hpp>
#include <vantage/mapping/panorama.hpp>

namespace vantage::mapping {

struct PointCloudOptions {
  int pixel_stride = 1;     ///< every stride-th pixel in both directions
  double max_range = 0.0;   ///< metres of 3D range from the centre; 0 = all
  double voxel_size = 0.0;  ///< metres; > 0 averages the points of each voxel (PCL VoxelGrid)

  /// Each option with its range, unit and description; panorama_cloud() checks them at use.
  static const options::Schema<PointCloudOptions>& schema();
};

/// The panorama's points in its frame_id, filtered as the options say.
Result<std::vector<ColoredPoint>, Map3dError> panorama_cloud(const Panorama& panorama,
                                                             const PointCloudOptions& options = {});

struct PackedPointCloud {
  struct Field {
    std::string name;
    std::uint32_t offset = 0;  ///< bytes
  };
  std::vector<Field> fields;  ///< x 0, y 4, z 8, rgb 12; all FLOAT32, count 1
  std::uint32_t point_step = 16;
  std::uint32_t width = 0;  ///< points (height 1)
  std::vector<std::uint8_t> data;
};

/// The PointCloud2 payload of a cloud.
PackedPointCloud pack_point_cloud(std::span<const ColoredPoint> points);

/// Writes a binary PCD file (PointXYZRGB).
Result<void, Map3dError> save_pcd(std::span<const ColoredPoint> points,
                                  const std::filesystem::path& path);

}  // namespace vantage::mapping
