#pragma once
// A detector driven by the simulator's ground truth, for simulated missions.
//
// Each object in view is detected independently with probability
//
//   p = p_max * f_distance * f_angle * f_visible * f_size
//
//   f_distance = ramp_down(distance;   distance_full,   distance_zero)     metres
//   f_angle    = ramp_down(view_angle; angle_full,      angle_zero)        radians (1 if NaN)
//   f_visible  = ramp_up(visible_fraction; visible_zero, visible_full)
//   f_size     = ramp_up(ln pixel_area;    ln area_zero, ln area_full)     pixels
//
// where ramp_down(x; a, b) is 1 for x <= a, 0 for x >= b and linear in between, and
// ramp_up(x; a, b) = 1 - ramp_down(x; a, b). So an object is missed more often when it is far,
// seen from the side or from behind its recognisable side, occluded or small in the image: the
// failure the perspective-aware planner is meant to avoid.
//
// A detected object gives a detection with the object's class, its box with each edge moved by
// N(0, box_jitter * box side) (clipped to the image), score = p (the model's probability), and
// truth_id = the object's id. False positives: a Poisson number with mean
// false_positives_per_frame * (image area / 640x480) per frame, each with a class drawn from
// false_positive_classes, a box of uniform size in [fp_min_size, fp_max_size] pixels at a uniform
// position, and a score uniform in [fp_score_min, fp_score_max]; truth_id = -1.
//
// The random engine is owned by the detector and seeded from `seed`: the same seed and the same
// sequence of frames give the same detections.

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <vantage/base/options_fwd.hpp>
#include <vantage/perception/detection.hpp>

namespace vantage::perception {

struct SimDetectorOptions {
  double max_probability = 0.95;  ///< p_max, detection probability of a perfect view
  double distance_full = 2.5;     ///< metres; full probability up to here
  double distance_zero = 8.0;     ///< metres; never detected from here on
  double angle_full = 0.5236;     ///< radians (30 deg); full probability up to here
  double angle_zero = 1.3963;     ///< radians (80 deg); never detected from here on
  double visible_zero = 0.2;      ///< visible fraction at and below which it is never detected
  double visible_full = 0.8;      ///< visible fraction from which occlusion does not matter
  double area_zero = 150.0;       ///< pixels; never detected at or below this visible area
  double area_full = 2500.0;      ///< pixels; full probability from this visible area on
  double box_jitter = 0.05;       ///< std. dev. of each box edge, fraction of the box side

  double false_positives_per_frame = 0.05;  ///< mean count per 640x480 pixels of image
  std::vector<std::string> false_positive_classes = {"chair", "bottle", "potted plant", "tv",
                                                     "person"};
  double fp_min_size = 20.0;   ///< pixels, side of a false-positive box
  double fp_max_size = 150.0;  ///< pixels
  double fp_score_min = 0.2;
  double fp_score_max = 0.6;

  std::uint64_t seed = 1;

  /// Checks the ranges of schema(), then full < zero, fp_min_size <= fp_max_size, ... and
  /// false-positive classes when false positives are asked for.
  DetectorResult<void> validate() const;
  /// Names, ranges, units and descriptions of the options (parameters "sim.*").
  static const options::Schema<SimDetectorOptions>& schema();
};

/// The model's detection probability of one object (the formula above), in [0, 1].
double detection_probability(const ObjectInView& object, const SimDetectorOptions& options);

class SimDetector final : public Detector {
 public:
  static DetectorResult<SimDetector> create(const SimDetectorOptions& options);

  std::string_view backend() const override { return "sim"; }
  /// Needs frame.size (or rgb) for clipping and false positives and frame.ground_truth; the
  /// image content is not used. Detections are sorted by decreasing score.
  DetectorResult<std::vector<Detection>> detect(const DetectorFrame& frame) override;

  const SimDetectorOptions& options() const { return options_; }

 private:
  explicit SimDetector(const SimDetectorOptions& options) : options_(options), rng_(options.seed) {}

  SimDetectorOptions options_;
  std::mt19937_64 rng_;
};

}  // namespace vantage::perception
