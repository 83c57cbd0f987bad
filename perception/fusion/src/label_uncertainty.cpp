#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>

#include <vantage/base/options.hpp>
#include <vantage/grid/line_iterator.hpp>
#include <vantage/perception/label_uncertainty.hpp>

namespace vantage::perception {
namespace {

void check(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "vantage::perception: invariant violated: %s\n", what);
    std::abort();
  }
}

double entropy_term(double p) {
  return p > 0.0 ? -p * std::log(p) : 0.0;
}

}  // namespace

double voxel_uncertainty(const VoxelLabels& labels) {
  if (labels.empty()) return 0.0;
  double sum = 0.0;
  for (const LabelConfidence& e : labels.entries()) sum += std::max(0.0f, e.confidence);
  const double z = std::max(1.0, sum);
  double h = 0.0;
  double assigned = 0.0;
  for (const LabelConfidence& e : labels.entries()) {
    const double p = std::max(0.0f, e.confidence) / z;
    assigned += p;
    h += entropy_term(p);
  }
  h += entropy_term(std::max(0.0, 1.0 - assigned));
  return std::min(1.0, h / std::numbers::ln2);
}

LabelUncertaintyMap label_uncertainty_map(const LabelMap& map, const grid::GridGeometry& geometry) {
  LabelUncertaintyMap out;
  out.geometry = geometry;
  out.values.assign(geometry.cell_count(), 1.0f);
  std::vector<std::uint8_t> seen(geometry.cell_count(), 0);
  const double s = map.options().voxel_size;
  for (const std::int64_t packed : map.observed_columns()) {
    const auto x = static_cast<std::int32_t>(packed >> 32);
    const auto y = static_cast<std::int32_t>(static_cast<std::uint32_t>(packed & 0xffffffff));
    const grid::CellIndex c = geometry.cell_at({(x + 0.5) * s, (y + 0.5) * s});
    if (!geometry.contains(c)) continue;
    const std::size_t i = geometry.linear(c);
    if (seen[i] == 0) {
      seen[i] = 1;
      out.values[i] = 0.0f;
    }
  }
  for (const auto& [key, labels] : map.voxels()) {
    const Eigen::Vector3d p = map.center_of(key);
    const grid::CellIndex c = geometry.cell_at({p.x(), p.y()});
    if (!geometry.contains(c)) continue;
    const std::size_t i = geometry.linear(c);
    if (seen[i] == 0) continue;
    out.values[i] = std::max(out.values[i], static_cast<float>(voxel_uncertainty(labels)));
  }
  return out;
}

grid::OccupancyGrid uncertainty_to_grid(const LabelUncertaintyMap& uncertainty) {
  check(uncertainty.values.size() == uncertainty.geometry.cell_count(),
        "uncertainty_to_grid: values and geometry differ in size");
  grid::OccupancyGrid out(uncertainty.geometry, grid::kFree);
  for (std::size_t i = 0; i < out.cells.size(); ++i) {
    const double u = std::clamp(static_cast<double>(uncertainty.values[i]), 0.0, 1.0);
    out.cells[i] = static_cast<std::int8_t>(std::lround(100.0 * u));
  }
  return out;
}

LabelUncertaintyMap uncertainty_from_grid(const grid::OccupancyGrid& percent,
                                          const grid::GridGeometry& geometry) {
  check(percent.cells.size() == percent.geometry.cell_count(),
        "uncertainty_from_grid: cells and geometry differ in size");
  LabelUncertaintyMap out;
  out.geometry = geometry;
  out.values.assign(geometry.cell_count(), 1.0f);
  for (int y = 0; y < geometry.height; ++y) {
    for (int x = 0; x < geometry.width; ++x) {
      const grid::CellIndex source = percent.geometry.cell_at(geometry.center({x, y}));
      const int v = percent.value_or(source, grid::kUnknown);
      if (v >= 0) out.values[geometry.linear({x, y})] = std::min(100, v) / 100.0f;
    }
  }
  return out;
}

grid::GridGeometry label_map_bounds(const LabelMap& map, double resolution, double margin) {
  check(resolution > 0.0 && margin >= 0.0, "label_map_bounds: resolution > 0, margin >= 0");
  const double s = map.options().voxel_size;
  Eigen::Vector2d lo(std::numeric_limits<double>::infinity(),
                     std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  const auto extend = [&](double x, double y) {
    lo = lo.cwiseMin(Eigen::Vector2d(x, y));
    hi = hi.cwiseMax(Eigen::Vector2d(x + s, y + s));
  };
  for (const std::int64_t packed : map.observed_columns()) {
    const auto x = static_cast<std::int32_t>(packed >> 32);
    const auto y = static_cast<std::int32_t>(static_cast<std::uint32_t>(packed & 0xffffffff));
    extend(x * s, y * s);
  }
  for (const auto& [key, labels] : map.voxels()) extend(key.x * s, key.y * s);
  grid::GridGeometry g;
  g.resolution = resolution;
  if (!(lo.x() <= hi.x())) return g;
  lo -= Eigen::Vector2d::Constant(margin);
  hi += Eigen::Vector2d::Constant(margin);
  const Eigen::Vector2d first(std::floor(lo.x() / resolution), std::floor(lo.y() / resolution));
  const Eigen::Vector2d last(std::ceil(hi.x() / resolution), std::ceil(hi.y() / resolution));
  g.origin = first * resolution;
  g.width = static_cast<int>(last.x() - first.x());
  g.height = static_cast<int>(last.y() - first.y());
  return g;
}

const options::Schema<ViewGainOptions>& ViewGainOptions::schema() {
  using O = ViewGainOptions;
  // No upper bounds on the ranges but the finite ones; a full turn at most for the angles.
  constexpr double kFullTurn = 2.0 * std::numbers::pi + 1e-9;
  constexpr double kFinite = std::numeric_limits<double>::max();
  static const options::Schema<O> s = [] {
    options::Schema<O> o;
    o.add("hfov", &O::hfov, {0.0, kFullTurn, true}, "rad",
          "Horizontal field of view of a view (2 pi = a panorama)")
        .add("min_range", &O::min_range, {0.0, kFinite}, "m", "Nearest distance a view sees")
        .add("max_range", &O::max_range, {0.0, kFinite, true}, "m",
             "Farthest distance a view sees (> min_range)")
        .add("angular_step", &O::angular_step, {0.0, kFullTurn, true}, "rad",
             "Angle between the rays of a view (<= hfov)")
        .add("occupied_threshold", &O::occupied_threshold, {1, 100}, "%",
             "Grid values from this on are occupied");
    return o;
  }();
  return s;
}

FusionResult<void> ViewGainOptions::validate() const {
  if (auto e = schema().check_fields(*this)) {
    return fail(FusionError::kInvalidOptions, "gain.{}", *e);
  }
  if (!(min_range < max_range)) {
    return fail(FusionError::kInvalidOptions, "gain: need 0 <= min_range ({}) < max_range ({})",
                min_range, max_range);
  }
  if (!(angular_step <= hfov)) {
    return fail(FusionError::kInvalidOptions, "gain: angular_step {} not in (0, hfov]",
                angular_step);
  }
  return {};
}

double label_information_gain(const Pose2& candidate, const LabelUncertaintyMap& uncertainty,
                              const grid::OccupancyGrid& grid, const ViewGainOptions& o) {
  check(uncertainty.geometry == grid.geometry,
        "label_information_gain: the uncertainty map and the grid differ in geometry");
  const int rays = std::max(1, static_cast<int>(std::ceil(o.hfov / o.angular_step - 1e-9)));
  const double dtheta = o.hfov / rays;
  const Eigen::Vector2d from = candidate.translation();
  double gain = 0.0;
  for (int k = 0; k < rays; ++k) {
    const double theta = candidate.yaw - 0.5 * o.hfov + (k + 0.5) * dtheta;
    const Eigen::Vector2d to =
        from + o.max_range * Eigen::Vector2d(std::cos(theta), std::sin(theta));
    for (const grid::LineStep& step : grid::GridLine(grid.geometry, from, to)) {
      const bool inside = grid.geometry.contains(step.cell);
      const double a = std::max(step.enter, o.min_range);
      const double b = std::min(step.exit, o.max_range);
      if (b > a) {
        gain += uncertainty.value_or_unseen(step.cell) * dtheta * 0.5 * (b * b - a * a);
      }
      if (inside && grid.at(step.cell) >= o.occupied_threshold) break;
    }
  }
  return gain;
}

double label_information_gain(const Pose2& candidate, const LabelMap& map,
                              const grid::OccupancyGrid& grid, const ViewGainOptions& options) {
  return label_information_gain(candidate, label_uncertainty_map(map, grid.geometry), grid,
                                options);
}

std::vector<double> combined_gains(std::span<const double> label_gains,
                                   std::span<const double> line_gains, double label_weight) {
  check(label_gains.size() == line_gains.size(),
        "combined_gains: label and line gains differ in length");
  check(label_weight >= 0.0 && label_weight <= 1.0, "combined_gains: label_weight not in [0, 1]");
  const auto max_of = [](std::span<const double> v) {
    return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
  };
  const double max_l = max_of(label_gains);
  const double max_n = max_of(line_gains);
  std::vector<double> out(label_gains.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double l = max_l > 0.0 ? label_gains[i] / max_l : 0.0;
    const double n = max_n > 0.0 ? line_gains[i] / max_n : 0.0;
    out[i] = label_weight * l + (1.0 - label_weight) * n;
  }
  return out;
}

}  // namespace vantage::perception
