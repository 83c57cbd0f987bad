#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>

#include <opencv2/core.hpp>

#include <vantage/base/options.hpp>
#include <vantage/base/pose2.hpp>
#include <vantage/perception/panorama_detection.hpp>

namespace vantage::perception {
namespace {

// Distance from the origin to the segment a-b.
double origin_distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp(-a.dot(d) / len2, 0.0, 1.0) : 0.0;
  return (a + t * d).norm();
}

// Whether the origin lies inside (or on) the convex polygon `corners` (either orientation).
bool contains_origin(const std::array<Eigen::Vector2d, 4>& corners) {
  bool positive = false, negative = false;
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const Eigen::Vector2d& a = corners[i];
    const Eigen::Vector2d& b = corners[(i + 1) % corners.size()];
    // Cross product of the edge a->b with a->origin.
    const double cross = (b - a).x() * (-a.y()) - (b - a).y() * (-a.x());
    if (cross > 0.0) positive = true;
    if (cross < 0.0) negative = true;
  }
  return !(positive && negative);
}

// A column range [x0, x1) of the wrapped panorama (x0 in [0, columns)) cut at the seam: the
// larger part, in [0, columns].
std::pair<double, double> cut_at_seam(double x0, double x1, double columns) {
  if (x1 <= columns) return {x0, x1};
  const double before = columns - x0;
  const double after = x1 - columns;
  if (before >= after) return {x0, columns};
  return {0.0, after};
}

}  // namespace

PixelToPoint cylindrical_unprojector(const mapping::CylindricalProjection& projection) {
  return [projection](int u, int v, double depth) -> std::optional<Eigen::Vector3d> {
    if (u < 0 || u >= projection.columns || v < 0 || v >= projection.rows || !(depth > 0.0)) {
      return std::nullopt;
    }
    return projection.ray(u, v) * depth;
  };
}

std::optional<PixelBox> project_box(const Box3& box,
                                    const mapping::CylindricalProjection& projection,
                                    const Eigen::Isometry3d& map_from_panorama) {
  if (projection.columns <= 0 || projection.rows <= 0) return std::nullopt;
  const Eigen::Isometry3d panorama_from_map = map_from_panorama.inverse();
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  const double hx = 0.5 * box.size.x(), hy = 0.5 * box.size.y();
  const double z_bottom_map = box.center.z() - 0.5 * box.size.z();
  const double z_top_map = box.center.z() + 0.5 * box.size.z();
  // Footprint corners, counter-clockwise in the box frame.
  const std::array<Eigen::Vector2d, 4> local = {Eigen::Vector2d(hx, hy), Eigen::Vector2d(-hx, hy),
                                                Eigen::Vector2d(-hx, -hy),
                                                Eigen::Vector2d(hx, -hy)};
  std::array<Eigen::Vector2d, 4> corners;
  double z_bottom = 0.0, z_top = 0.0;
  for (std::size_t i = 0; i < local.size(); ++i) {
    const Eigen::Vector2d m(box.center.x() + c * local[i].x() - s * local[i].y(),
                            box.center.y() + s * local[i].x() + c * local[i].y());
    const Eigen::Vector3d bottom = panorama_from_map * Eigen::Vector3d(m.x(), m.y(), z_bottom_map);
    const Eigen::Vector3d top = panorama_from_map * Eigen::Vector3d(m.x(), m.y(), z_top_map);
    corners[i] = bottom.head<2>();
    z_bottom += 0.25 * bottom.z();
    z_top += 0.25 * top.z();
  }
  if (contains_origin(corners)) return std::nullopt;

  double rho_min = std::numeric_limits<double>::infinity();
  double rho_max = 0.0;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < corners.size(); ++i) {
    rho_min = std::min(rho_min, origin_distance(corners[i], corners[(i + 1) % corners.size()]));
    rho_max = std::max(rho_max, corners[i].norm());
    centre += 0.25 * corners[i];
  }
  if (!(rho_min > 0.0)) return std::nullopt;

  // Seen from outside a convex footprint, the azimuth extremes are at corners and span < pi.
  const double az_centre = std::atan2(centre.y(), centre.x());
  double d_min = 0.0, d_max = 0.0;
  for (const Eigen::Vector2d& p : corners) {
    const double d = angle_diff(std::atan2(p.y(), p.x()), az_centre);
    d_min = std::min(d_min, d);
    d_max = std::max(d_max, d);
  }
  const double step = projection.step();
  const double columns = projection.columns;
  double x0 = (std::numbers::pi - (az_centre + d_max)) / step;
  double x1 = (std::numbers::pi - (az_centre + d_min)) / step;
  const double wraps = std::floor(x0 / columns);
  x0 -= wraps * columns;
  x1 -= wraps * columns;
  std::tie(x0, x1) = cut_at_seam(x0, x1, columns);

  // The highest unit-cylinder height is the top edge at its nearest (above the panorama
  // centre) or farthest (below it) footprint point; the lowest likewise for the bottom edge.
  const double h_top = z_top / (z_top > 0.0 ? rho_min : rho_max);
  const double h_bottom = z_bottom / (z_bottom < 0.0 ? rho_min : rho_max);
  const double y0 = std::clamp((projection.top - h_top) / step, 0.0, double(projection.rows));
  const double y1 = std::clamp((projection.top - h_bottom) / step, 0.0, double(projection.rows));
  if (!(x1 > x0) || !(y1 > y0)) return std::nullopt;
  return PixelBox{x0, y0, x1 - x0, y1 - y0};
}

std::vector<ObjectInView> panorama_ground_truth(std::span<const GroundTruthFrame> frames,
                                                const mapping::CylindricalProjection& projection,
                                                const Eigen::Isometry3d& map_from_panorama,
                                                const SimDetectorOptions& model) {
  struct Best {
    const GroundTruthObservation* observation = nullptr;
    double probability = -1.0;
  };
  std::vector<Best> best;
  std::unordered_map<int, std::size_t> index;
  for (const GroundTruthFrame& frame : frames) {
    for (const GroundTruthObservation& o : frame.objects) {
      const double p = detection_probability(o.view, model);
      const auto [it, inserted] = index.emplace(o.view.id, best.size());
      if (inserted) best.push_back({});
      Best& b = best[it->second];
      if (p > b.probability) b = {&o, p};
    }
  }
  std::vector<ObjectInView> out;
  out.reserve(best.size());
  for (const Best& b : best) {
    const auto box = project_box(b.observation->world_box, projection, map_from_panorama);
    if (!box) continue;
    ObjectInView v = b.observation->view;
    v.box = *box;
    out.push_back(std::move(v));
  }
  return out;
}

void GroundTruthBuffer::add(GroundTruthFrame frame) {
  auto it = std::lower_bound(frames_.begin(), frames_.end(), frame.stamp,
                             [](const GroundTruthFrame& f, Time stamp) { return f.stamp < stamp; });
  if (it != frames_.end() && it->stamp == frame.stamp) {
    *it = std::move(frame);
  } else {
    frames_.insert(it, std::move(frame));
  }
  const Time oldest = frames_.back().stamp - keep_;
  while (!frames_.empty() && frames_.front().stamp < oldest) frames_.pop_front();
}

std::vector<GroundTruthFrame> GroundTruthBuffer::window(Time from, Time to) const {
  std::vector<GroundTruthFrame> out;
  for (const GroundTruthFrame& f : frames_) {
    if (f.stamp >= from && f.stamp <= to) out.push_back(f);
  }
  return out;
}

const options::Schema<PanoramaTiling>& PanoramaTiling::schema() {
  static const options::Schema<PanoramaTiling> s = [] {
    options::Schema<PanoramaTiling> o;
    o.add("tile_columns", &PanoramaTiling::tile_columns, {0, 1 << 20}, "",
          "Columns per tile for saliency and dnn; 0 = the whole panorama at once")
        .add("overlap_columns", &PanoramaTiling::overlap_columns, {0, 1 << 20}, "",
             "Columns shared by neighbouring tiles");
    return o;
  }();
  return s;
}

DetectorResult<void> PanoramaTiling::validate() const {
  if (auto e = schema().check_fields(*this)) {
    return fail(DetectorError::kInvalidOptions, "tiling.{}", *e);
  }
  if (tile_columns > 0 && overlap_columns >= tile_columns) {
    return fail(DetectorError::kInvalidOptions,
                "tiling: overlap_columns ({}) must be smaller than tile_columns ({})",
                overlap_columns, tile_columns);
  }
  return {};
}

DetectorResult<std::vector<Detection>> detect_panorama(Detector& detector, const cv::Mat& rgb,
                                                       const PanoramaTiling& tiling) {
  if (auto ok = tiling.validate(); !ok) return std::unexpected(ok.error());
  if (rgb.empty() || rgb.type() != CV_8UC3) {
    return fail(DetectorError::kInvalidInput,
                "panorama detection needs a non-empty rgb8 (CV_8UC3) image, got {}x{} of type {}",
                rgb.cols, rgb.rows, rgb.type());
  }
  const auto best_first = [](std::vector<Detection>& detections) {
    std::stable_sort(detections.begin(), detections.end(),
                     [](const Detection& a, const Detection& b) { return a.score > b.score; });
  };
  const int columns = rgb.cols;
  if (tiling.tile_columns == 0 || tiling.tile_columns >= columns) {
    DetectorFrame frame;
    frame.rgb = rgb;
    auto found = detector.detect(frame);
    if (found) best_first(*found);
    return found;
  }
  const int tile = tiling.tile_columns;
  const int core = tile - tiling.overlap_columns;
  const int tiles = (columns + core - 1) / core;
  const double half_overlap = 0.5 * tiling.overlap_columns;
  cv::Mat extended;
  cv::hconcat(rgb, rgb.colRange(0, tile), extended);
  const auto start_of = [&](int k) {
    return static_cast<int>(static_cast<std::int64_t>(k) * columns / tiles);
  };

  std::vector<Detection> out;
  for (int k = 0; k < tiles; ++k) {
    const int start = start_of(k);
    const double keep_from = start + half_overlap;
    const double keep_to = start_of(k + 1) + half_overlap;
    DetectorFrame frame;
    frame.rgb = extended.colRange(start, start + tile).clone();
    auto found = detector.detect(frame);
    if (!found) return std::unexpected(found.error());
    for (Detection& d : *found) {
      const double centre = start + d.box.center().x;
      if (centre < keep_from || centre >= keep_to) continue;
      // Columns of the box in extended coordinates, then in the panorama, cut at the seam.
      const double e0 = start + d.box.x_min;
      const double e1 = start + d.box.x_max();
      const double base = e0 >= columns ? columns : 0.0;
      const auto [p0, p1] = cut_at_seam(e0 - base, e1 - base, columns);
      // Where the kept part lies in extended coordinates (after the seam when it was cut off
      // from the part before it).
      const double kept_from = (p0 == 0.0 && e0 - base > 0.0) ? columns + base : p0 + base;
      d.box.x_min = p0;
      d.box.width = p1 - p0;
      if (d.has_mask()) {
        const int roi_x = d.mask_roi.x + start;
        const int c0 = std::max(roi_x, static_cast<int>(std::floor(kept_from)));
        const int c1 =
            std::min(roi_x + d.mask_roi.width, static_cast<int>(std::ceil(kept_from + (p1 - p0))));
        if (c1 <= c0) {
          d.mask = cv::Mat();
          d.mask_roi = cv::Rect();
        } else {
          d.mask = d.mask.colRange(c0 - roi_x, c1 - roi_x).clone();
          d.mask_roi =
              cv::Rect(c0 >= columns ? c0 - columns : c0, d.mask_roi.y, c1 - c0, d.mask_roi.height);
        }
      }
      out.push_back(std::move(d));
    }
  }
  best_first(out);
  return out;
}

}  // namespace vantage::perception
