#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <vantage/base/options.hpp>
#include <vantage/mapping/panorama_scan.hpp>

namespace vantage::mapping {

const options::Schema<PanoramaScanOptions>& PanoramaScanOptions::schema() {
  using O = PanoramaScanOptions;
  static const options::Schema<O> s = [] {
    options::Schema<O> s;
    s.add("elevation_min", &O::elevation_min, {-1.4, 1.4}, "rad",
          "Lowest row elevation of a panorama's planar scan")
        .add("elevation_max", &O::elevation_max, {-1.4, 1.4}, "rad",
             "Highest row elevation of a panorama's planar scan")
        .add("columns_per_beam", &O::columns_per_beam, {1, 4096}, "",
             "Panorama columns per beam (must divide the panorama's columns)")
        .add("range_min", &O::range_min, {0.0, 100.0}, "m", "Nearer depths are ignored")
        .add("range_max", &O::range_max, {0.01, 100.0}, "m", "Farther depths clear up to it")
        .add("no_return_min_width", &O::no_return_min_width, {0.0, 6.3}, "rad",
             "Runs of beams without depth at least this wide, next to far readings, clear to "
             "range_max; 0 = never");
    return s;
  }();
  return s;
}

namespace {

// The last part of the range (a fraction of range_max - range_min) in which a reading, or the
// floor seen, counts as evidence of open space beyond the camera's reach: the most a run can
// clear beyond a wall it did not see.
constexpr double kOpenSpaceEvidence = 0.1;

// Runs of NaN (no reading) beams, the scan read as a circle: a wide one becomes +inf when the
// readings on either side of it lie at the end of the range, or, beam by beam, where its rows
// below the horizon saw the floor that far (an opening onto space farther than the camera
// reaches). A surface that returns no depth on a wall (a screen, glass) meets neither: the floor
// ends at the wall, and a wall nearer than the end of the range bounds the run, so it stays
// unknown rather than clearing through the wall. `floor_reach`: millimetres, per beam.
void fill_open_space(PlanarScan& scan, const std::vector<std::uint16_t>& floor_reach,
                     const PanoramaScanOptions& options) {
  if (!(options.no_return_min_width > 0.0)) return;
  std::vector<float>& r = scan.ranges;
  const int n = static_cast<int>(r.size());
  int first_reading = -1;
  for (int i = 0; i < n; ++i) {
    if (!std::isnan(r[static_cast<std::size_t>(i)])) {
      first_reading = i;
      break;
    }
  }
  if (first_reading < 0) return;  // nothing measured at all: nothing to judge by
  const auto at = [&](int i) -> float& { return r[static_cast<std::size_t>(((i % n) + n) % n)]; };
  const double open_from =
      options.range_max - kOpenSpaceEvidence * (options.range_max - options.range_min);
  const auto far = [&](float v) { return std::isinf(v) || v >= open_from; };
  const int min_beams = std::max(
      1, static_cast<int>(std::ceil(options.no_return_min_width / scan.angle_increment - 1e-9)));
  // Walk once around the circle from a beam with a reading.
  for (int i = first_reading + 1; i < first_reading + n;) {
    if (!std::isnan(at(i))) {
      ++i;
      continue;
    }
    int end = i;
    while (end < first_reading + n && std::isnan(at(end))) ++end;
    if (end - i >= min_beams) {
      if (far(at(i - 1)) && far(at(end))) {
        for (int j = i; j < end; ++j) at(j) = std::numeric_limits<float>::infinity();
      } else {
        // Beam by beam, where the floor was seen far (runs of them at least min_beams wide).
        int open = 0;
        for (int j = i; j <= end; ++j) {
          const bool floor_far =
              j < end && floor_reach[static_cast<std::size_t>(((j % n) + n) % n)] * 1e-3 >= open_from;
          if (floor_far) {
            ++open;
            continue;
          }
          if (open >= min_beams) {
            for (int q = j - open; q < j; ++q) at(q) = std::numeric_limits<float>::infinity();
          }
          open = 0;
        }
      }
    }
    i = end;
  }
}

}  // namespace

Result<PlanarScan, PanoramaError> to_planar_scan(const Panorama& panorama,
                                                 const PanoramaScanOptions& options) {
  using E = PanoramaError;
  const CylindricalProjection& proj = panorama.projection;
  if (panorama.depth.type() != CV_16UC1 || panorama.depth.cols != proj.columns ||
      panorama.depth.rows != proj.rows) {
    return fail(E::kInvalidOptions, "panorama scan: depth image does not match the projection");
  }
  if (options.columns_per_beam < 1 || proj.columns % options.columns_per_beam != 0) {
    return fail(E::kInvalidOptions,
                "panorama scan: columns_per_beam {} must be >= 1 and divide the {} columns",
                options.columns_per_beam, proj.columns);
  }
  if (!(options.range_min >= 0.0 && options.range_min < options.range_max)) {
    return fail(E::kInvalidOptions, "panorama scan: need 0 <= range_min < range_max, got {} and {}",
                options.range_min, options.range_max);
  }
  if (!(options.elevation_min <= options.elevation_max)) {
    return fail(E::kInvalidOptions, "panorama scan: elevation_min {} exceeds elevation_max {}",
                options.elevation_min, options.elevation_max);
  }
  std::vector<int> rows, floor_rows;
  for (int r = 0; r < proj.rows; ++r) {
    const double e = std::atan(proj.height(r));
    if (e >= options.elevation_min && e <= options.elevation_max) rows.push_back(r);
    if (e < options.elevation_min) floor_rows.push_back(r);
  }
  if (rows.empty()) {
    return fail(E::kInvalidOptions,
                "panorama scan: no row lies in the elevation band [{}, {}] (row step {} rad)",
                options.elevation_min, options.elevation_max, proj.step());
  }

  const int k = options.columns_per_beam;
  const int beams = proj.columns / k;
  PlanarScan scan;
  scan.stamp = panorama.stamp;
  scan.angle_increment = k * proj.step();
  scan.angle_min = -std::numbers::pi + 0.5 * scan.angle_increment;
  scan.range_min = options.range_min;
  scan.range_max = options.range_max;
  scan.ranges.assign(static_cast<std::size_t>(beams), std::numeric_limits<float>::quiet_NaN());
  const auto lo = static_cast<std::uint16_t>(std::ceil(options.range_min * 1000.0));
  const double hi_mm = std::floor(options.range_max * 1000.0);
  const auto hi = static_cast<std::uint16_t>(std::min(hi_mm, 65535.0));
  std::vector<std::uint16_t> floor_reach(static_cast<std::size_t>(beams), 0);
  for (int i = 0; i < beams; ++i) {
    std::uint16_t nearest = 0;
    bool beyond = false;
    for (int j = i * k; j < (i + 1) * k; ++j) {
      const int column = proj.columns - 1 - j;  // scan order runs against column order
      for (const int r : rows) {
        const std::uint16_t mm = panorama.depth.at<std::uint16_t>(r, column);
        if (mm == 0) continue;
        if (mm > hi) {
          beyond = true;
        } else if (mm >= lo && (nearest == 0 || mm < nearest)) {
          nearest = mm;
        }
      }
    }
    float& range = scan.ranges[static_cast<std::size_t>(i)];
    if (nearest != 0) {
      range = static_cast<float>(nearest * 1e-3);
    } else if (beyond) {
      range = std::numeric_limits<float>::infinity();
    } else {
      // Nothing at the horizon: how far the rows below it (the floor) were seen.
      std::uint16_t& reach = floor_reach[static_cast<std::size_t>(i)];
      for (int j = i * k; j < (i + 1) * k; ++j) {
        const int column = proj.columns - 1 - j;
        for (const int r : floor_rows) {
          const std::uint16_t mm = panorama.depth.at<std::uint16_t>(r, column);
          if (mm >= lo && mm <= hi && mm > reach) reach = mm;
        }
      }
    }
  }
  fill_open_space(scan, floor_reach, options);
  return scan;
}

}  // namespace vantage::mapping
