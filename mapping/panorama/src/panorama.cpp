#include <algorithm>
#include <cmath>

#include <vantage/base/options.hpp>
#include <vantage/base/pose2.hpp>
#include <vantage/mapping/panorama.hpp>

#include "fast_atan2.hpp"

namespace vantage::mapping {

namespace {

constexpr double kPi = std::numbers::pi;
// Cylinder distances are stored as 16-bit millimetres.
constexpr double kMaxStoredMetres = 65.535;

double optical_axis_yaw(const Eigen::Isometry3d& camera_pose) {
  const Eigen::Vector3d z = camera_pose.linear().col(2);
  return std::atan2(z.y(), z.x());
}

// One camera row in the panorama frame: the camera ray of pixel u is
// (ray_x[u], ray_y, 1), rotated r0 * ray_x[u] + base, scaled by the depth and shifted by t.
struct RowGeometry {
  const float* ray_x;
  float r0x, r0y, r0z;
  float bx, by, bz;
  float tx, ty, tz;
  float top, per_radian;
  float d_min, d_max;  // millimetres
  float rows;
};

// The panorama row, column and cylinder distance of every pixel of a camera row (row -1: not
// used), without branches so that it vectorises; built for AVX2 too, chosen at run time (both
// give identical results: only correctly rounded operations, no contraction).
__attribute__((target_clones("avx2", "default"))) void map_row(const RowGeometry& g,
                                                               const std::uint16_t* depth,
                                                               int width, float* rho_out,
                                                               int* row_out, int* column_out) {
  constexpr float kPiF = std::numbers::pi_v<float>;
  for (int u = 0; u < width; ++u) {
    const float mm = depth[u];
    const float z = mm * 1e-3f;
    const float px = z * (g.ray_x[u] * g.r0x + g.bx) + g.tx;
    const float py = z * (g.ray_x[u] * g.r0y + g.by) + g.ty;
    const float pz = z * (g.ray_x[u] * g.r0z + g.bz) + g.tz;
    const float rho2 = px * px + py * py;
    const float rho = std::sqrt(rho2);
    const float row_f = (g.top - pz / std::max(rho, 1e-2f)) * g.per_radian;
    const float column_f = (kPiF - fast_atan2(py, px)) * g.per_radian;
    // Non-short-circuit '&' keeps the loop free of branches. On the axis (rho2 small) there is
    // no azimuth.
    const bool valid =
        (mm >= g.d_min) & (mm <= g.d_max) & (rho2 >= 1e-4f) & (row_f >= 0.0f) & (row_f < g.rows);
    const int row = static_cast<int>(std::min(std::max(row_f, -1.0f), g.rows));
    row_out[u] = valid ? row : -1;
    column_out[u] = static_cast<int>(column_f);
    rho_out[u] = rho;
  }
}

}  // namespace

Eigen::Vector3d CylindricalProjection::ray(int column, int row) const {
  const double a = azimuth(column);
  return {std::cos(a), std::sin(a), height(row)};
}

Result<CylindricalProjection, PanoramaError> CylindricalProjection::from_fov(int columns,
                                                                             double elevation_min,
                                                                             double elevation_max) {
  using E = PanoramaError;
  if (columns < 8 || columns > 65536) {
    return fail(E::kInvalidOptions, "panorama: columns must be in [8, 65536], got {}", columns);
  }
  constexpr double kLimit = 1.4;  // 80 degrees; the cylinder height grows as tan(elevation)
  if (!(elevation_min >= -kLimit && elevation_min < elevation_max && elevation_max <= kLimit)) {
    return fail(
        E::kInvalidOptions,
        "panorama: need -1.4 <= elevation_min < elevation_max <= 1.4 radians, got {} and {}",
        elevation_min, elevation_max);
  }
  CylindricalProjection p;
  p.columns = columns;
  p.top = std::tan(elevation_max);
  const double span = (p.top - std::tan(elevation_min)) / p.step();
  p.rows = std::max(1, static_cast<int>(std::ceil(span - 1e-9)));
  if (p.rows > 65536) {
    return fail(E::kInvalidOptions, "panorama: {} rows are too many; use fewer columns", p.rows);
  }
  return p;
}

std::optional<Eigen::Vector3d> Panorama::point(int column, int row) const {
  const std::uint16_t mm = depth.at<std::uint16_t>(row, column);
  if (mm == 0) return std::nullopt;
  return projection.ray(column, row) * (mm * 1e-3);
}

std::size_t Panorama::image_bytes() const {
  return rgb.total() * rgb.elemSize() + depth.total() * depth.elemSize();
}

const options::Schema<PanoramaOptions>& PanoramaOptions::schema() {
  using O = PanoramaOptions;
  static const options::Schema<O> s = [] {
    options::Schema<O> s;
    s.add("columns", &O::columns, {8, 65536}, "", "Panorama pixels over 360 degrees")
        .add("elevation_min", &O::elevation_min, {-1.4, 1.4}, "rad", "Lower edge of the panorama")
        .add("elevation_max", &O::elevation_max, {-1.4, 1.4}, "rad", "Upper edge of the panorama")
        // Cylinder distances stay below the 16-bit millimetre limit for any pixel of a camera
        // up to 120 deg wide when depths stay below 30 m.
        .add("min_depth", &O::min_depth, {0.0, 30.0, true}, "m",
             "Depth along the optical axis below which readings are dropped")
        .add("max_depth", &O::max_depth, {0.0, 30.0}, "m",
             "Depth along the optical axis beyond which readings are dropped")
        .add("fusion_tolerance", &O::fusion_tolerance, {0.0, 0.49}, "",
             "Relative depth band within which samples of one panorama pixel are averaged")
        .add("min_frame_spacing", &O::min_frame_spacing, {0.0, kPi}, "rad",
             "Camera yaw between stitched frames (0 = all)")
        .add("fill_holes", &O::fill_holes,
             "Fill single-pixel gaps between two agreeing neighbours");
    return s;
  }();
  return s;
}

Result<void, PanoramaError> PanoramaOptions::validate() const {
  using E = PanoramaError;
  const PanoramaOptions& o = *this;
  if (auto e = schema().check_fields(o)) {
    return fail(E::kInvalidOptions, "panorama: {}", *e);
  }
  if (auto p = CylindricalProjection::from_fov(o.columns, o.elevation_min, o.elevation_max); !p) {
    return std::unexpected(p.error());
  }
  if (!(o.min_depth < o.max_depth)) {
    return fail(E::kInvalidOptions,
                "panorama: need 0 < min_depth < max_depth <= 30 m, got {} and {}", o.min_depth,
                o.max_depth);
  }
  if (o.frame_id.empty()) return fail(E::kInvalidOptions, "panorama: frame_id must not be empty");
  return {};
}

Result<PanoramaBuilder, PanoramaError> PanoramaBuilder::create(const PinholeCamera& camera,
                                                               const Eigen::Isometry3d& centre,
                                                               const PanoramaOptions& options) {
  using E = PanoramaError;
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  if (camera.width <= 0 || camera.height <= 0 || !(camera.fx > 0.0) || !(camera.fy > 0.0) ||
      !std::isfinite(camera.cx) || !std::isfinite(camera.cy)) {
    return fail(E::kInvalidOptions, "panorama: invalid camera intrinsics ({}x{}, fx {}, fy {})",
                camera.width, camera.height, camera.fx, camera.fy);
  }
  if (std::hypot(0.5 * camera.width / camera.fx, 0.5 * camera.height / camera.fy) > 1.8) {
    return fail(E::kInvalidOptions, "panorama: camera field of view too wide (fx {}, fy {})",
                camera.fx, camera.fy);
  }
  if (!centre.matrix().allFinite()) {
    return fail(E::kInvalidOptions, "panorama: the centre pose is not finite");
  }
  PanoramaBuilder b;
  b.camera_ = camera;
  b.options_ = options;
  b.projection_ = *CylindricalProjection::from_fov(options.columns, options.elevation_min,
                                                   options.elevation_max);
  const Pose2 planar = Pose2::from_isometry3(centre);
  b.centre_ = Eigen::Translation3d(centre.translation()) *
              Eigen::AngleAxisd(planar.yaw, Eigen::Vector3d::UnitZ());
  const auto width = static_cast<std::size_t>(camera.width);
  for (int u = 0; u < camera.width; ++u) {
    b.ray_x_.push_back(static_cast<float>(camera.unproject(u, 0, 1.0).x()));
  }
  for (int v = 0; v < camera.height; ++v) {
    b.ray_y_.push_back(static_cast<float>(camera.unproject(0, v, 1.0).y()));
  }
  b.inverse_count_[0] = 0.0f;
  for (std::size_t n = 1; n < b.inverse_count_.size(); ++n) {
    b.inverse_count_[n] = 1.0f / static_cast<float>(n);
  }
  b.row_rho_.resize(width);
  b.row_index_.resize(width);
  b.row_column_.resize(width);
  b.far_depth_.assign(
      width, static_cast<std::uint16_t>(std::min(std::floor(options.max_depth * 1000.0), 65535.0)));
  b.far_rho_.resize(width);
  b.far_index_.resize(width);
  b.far_column_.resize(width);
  b.tiles_across_ = (b.projection_.columns + kTileColumns - 1) / kTileColumns;
  const int tiles_down = (b.projection_.rows + kTileRows - 1) / kTileRows;
  b.samples_.resize(static_cast<std::size_t>(b.tiles_across_) *
                    static_cast<std::size_t>(tiles_down) * kTileRows * kTileColumns);
  b.colour_only_.resize(b.samples_.size());
  return b;
}

bool PanoramaBuilder::would_use(const Eigen::Isometry3d& camera_pose) const {
  // A relative slack keeps frames taken exactly min_frame_spacing apart (up to rounding).
  return frames_used_ == 0 || !(options_.min_frame_spacing > 0.0) ||
         std::abs(angle_diff(optical_axis_yaw(camera_pose), last_used_yaw_)) >=
             options_.min_frame_spacing * (1.0 - 1e-3);
}

bool PanoramaBuilder::skip_frame(Time stamp, const Eigen::Isometry3d& camera_pose) {
  const double yaw = optical_axis_yaw(camera_pose);
  if (have_frame_) swept_yaw_ += std::abs(angle_diff(yaw, last_yaw_));
  last_yaw_ = yaw;
  last_stamp_ = std::max(last_stamp_, stamp);
  have_frame_ = true;
  return would_use(camera_pose);
}

Result<bool, PanoramaError> PanoramaBuilder::add_frame(const RgbdFrame& frame) {
  using E = PanoramaError;
  const cv::Size size(camera_.width, camera_.height);
  if (frame.depth.type() != CV_16UC1 || frame.depth.size() != size) {
    return fail(E::kBadFrame, "panorama: depth must be CV_16UC1 {}x{} (mm), got type {} {}x{}",
                size.width, size.height, frame.depth.type(), frame.depth.cols, frame.depth.rows);
  }
  if (frame.rgb.type() != CV_8UC3 || frame.rgb.size() != size) {
    return fail(E::kBadFrame, "panorama: rgb must be CV_8UC3 {}x{}, got type {} {}x{}", size.width,
                size.height, frame.rgb.type(), frame.rgb.cols, frame.rgb.rows);
  }
  if (!frame.camera_pose.matrix().allFinite()) {
    return fail(E::kBadFrame, "panorama: frame at {} has a non-finite camera pose",
                frame.stamp.to_string());
  }
  if (!skip_frame(frame.stamp, frame.camera_pose)) return false;
  const double yaw = optical_axis_yaw(frame.camera_pose);
  last_used_yaw_ = yaw;
  if (frames_used_ == 0) first_stamp_ = frame.stamp;
  ++frames_used_;

  const Eigen::Isometry3d to_panorama = centre_.inverse() * frame.camera_pose;
  const Eigen::Matrix3f rot = to_panorama.linear().cast<float>();
  const Eigen::Vector3f trans = to_panorama.translation().cast<float>();
  const auto d_min = static_cast<float>(std::ceil(options_.min_depth * 1000.0));
  const auto d_max = static_cast<float>(std::floor(options_.max_depth * 1000.0));
  const int columns = projection_.columns;
  const float rows = static_cast<float>(projection_.rows);
  const auto per_radian = static_cast<float>(columns / (2.0 * kPi));
  const auto top = static_cast<float>(projection_.top);
  const auto near_factor = static_cast<float>(1.0 - options_.fusion_tolerance);
  const auto far_factor = static_cast<float>(1.0 + options_.fusion_tolerance);
  const int width = camera_.width;
  const float* ray_x = ray_x_.data();
  float* rho_out = row_rho_.data();
  int* row_out = row_index_.data();
  int* column_out = row_column_.data();

  for (int v = 0; v < camera_.height; ++v) {
    const auto* depth = frame.depth.ptr<std::uint16_t>(v);
    const auto* colour = frame.rgb.ptr<cv::Vec3b>(v);
    // The camera ray of pixel (u, v) is (ray_x[u], ray_y[v], 1): rotated, x * col0 + base.
    const Eigen::Vector3f base = ray_y_[static_cast<std::size_t>(v)] * rot.col(1) + rot.col(2);
    const RowGeometry geometry{ray_x,    rot(0, 0),  rot(1, 0), rot(2, 0), base.x(),
                               base.y(), base.z(),   trans.x(), trans.y(), trans.z(),
                               top,      per_radian, d_min,     d_max,     rows};
    map_row(geometry, depth, width, rho_out, row_out, column_out);
    bool without_depth = false;
    for (int u = 0; u < width; ++u) {
      without_depth = without_depth || depth[u] < d_min || depth[u] > d_max;
    }
    if (without_depth) {
      RowGeometry far = geometry;
      far.d_min = 0.0f;
      far.d_max = 65535.0f;
      map_row(far, far_depth_.data(), width, far_rho_.data(), far_index_.data(),
              far_column_.data());
      for (int u = 0; u < width; ++u) {
        if ((depth[u] >= d_min && depth[u] <= d_max) || far_index_[u] < 0) continue;
        int column = far_column_[u];
        column = std::clamp(column >= columns ? column - columns : column, 0, columns - 1);
        ColourSample& s = colour_only_[sample_index(far_index_[u], column)];
        if (s.count >= 255) continue;
        const cv::Vec3b& c = colour[u];
        s = {static_cast<std::uint16_t>(s.count + 1), static_cast<std::uint16_t>(s.r + c[0]),
             static_cast<std::uint16_t>(s.g + c[1]), static_cast<std::uint16_t>(s.b + c[2])};
      }
    }
    for (int u = 0; u < width; ++u) {
      if (row_out[u] < 0) continue;
      int column = column_out[u];
      column = std::clamp(column >= columns ? column - columns : column, 0, columns - 1);
      Sample& s = samples_[sample_index(row_out[u], column)];
      const float rho = rho_out[u];
      const cv::Vec3b& c = colour[u];
      if (s.count == 0 || rho < s.nearest * near_factor) {
        s = {rho, rho, 1, c[0], c[1], c[2]};
      } else if (rho <= s.nearest * far_factor && s.count < 255) {
        s.nearest = std::min(s.nearest, rho);
        s.sum += rho;
        ++s.count;
        s.r = static_cast<std::uint16_t>(s.r + c[0]);
        s.g = static_cast<std::uint16_t>(s.g + c[1]);
        s.b = static_cast<std::uint16_t>(s.b + c[2]);
      }
    }
  }
  return true;
}

Result<Panorama, PanoramaError> PanoramaBuilder::finish() const {
  if (frames_used_ == 0) {
    return fail(PanoramaError::kNoFrames, "panorama: no frame was stitched");
  }
  Panorama out;
  out.stamp = first_stamp_;
  out.end_stamp = std::max(first_stamp_, last_stamp_);
  out.frame_id = options_.frame_id;
  out.pose = centre_;
  out.projection = projection_;
  out.frame_count = static_cast<int>(frames_used_);
  const int rows = projection_.rows, columns = projection_.columns;
  out.rgb = cv::Mat(rows, columns, CV_8UC3, cv::Scalar::all(0));
  out.depth = cv::Mat(rows, columns, CV_16UC1, cv::Scalar::all(0));
  constexpr auto kMaxMillimetres = static_cast<float>(kMaxStoredMetres * 1000.0);
  // Tile by tile, the order of the samples in memory.
  const Sample* s = samples_.data();
  const ColourSample* colour_only = colour_only_.data();
  for (int r0 = 0; r0 < rows; r0 += kTileRows) {
    for (int c0 = 0; c0 < columns; c0 += kTileColumns) {
      for (int r = r0; r < r0 + kTileRows; ++r) {
        if (r >= rows) {
          s += kTileColumns;
          colour_only += kTileColumns;
          continue;
        }
        auto* depth = out.depth.ptr<std::uint16_t>(r);
        auto* colour = out.rgb.ptr<cv::Vec3b>(r);
        for (int c = c0; c < c0 + kTileColumns; ++c, ++s, ++colour_only) {
          if (c >= columns) continue;
          if (s->count == 0) {
            if (colour_only->count == 0) continue;
            const float inverse = inverse_count_[colour_only->count];
            colour[c] = cv::Vec3b(static_cast<std::uint8_t>(colour_only->r * inverse + 0.5f),
                                  static_cast<std::uint8_t>(colour_only->g * inverse + 0.5f),
                                  static_cast<std::uint8_t>(colour_only->b * inverse + 0.5f));
            continue;
          }
          const float inverse = inverse_count_[s->count];
          const float mm = std::min(s->sum * inverse * 1000.0f, kMaxMillimetres);
          depth[c] = static_cast<std::uint16_t>(mm + 0.5f);
          colour[c] = cv::Vec3b(static_cast<std::uint8_t>(s->r * inverse + 0.5f),
                                static_cast<std::uint8_t>(s->g * inverse + 0.5f),
                                static_cast<std::uint8_t>(s->b * inverse + 0.5f));
        }
      }
    }
  }
  if (!options_.fill_holes) return out;

  // Single-pixel gaps (a rounding artefact of forward mapping) between two agreeing neighbours,
  // judged on the unfilled image. Columns wrap around.
  const cv::Mat depth0 = out.depth.clone();
  const cv::Mat rgb0 = out.rgb.clone();
  const double tolerance = options_.fusion_tolerance;
  const auto agree = [&](std::uint16_t a, std::uint16_t b) {
    return a != 0 && b != 0 && std::abs(a - b) <= tolerance * std::min(a, b);
  };
  const auto fill = [&](int r, int c, int r1, int c1, int r2, int c2) {
    const std::uint16_t a = depth0.at<std::uint16_t>(r1, c1), b = depth0.at<std::uint16_t>(r2, c2);
    if (!agree(a, b)) return false;
    out.depth.at<std::uint16_t>(r, c) = static_cast<std::uint16_t>((a + b + 1) / 2);
    const cv::Vec3b& x = rgb0.at<cv::Vec3b>(r1, c1);
    const cv::Vec3b& y = rgb0.at<cv::Vec3b>(r2, c2);
    out.rgb.at<cv::Vec3b>(r, c) = cv::Vec3b(static_cast<std::uint8_t>((x[0] + y[0] + 1) / 2),
                                            static_cast<std::uint8_t>((x[1] + y[1] + 1) / 2),
                                            static_cast<std::uint8_t>((x[2] + y[2] + 1) / 2));
    return true;
  };
  for (int r = 0; r < rows; ++r) {
    const auto* d = depth0.ptr<std::uint16_t>(r);
    for (int c = 0; c < columns; ++c) {
      if (d[c] != 0) continue;
      if (fill(r, c, r, (c + columns - 1) % columns, r, (c + 1) % columns)) continue;
      if (r > 0 && r + 1 < rows) fill(r, c, r - 1, c, r + 1, c);
    }
  }
  return out;
}

std::vector<ColoredPoint> panorama_points(const Panorama& panorama, int stride) {
  std::vector<ColoredPoint> out;
  stride = std::max(stride, 1);
  const CylindricalProjection& proj = panorama.projection;
  for (int r = 0; r < proj.rows; r += stride) {
    const auto* depth = panorama.depth.ptr<std::uint16_t>(r);
    const auto* colour = panorama.rgb.ptr<cv::Vec3b>(r);
    for (int c = 0; c < proj.columns; c += stride) {
      if (depth[c] == 0) continue;
      const Eigen::Vector3d p = panorama.pose * (proj.ray(c, r) * (depth[c] * 1e-3));
      out.push_back({p.cast<float>(), colour[c][0], colour[c][1], colour[c][2]});
    }
  }
  return out;
}

}  // namespace vantage::mapping
