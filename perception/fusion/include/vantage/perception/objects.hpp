#pragma once
// Object-level output of the label map: one object per physical object, however many views and
// detections supported it.
//
// Labels are grouped into objects when they share a voxel or lie within `merge_distance` of each
// other (voxel centres) and name the same class: two views of one object whose visible surfaces
// hardly overlap (front and side) then still give one object. An object's class is the class
// with the highest summed detection score, its box the axis-aligned bounds of its voxels, its
// confidence the mean confidence of its (voxel, label) entries, its views the union of the views
// of its labels. A fused object maps onto vision_msgs/Detection3D (bbox center/size, one
// hypothesis {class, confidence}).

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include <vantage/base/options_fwd.hpp>
#include <vantage/perception/label_map.hpp>

namespace vantage::perception {

/// A box in the map frame: centre and full extents (metres) in its own frame, rotated by `yaw`
/// (radians, counter-clockwise about z).
struct Box3 {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  double yaw = 0.0;

  double volume() const { return size.x() * size.y() * size.z(); }
};

struct ObjectOptions {
  int min_voxels = 10;          ///< smaller objects are not reported
  int min_views = 1;            ///< objects supported by fewer views are not reported
  double min_confidence = 0.0;  ///< objects of lower mean confidence are not reported
  double merge_distance = 0.1;  ///< metres between voxel centres; 0 = merge only on shared voxels

  /// The ranges of schema().
  FusionResult<void> validate() const;
  /// Names, ranges, units and descriptions of the options (parameters "objects.*").
  static const options::Schema<ObjectOptions>& schema();
};

struct FusedObject {
  LabelId id = 0;  ///< the smallest label id of the object
  std::string class_name;
  double class_fraction = 0.0;  ///< score of class_name / summed score of all classes
  Box3 box;                     ///< axis-aligned (yaw = 0), map frame
  double confidence = 0.0;
  std::size_t voxels = 0;
  std::vector<std::int64_t> view_ids;  ///< ascending
  std::vector<LabelId> labels;         ///< ascending
  int detections = 0;

  int views() const { return static_cast<int>(view_ids.size()); }
};

/// The objects of a label map, by decreasing confidence (ties: smaller id first).
std::vector<FusedObject> extract_objects(const LabelMap& map, const ObjectOptions& options);

/// objects.json: {"objects": [{"id", "class", "class_fraction", "confidence", "views",
/// "view_ids", "detections", "voxels", "center": [x, y, z], "size": [x, y, z], "yaw"}]}, metres
/// in the map frame.
std::string objects_to_json(std::span<const FusedObject> objects);
FusionResult<void> write_objects_json(const std::filesystem::path& path,
                                      std::span<const FusedObject> objects);

}  // namespace vantage::perception
