#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <vantage/base/options.hpp>
#include <vantage/perception/sim_detector.hpp>

namespace vantage::perception {
namespace {

constexpr double kReferenceArea = 640.0 * 480.0;

double ramp_down(double x, double full, double zero) {
  if (x <= full) return 1.0;
  if (x >= zero) return 0.0;
  return (zero - x) / (zero - full);
}

}  // namespace

const options::Schema<SimDetectorOptions>& SimDetectorOptions::schema() {
  using O = SimDetectorOptions;
  static const options::Schema<O> s = [] {
    options::Schema<O> o;
    o.add("max_probability", &O::max_probability, {0.0, 1.0}, "",
          "Detection probability of a perfect view")
        .add("distance_full", &O::distance_full, {0.0, 100.0}, "m",
             "Distance up to which distance does not lower the probability")
        .add("distance_zero", &O::distance_zero, {0.0, 100.0}, "m",
             "Distance from which an object is never detected")
        .add("angle_full", &O::angle_full, {0.0, 3.1416}, "rad",
             "Angle off the recognisable side with full probability")
        .add("angle_zero", &O::angle_zero, {0.0, 3.1416}, "rad",
             "Angle off the recognisable side from which it is never seen")
        .add("visible_zero", &O::visible_zero, {0.0, 1.0}, "",
             "Visible fraction at and below which it is never detected")
        .add("visible_full", &O::visible_full, {0.0, 1.0}, "",
             "Visible fraction from which occlusion does not matter")
        .add("area_zero", &O::area_zero, {1.0, 1e8}, "px",
             "Visible pixels at and below which it is never detected")
        .add("area_full", &O::area_full, {1.0, 1e8}, "px",
             "Visible pixels from which size does not matter")
        .add("box_jitter", &O::box_jitter, {0.0, 1.0}, "",
             "Std. dev. of each box edge, fraction of the box side")
        .add("false_positives_per_frame", &O::false_positives_per_frame, {0.0, 1000.0}, "",
             "Mean false positives per 640x480 pixels of image")
        .add("false_positive_classes", &O::false_positive_classes, "", "Classes of false positives")
        .add("fp_min_size", &O::fp_min_size, {1.0, 1e5}, "px",
             "Smallest side of a false-positive box")
        .add("fp_max_size", &O::fp_max_size, {1.0, 1e5}, "px",
             "Largest side of a false-positive box")
        .add("fp_score_min", &O::fp_score_min, {0.0, 1.0}, "", "Lowest false-positive score")
        .add("fp_score_max", &O::fp_score_max, {0.0, 1.0}, "", "Highest false-positive score")
        .add("seed", &O::seed, {0, std::numeric_limits<std::int64_t>::max()}, "",
             "Seed of the detector's draws");
    return o;
  }();
  return s;
}

DetectorResult<void> SimDetectorOptions::validate() const {
  if (auto e = schema().check_fields(*this)) {
    return fail(DetectorError::kInvalidOptions, "sim.{}", *e);
  }
  if (!(distance_full < distance_zero)) {
    return fail(DetectorError::kInvalidOptions,
                "sim: need 0 <= distance_full ({}) < distance_zero ({})", distance_full,
                distance_zero);
  }
  if (!(angle_full < angle_zero)) {
    return fail(DetectorError::kInvalidOptions, "sim: need 0 <= angle_full ({}) < angle_zero ({})",
                angle_full, angle_zero);
  }
  if (!(visible_zero < visible_full)) {
    return fail(DetectorError::kInvalidOptions,
                "sim: need 0 <= visible_zero ({}) < visible_full ({}) <= 1", visible_zero,
                visible_full);
  }
  if (!(area_zero < area_full)) {
    return fail(DetectorError::kInvalidOptions, "sim: need 0 < area_zero ({}) < area_full ({})",
                area_zero, area_full);
  }
  if (false_positives_per_frame > 0.0 && false_positive_classes.empty()) {
    return fail(DetectorError::kInvalidOptions,
                "sim: false positives requested but false_positive_classes is empty");
  }
  if (!(fp_min_size <= fp_max_size)) {
    return fail(DetectorError::kInvalidOptions,
                "sim: need 1 <= fp_min_size ({}) <= fp_max_size ({})", fp_min_size, fp_max_size);
  }
  if (!(fp_score_min <= fp_score_max)) {
    return fail(DetectorError::kInvalidOptions,
                "sim: need 0 <= fp_score_min ({}) <= fp_score_max ({}) <= 1", fp_score_min,
                fp_score_max);
  }
  return {};
}

double detection_probability(const ObjectInView& object, const SimDetectorOptions& o) {
  const double f_distance = ramp_down(object.distance, o.distance_full, o.distance_zero);
  const double f_angle = std::isnan(object.view_angle)
                             ? 1.0
                             : ramp_down(object.view_angle, o.angle_full, o.angle_zero);
  const double f_visible = 1.0 - ramp_down(object.visible_fraction, o.visible_zero, o.visible_full);
  const double f_size = object.pixel_area <= 0.0
                            ? 0.0
                            : 1.0 - ramp_down(std::log(object.pixel_area), std::log(o.area_zero),
                                              std::log(o.area_full));
  return o.max_probability * f_distance * f_angle * f_visible * f_size;
}

DetectorResult<SimDetector> SimDetector::create(const SimDetectorOptions& options) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  return SimDetector(options);
}

DetectorResult<std::vector<Detection>> SimDetector::detect(const DetectorFrame& frame) {
  const cv::Size size = frame.size_of();
  if (size.width <= 0 || size.height <= 0) {
    return fail(DetectorError::kInvalidInput, "sim: the frame has no size ({}x{})", size.width,
                size.height);
  }
  const double w = size.width;
  const double h = size.height;
  std::vector<Detection> out;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);

  for (const ObjectInView& object : frame.ground_truth) {
    const double p = detection_probability(object, options_);
    // One uniform draw per object whatever p is, so that the sequence of draws (and with it every
    // later detection) does not depend on the probabilities of earlier objects.
    const double u = unit(rng_);
    const double jitter[4] = {gauss(rng_), gauss(rng_), gauss(rng_), gauss(rng_)};
    if (u >= p) continue;
    const double sx = options_.box_jitter * object.box.width;
    const double sy = options_.box_jitter * object.box.height;
    const double x0 = std::clamp(object.box.x_min + sx * jitter[0], 0.0, w);
    const double y0 = std::clamp(object.box.y_min + sy * jitter[1], 0.0, h);
    const double x1 = std::clamp(object.box.x_max() + sx * jitter[2], 0.0, w);
    const double y1 = std::clamp(object.box.y_max() + sy * jitter[3], 0.0, h);
    if (x1 - x0 < 1.0 || y1 - y0 < 1.0) continue;
    Detection d;
    d.box = {x0, y0, x1 - x0, y1 - y0};
    d.class_name = object.class_name;
    d.score = p;
    d.truth_id = object.id;
    out.push_back(std::move(d));
  }

  const double mean_fp = options_.false_positives_per_frame * (w * h) / kReferenceArea;
  if (mean_fp > 0.0) {
    std::poisson_distribution<int> count(mean_fp);
    const int n = count(rng_);
    std::uniform_int_distribution<std::size_t> pick(0, options_.false_positive_classes.size() - 1);
    std::uniform_real_distribution<double> side(options_.fp_min_size, options_.fp_max_size);
    std::uniform_real_distribution<double> score(options_.fp_score_min, options_.fp_score_max);
    for (int i = 0; i < n; ++i) {
      const std::size_t c = pick(rng_);
      const double bw = std::min(side(rng_), w);
      const double bh = std::min(side(rng_), h);
      const double x0 = unit(rng_) * (w - bw);
      const double y0 = unit(rng_) * (h - bh);
      Detection d;
      d.box = {x0, y0, bw, bh};
      d.class_name = options_.false_positive_classes[c];
      d.score = score(rng_);
      out.push_back(std::move(d));
    }
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Detection& a, const Detection& b) { return a.score > b.score; });
  return out;
}

}  // namespace vantage::perception
