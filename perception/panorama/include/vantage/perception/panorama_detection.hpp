#pragma once
// Detection on cylindrical panoramas (mapping/panorama: column c looks along azimuth
// pi - (c + 0.5) * step of the panorama frame, row r at unit-cylinder height
// top - (r + 0.5) * step, depth = cylinder distance in millimetres).
//
//  - cylindrical_unprojector(): the PixelToPoint of a panorama, for the fusion (projection.hpp).
//  - project_box(): where a box of the world appears in a panorama, as a pixel box (box
//    coordinates as in detection.hpp: pixel column c covers [c, c + 1)).
//  - the ground truth of a panorama for the sim detector: of the camera frames of the capture
//    window, each object's best view (highest detection probability of the sim model) gives the
//    view figures (distance, angle, visibility, pixels), the projection of its world box into
//    the panorama gives the box.
//  - detect_panorama(): runs an image detector on a panorama in overlapping tiles of a fixed
//    width (a network's input has the aspect of a camera image, not of a 360 degree strip),
//    wrapping around the seam.
//
// A pixel box cannot wrap around the seam (column 0 = azimuth pi, behind the panorama frame's x
// axis): a box that crosses it is cut at the seam and the larger part kept.

#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Geometry>

#include <vantage/base/options_fwd.hpp>
#include <vantage/base/time.hpp>
#include <vantage/mapping/panorama.hpp>
#include <vantage/perception/detection.hpp>
#include <vantage/perception/objects.hpp>
#include <vantage/perception/projection.hpp>
#include <vantage/perception/sim_detector.hpp>

namespace vantage::perception {

/// The point of pixel (column, row) at cylinder distance `depth` (metres), panorama frame.
PixelToPoint cylindrical_unprojector(const mapping::CylindricalProjection& projection);

/// The pixel box covering the projection of `box` (map frame) into a panorama whose frame is
/// `map_from_panorama` (map <- panorama frame), clipped to the image rows; nothing when the
/// panorama centre lies inside the box's footprint or the box projects outside the rows.
std::optional<PixelBox> project_box(const Box3& box,
                                    const mapping::CylindricalProjection& projection,
                                    const Eigen::Isometry3d& map_from_panorama);

/// One object in one camera frame as the simulator reports it.
struct GroundTruthObservation {
  ObjectInView view;  ///< camera figures; view.box in camera pixels
  Box3 world_box;     ///< the object's box, map frame
};

/// The ground truth of one camera frame.
struct GroundTruthFrame {
  Time stamp;
  std::vector<GroundTruthObservation> objects;
};

/// Per object seen in `frames` (by view.id, in order of first appearance): the view with the
/// highest detection_probability under `model` (the first one on ties) with its box replaced by
/// the projection of the world box into the panorama. Objects whose box does not project into
/// the panorama are left out.
std::vector<ObjectInView> panorama_ground_truth(std::span<const GroundTruthFrame> frames,
                                                const mapping::CylindricalProjection& projection,
                                                const Eigen::Isometry3d& map_from_panorama,
                                                const SimDetectorOptions& model);

/// Ground-truth frames as they arrive, kept for `keep` of stamp time behind the newest one.
class GroundTruthBuffer {
 public:
  explicit GroundTruthBuffer(Duration keep) : keep_(keep) {}

  /// Adds a frame (in any order; a frame with the stamp of one already held replaces it) and
  /// drops frames older than the newest stamp minus `keep`.
  void add(GroundTruthFrame frame);
  /// The frames with from <= stamp <= to, oldest first.
  std::vector<GroundTruthFrame> window(Time from, Time to) const;

  /// The newest stamp held, if any.
  std::optional<Time> newest() const {
    if (frames_.empty()) return std::nullopt;
    return frames_.back().stamp;
  }
  std::size_t size() const { return frames_.size(); }
  Duration keep() const { return keep_; }

 private:
  Duration keep_;
  std::deque<GroundTruthFrame> frames_;  // by stamp, oldest first
};

struct PanoramaTiling {
  /// Columns per tile; 0 = the whole panorama at once.
  int tile_columns = 0;
  /// Columns neighbouring tiles share at least (an object narrower than this is whole in some
  /// tile); the tiles wrap around the seam.
  int overlap_columns = 0;

  /// The ranges of schema(), then overlap_columns < tile_columns when tiling.
  DetectorResult<void> validate() const;
  /// Names, ranges and descriptions of the options (parameters "tiling.*").
  static const options::Schema<PanoramaTiling>& schema();
};

/// Detections of `detector` on an rgb8 panorama (CV_8UC3, the full 360 degrees), best score
/// first. With tiles, each tile keeps the detections whose box centre lies in its own share of
/// the columns (so an object in an overlap is reported once), boxes and masks are shifted back
/// to panorama columns, and boxes over the seam are cut as said above.
DetectorResult<std::vector<Detection>> detect_panorama(Detector& detector, const cv::Mat& rgb,
                                                       const PanoramaTiling& tiling);

}  // namespace vantage::perception
