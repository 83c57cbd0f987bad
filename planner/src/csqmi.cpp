#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>

#include <vantage/base/options.hpp>
#include <vantage/grid/line_iterator.hpp>
#include <vantage/planner/csqmi.hpp>

#include "beam_kernel.hpp"
#include "check.hpp"

namespace vantage::planner {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kQuantaPerSigma = 16.0;

}  // namespace

const options::Schema<CsqmiOptions>& CsqmiOptions::schema() {
  static const options::Schema<CsqmiOptions> s = [] {
    constexpr double inf = std::numeric_limits<double>::infinity();
    options::Schema<CsqmiOptions> o;
    o.add("beams", &CsqmiOptions::beams, {1, 100000}, "",
          "Beams of a simulated panorama over 360 degrees")
        .add("min_range", &CsqmiOptions::min_range, {0.0, 100.0}, "m",
             "Nearer hits read as no return (depth camera)")
        .add("max_range", &CsqmiOptions::max_range, {0.05, 100.0}, "m", "Range of a simulated beam")
        .add("sigma", &CsqmiOptions::sigma, {1e-4, 10.0}, "m",
             "Range noise std of the sensor model")
        .add("window_sigmas", &CsqmiOptions::window_sigmas, {1.0, 50.0}, "sqrt(2) sigma",
             "Half-width of the Gaussian window of the double sums")
        .add("independent_beams_only", &CsqmiOptions::independent_beams_only,
             "Sum only over an approximately independent subset of the beams")
        .add("independence_threshold", &CsqmiOptions::independence_threshold,
             {.min = 0.0, .max = 1.0, .min_exclusive = true}, "",
             "Beams overlapping an accepted beam more than this are skipped")
        .add("beam_cutoff", &CsqmiOptions::beam_cutoff,
             {.min = 0.0, .max = 1e-3, .max_exclusive = true}, "",
             "Probability and weight below which a beam ends (0 = walk the whole range)")
        .add("free_log_odds", &CsqmiOptions::free_log_odds,
             {.min = -inf, .max = 0.0, .max_exclusive = true}, "log-odds",
             "Bins at or below this read as certainly free")
        .add("occupied_log_odds", &CsqmiOptions::occupied_log_odds,
             {.min = 0.0, .max = inf, .min_exclusive = true}, "log-odds",
             "Bins at or above this read as certainly occupied");
    return o;
  }();
  return s;
}

PlannerResult<void> CsqmiOptions::validate() const {
  if (auto e = schema().check_fields(*this))
    return fail(PlannerError::kInvalidOptions, "csqmi.{}", *e);
  if (!(min_range < max_range)) {
    return fail(PlannerError::kInvalidOptions,
                "csqmi.min_range must be in [0, max_range = {}), got {}", max_range, min_range);
  }
  if (max_range / (sigma / kQuantaPerSigma) > 2e9) {
    return fail(PlannerError::kInvalidOptions,
                "csqmi.max_range / sigma = {} is too large for the range quantisation",
                max_range / sigma);
  }
  return {};
}

CsqmiModel::CsqmiModel(const CsqmiOptions& options)
    : options_(options), quantum_(options.sigma / kQuantaPerSigma) {
  const double half_width = options.window_sigmas * std::numbers::sqrt2 * options.sigma;
  const auto window = static_cast<std::int32_t>(std::floor(half_width / quantum_));
  gauss_.resize(static_cast<std::size_t>(window) + 1);
  for (std::int32_t k = 0; k <= window; ++k) {
    const double d = k * quantum_;
    gauss_[static_cast<std::size_t>(k)] = std::exp(-d * d / (4.0 * options.sigma * options.sigma));
  }
}

PlannerResult<CsqmiModel> CsqmiModel::create(const CsqmiOptions& options) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  return CsqmiModel(options);
}

std::int32_t CsqmiModel::range_ticks(double range) const {
  // The tolerance keeps ranges that equal min_range in exact arithmetic (axis-aligned beams from
  // cell centres) on the same side of it whatever the rounding of the walk.
  if (range < options_.min_range - 1e-9) return 0;
  return static_cast<std::int32_t>(std::lround(range / quantum_));
}

double CsqmiModel::beam_angle(int k) const {
  return kTwoPi * k / options_.beams;
}

// Rounded to float: CsqmiField stores float planes and CsqmiModel::panorama rounds the same way,
// so both see identical occupancies. The tolerance absorbs the mapper's quantisation.
float CsqmiModel::occupancy(float log_odds) const {
  const double l = log_odds;
  if (l <= options_.free_log_odds + 1e-6) return 0.0f;
  if (l >= options_.occupied_log_odds - 1e-6) return 1.0f;
  return static_cast<float>(1.0 / (1.0 + std::exp(-l)));
}

double CsqmiModel::beam(std::span<const BeamCell> cells) const {
  const std::size_t n = cells.size();
  std::vector<std::int32_t> ticks(n);
  for (std::size_t i = 0; i < n; ++i) {
    ticks[i] = range_ticks(cells[i].range);
    detail::check(i == 0 || ticks[i] >= ticks[i - 1],
                  "beam cells must be ordered by non-decreasing range");
  }
  detail::EventScratch scratch;
  scratch.reserve(n);
  const detail::Events ev = scratch.events();
  const int events = detail::fill_events(
      static_cast<int>(n), [&](int i) { return cells[static_cast<std::size_t>(i)].occupancy; },
      ticks.data(), options_.beam_cutoff, ev);
  return detail::windowed_information(ev, events, gauss_.data(), window_ticks());
}

double CsqmiModel::beam_all_pairs(std::span<const BeamCell> cells) const {
  const std::size_t n = cells.size();
  // Events 0 (no return) and 1..n, as in Eq. 1-2.
  std::vector<double> pe(n + 1), mu(n + 1, 0.0), w(n + 1);
  double reach = 1.0;
  for (std::size_t i = 0; i < n; ++i) {
    pe[i + 1] = cells[i].occupancy * reach;
    reach *= 1.0 - cells[i].occupancy;
    mu[i + 1] = range_ticks(cells[i].range) * quantum_;
  }
  pe[0] = reach;
  double product = 1.0;  // prod_{j>l} q_j
  for (std::size_t l = n; l >= 1; --l) {
    w[l] = pe[l] * pe[l] * product;
    const double o = cells[l - 1].occupancy;
    product *= o * o + (1.0 - o) * (1.0 - o);
  }
  w[0] = pe[0] * pe[0];
  const double q_all = product;
  const double var2 = 2.0 * options_.sigma * options_.sigma;
  const auto normal = [&](double d) {
    return std::exp(-d * d / (2.0 * var2)) / std::sqrt(2.0 * std::numbers::pi * var2);
  };
  double sum_w = 0.0, s1 = 0.0, s2 = 0.0;
  for (std::size_t j = 0; j <= n; ++j) {
    sum_w += w[j];
    for (std::size_t l = 0; l <= n; ++l) {
      const double g = normal(mu[l] - mu[j]);
      s1 += pe[j] * pe[l] * g;
      s2 += pe[j] * w[l] * g;
    }
  }
  return std::log2(normal(0.0) * sum_w) + std::log2(q_all * s1) - 2.0 * std::log2(s2);
}

double CsqmiModel::panorama(const mapping::DenseAngleGrid& grid,
                            const Eigen::Vector2d& position) const {
  const grid::GridGeometry& geometry = grid.geometry;
  std::unordered_map<std::int64_t, double> any_hit;
  std::vector<double> occupancy;
  std::vector<std::int32_t> ticks;
  std::vector<std::int64_t> keys;
  detail::EventScratch scratch;
  double total = 0.0;
  for (int k = 0; k < options_.beams; ++k) {
    const double angle = beam_angle(k);
    const int bin = grid.bin_of(angle);
    const Eigen::Vector2d end =
        position + options_.max_range * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    occupancy.clear();
    keys.clear();
    ticks.clear();
    for (const grid::LineStep& step : grid::GridLine(geometry, position, end)) {
      occupancy.push_back(geometry.contains(step.cell) ? this->occupancy(grid.at(step.cell, bin))
                                                       : 0.5f);
      ticks.push_back(range_ticks(0.5 * (step.enter + step.exit)));
      keys.push_back(static_cast<std::int64_t>(step.cell.y) * (std::int64_t{1} << 32) +
                     static_cast<std::uint32_t>(step.cell.x));
    }
    scratch.reserve(occupancy.size());
    const detail::Events ev = scratch.events();
    const int events = detail::fill_events(
        static_cast<int>(occupancy.size()),
        [&](int i) { return occupancy[static_cast<std::size_t>(i)]; }, ticks.data(),
        options_.beam_cutoff, ev);
    if (options_.independent_beams_only) {
      bool independent = true;
      for (int e = 1; e < events && independent; ++e) {
        const auto it = any_hit.find(keys[static_cast<std::size_t>(ev.cell[e])]);
        if (it != any_hit.end() &&
            std::min(ev.p[e], it->second) > options_.independence_threshold) {
          independent = false;
        }
      }
      if (!independent) continue;
      for (int e = 1; e < events; ++e) {
        any_hit[keys[static_cast<std::size_t>(ev.cell[e])]] += ev.p[e];
      }
    }
    total += detail::windowed_information(ev, events, gauss_.data(), window_ticks());
  }
  return total;
}

PlannerResult<CsqmiField> CsqmiField::create(const CsqmiModel& model,
                                             const mapping::DenseAngleGrid& grid) {
  return create(model, grid, {0, 0}, {grid.geometry.width - 1, grid.geometry.height - 1});
}

PlannerResult<CsqmiField> CsqmiField::create(const CsqmiModel& model,
                                             const mapping::DenseAngleGrid& grid,
                                             grid::CellIndex region_min,
                                             grid::CellIndex region_max) {
  CsqmiField field(model);
  if (auto ok = field.prepare(grid, region_min, region_max); !ok) {
    return std::unexpected(ok.error());
  }
  return field;
}

PlannerResult<void> CsqmiField::prepare(const mapping::DenseAngleGrid& grid,
                                        grid::CellIndex region_min, grid::CellIndex region_max) {
  const grid::GridGeometry& g = grid.geometry;
  if (g.width <= 0 || g.height <= 0 || !(g.resolution > 0.0)) {
    return fail(PlannerError::kInvalidInput, "angle grid is empty ({}x{} cells)", g.width,
                g.height);
  }
  if (grid.bins < 1 ||
      grid.log_odds.size() != g.cell_count() * static_cast<std::size_t>(grid.bins)) {
    return fail(PlannerError::kInvalidInput,
                "angle grid holds {} values, expected {} cells x {} bins", grid.log_odds.size(),
                g.cell_count(), grid.bins);
  }
  region_min = {std::max(region_min.x, 0), std::max(region_min.y, 0)};
  region_max = {std::min(region_max.x, g.width - 1), std::min(region_max.y, g.height - 1)};
  if (region_min.x > region_max.x || region_min.y > region_max.y) {
    return fail(PlannerError::kInvalidInput, "evaluation region lies outside the grid");
  }
  const CsqmiOptions& o = model_.options();
  const int pad = static_cast<int>(std::ceil(o.max_range / g.resolution)) + 2;
  const int width = region_max.x - region_min.x + 1 + 2 * pad;
  const int height = region_max.y - region_min.y + 1 + 2 * pad;
  const auto plane_size = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (plane_size > (std::size_t{1} << 31)) {
    return fail(PlannerError::kInvalidInput, "evaluation region of {} cells is too large",
                plane_size);
  }
  const bool same_rays = !rays_.empty() && width == plane_width_ &&
                         std::abs(g.resolution - geometry_.resolution) < 1e-12 &&
                         grid.bins == static_cast<int>(occupancy_.size());
  geometry_ = g;
  region_min_ = region_min;
  region_max_ = region_max;
  plane_min_ = {region_min.x - pad, region_min.y - pad};
  plane_width_ = width;
  plane_height_ = height;

  // Memory is kept from one preparation to the next: fresh pages cost more than the filling.
  occupancy_.resize(static_cast<std::size_t>(grid.bins));
  for (std::vector<float>& plane : occupancy_) plane.assign(plane_size, 0.5f);
  const int x0 = std::max(plane_min_.x, 0);
  const int x1 = std::min(plane_min_.x + plane_width_, g.width);
  const int y0 = std::max(plane_min_.y, 0);
  const int y1 = std::min(plane_min_.y + plane_height_, g.height);
  const auto bins = static_cast<std::size_t>(grid.bins);
  for (int y = y0; y < y1; ++y) {
    const float* src = grid.log_odds.data() + g.linear({x0, y}) * bins;
    const std::size_t row =
        static_cast<std::size_t>(y - plane_min_.y) * static_cast<std::size_t>(plane_width_) +
        static_cast<std::size_t>(x0 - plane_min_.x);
    for (int x = x0; x < x1; ++x) {
      const std::size_t dst = row + static_cast<std::size_t>(x - x0);
      for (std::size_t b = 0; b < bins; ++b) {
        const float l = *src++;
        // Most bins are unknown (0) or at a clamping bound: skip the exponential for those.
        if (l != 0.0f) occupancy_[b][dst] = model_.occupancy(l);
      }
    }
  }
  any_hit_.assign(plane_size, 0.0);
  touched_.clear();
  evaluations_ = 0;
  if (same_rays) return {};

  // The beams from a cell centre, walked once in a grid whose cell (0, 0) is the start cell.
  grid::GridGeometry local;
  local.origin = {0.0, 0.0};
  local.resolution = g.resolution;
  const Eigen::Vector2d start(0.5 * g.resolution, 0.5 * g.resolution);
  std::size_t longest = 0;
  rays_.assign(static_cast<std::size_t>(o.beams), Ray{});
  for (int k = 0; k < o.beams; ++k) {
    Ray& ray = rays_[static_cast<std::size_t>(k)];
    const double angle = model_.beam_angle(k);
    ray.bin = grid.bin_of(angle);
    const Eigen::Vector2d end =
        start + o.max_range * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    for (const grid::LineStep& step : grid::GridLine(local, start, end)) {
      detail::check(std::abs(step.cell.x) < pad && std::abs(step.cell.y) < pad,
                    "beam stays inside the padding");
      ray.offsets.push_back(step.cell.y * plane_width_ + step.cell.x);
      ray.ticks.push_back(model_.range_ticks(0.5 * (step.enter + step.exit)));
    }
    longest = std::max(longest, ray.offsets.size());
  }
  event_p_.resize(longest + 1);
  event_w_.resize(longest + 1);
  event_ticks_.resize(longest + 1);
  event_cells_.resize(longest + 1);
  return {};
}

bool CsqmiField::in_region(grid::CellIndex cell) const {
  return cell.x >= region_min_.x && cell.y >= region_min_.y && cell.x <= region_max_.x &&
         cell.y <= region_max_.y;
}

double CsqmiField::at(grid::CellIndex cell) {
  detail::check(in_region(cell), "CsqmiField::at: cell outside the evaluation region");
  ++evaluations_;
  const CsqmiOptions& o = model_.options();
  const std::int32_t base = (cell.y - plane_min_.y) * plane_width_ + (cell.x - plane_min_.x);
  const double* gauss = model_.gaussian_table().data();
  const std::int32_t window = model_.window_ticks();
  const double threshold = o.independence_threshold;
  const detail::Events ev{event_p_.data(), event_w_.data(), event_ticks_.data(),
                          event_cells_.data()};
  double* any_hit = any_hit_.data();
  double total = 0.0;
  for (const Ray& ray : rays_) {
    const float* plane = occupancy_[static_cast<std::size_t>(ray.bin)].data() + base;
    const std::int32_t* offsets = ray.offsets.data();
    const int events = detail::fill_events(
        static_cast<int>(ray.offsets.size()),
        [&](int i) { return static_cast<double>(plane[offsets[i]]); }, ray.ticks.data(),
        o.beam_cutoff, ev);
    if (o.independent_beams_only) {
      bool independent = true;
      for (int e = 1; e < events; ++e) {
        if (std::min(ev.p[e], any_hit[base + offsets[ev.cell[e]]]) > threshold) {
          independent = false;
          break;
        }
      }
      if (!independent) continue;
      for (int e = 1; e < events; ++e) {
        const std::int32_t index = base + offsets[ev.cell[e]];
        any_hit[index] += ev.p[e];
        touched_.push_back(index);
      }
    }
    total += detail::windowed_information(ev, events, gauss, window);
  }
  for (const std::int32_t index : touched_) any_hit[index] = 0.0;
  touched_.clear();
  return total;
}

}  // namespace vantage::planner
