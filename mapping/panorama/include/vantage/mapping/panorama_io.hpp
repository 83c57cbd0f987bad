#pragma once
// Panoramas on disk: `<base>.json` (metadata), `<base>_rgb.png` (8-bit colour) and
// `<base>_depth.png` (16-bit cylinder distance in millimetres, 0 = no data).
//
// Metadata (JSON, read with the strict YAML reader so unknown keys are rejected):
//   {"format": "vantage_panorama", "version": 1, "stamp_ns": <int>, "end_stamp_ns": <int>,
//    "frame_id": "map", "frame_count": <int>,
//    "pose": {"translation": [x, y, z], "rotation_xyzw": [x, y, z, w]},
//    "projection": {"model": "cylindrical", "columns": <int>, "rows": <int>, "top": <number>,
//                   "depth": "cylinder_distance_mm"},
//    "rgb": "<base>_rgb.png", "depth": "<base>_depth.png"}
// Image names are relative to the metadata file; a missing end_stamp_ns reads as stamp_ns.

#include <filesystem>

#include <vantage/base/result.hpp>
#include <vantage/mapping/panorama.hpp>

namespace vantage::mapping {

struct PanoramaFiles {
  std::filesystem::path metadata;
  std::filesystem::path rgb;
  std::filesystem::path depth;
};

/// Writes the three files of a panorama; `base` is a path without extension (its directory
/// must exist).
Result<PanoramaFiles, PanoramaError> save_panorama(const Panorama& panorama,
                                                   const std::filesystem::path& base);

/// Reads a panorama back from its metadata file. Errors name the file (and line and key).
Result<Panorama, PanoramaError> load_panorama(const std::filesystem::path& metadata);

}  // namespace vantage::mapping
