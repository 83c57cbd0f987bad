#include <algorithm>
#include <cmath>

#include <vantage/perception/sim_detector.hpp>

namespace vantage::perception {
namespace {

constexpr double kReferenceArea = 640.0 * 480.0;

double ramp_down(double x, double full, double zero) {
  if (x <= full) return 1.0;
  if (x >= zero) return 0.0;
  return (zero - x) / (zero - full);
}

bool in_unit(double v) {
  return v >= 0.0 && v <= 1.0;
}

}  // namespace

DetectorResult<void> SimDetectorOptions::validate() const {
  if (!in_unit(max_probability)) {
    return fail(DetectorError::kInvalidOptions, "sim: max_probability {} not in [0, 1]",
                max_probability);
  }
  if (!(distance_full >= 0.0 && distance_full < distance_zero)) {
    return fail(DetectorError::kInvalidOptions,
                "sim: need 0 <= distance_full ({}) < distance_zero ({})", distance_full,
                distance_zero);
  }
  if (!(angle_full >= 0.0 && angle_full < angle_zero)) {
    return fail(DetectorError::kInvalidOptions, "sim: need 0 <= angle_full ({}) < angle_zero ({})",
                angle_full, angle_zero);
  }
  if (!(in_unit(visible_zero) && in_unit(visible_full) && visible_zero < visible_full)) {
    return fail(DetectorError::kInvalidOptions,
                "sim: need 0 <= visible_zero ({}) < visible_full ({}) <= 1", visible_zero,
                visible_full);
  }
  if (!(area_zero > 0.0 && area_zero < area_full)) {
    return fail(DetectorError::kInvalidOptions, "sim: need 0 < area_zero ({}) < area_full ({})",
                area_zero, area_full);
  }
  if (!(box_jitter >= 0.0 && box_jitter <= 1.0)) {
    return fail(DetectorError::kInvalidOptions, "sim: box_jitter {} not in [0, 1]", box_jitter);
  }
  if (!(false_positives_per_frame >= 0.0)) {
    return fail(DetectorError::kInvalidOptions, "sim: false_positives_per_frame {} is negative",
                false_positives_per_frame);
  }
  if (false_positives_per_frame > 0.0 && false_positive_classes.empty()) {
    return fail(DetectorError::kInvalidOptions,
                "sim: false positives requested but false_positive_classes is empty");
  }
  if (!(fp_min_size >= 1.0 && fp_min_size <= fp_max_size)) {
    return fail(DetectorError::kInvalidOptions,
                "sim: need 1 <= fp_min_size ({}) <= fp_max_size ({})", fp_min_size, fp_max_size);
  }
  if (!(in_unit(fp_score_min) && in_unit(fp_score_max) && fp_score_min <= fp_score_max)) {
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
