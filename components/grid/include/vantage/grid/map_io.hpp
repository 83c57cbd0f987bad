#pragma once
// Maps in the ROS map_server format: a YAML file naming an image (PGM P2/P5 or PNG, decoded by
// vantage/grid/image_io.hpp without OpenCV), the resolution, the origin [x, y, yaw] of the
// lower-left pixel, `negate`, `occupied_thresh`, `free_thresh` and `mode` (trinary, scale or
// raw). Image row 0 is the top of the map.

#include <filesystem>
#include <string>

#include <vantage/base/result.hpp>
#include <vantage/grid/occupancy_grid.hpp>

namespace vantage::grid {

enum class MapIoError {
  kYaml,          ///< the YAML file is missing, malformed or has bad keys
  kImageMissing,  ///< the image named by the YAML cannot be read (missing, corrupt, not PGM/PNG)
  kUnsupported,   ///< valid but unsupported (a rotated origin)
  kWrite,         ///< an output file cannot be written
};

struct MapFile {
  OccupancyGrid grid;
  std::filesystem::path image;  ///< the image the map was read from (absolute)
};

/// Loads a map_server map. Errors name the file, line and key.
Result<MapFile, MapIoError> load_map(const std::filesystem::path& yaml_path);

/// Writes `<base>.pgm` and `<base>.yaml` as map_saver does (trinary: 0 occupied, 254 free,
/// 205 unknown; thresholds 0.65 / 0.196). `base` is a path without extension.
Result<void, MapIoError> save_map(const OccupancyGrid& grid, const std::filesystem::path& base);

}  // namespace vantage::grid
