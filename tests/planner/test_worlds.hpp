#pragma once
// Small synthetic worlds for the planner tests (and its benchmark), and a minimal stand-in for
// the angle-grid mapper so that exploration loops run without the mapping library. It follows
// the angle grid's update rule and defaults: traversed cells -0.5 in every bin, the end cell of a
// beam +0.85 in the bin of the beam's direction, clamped to [-2, 3.5], each cell at most once per
// scan, occupied taking precedence.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include <vantage/base/pose2.hpp>
#include <vantage/grid/line_iterator.hpp>
#include <vantage/grid/occupancy_grid.hpp>
#include <vantage/mapping/dense_angle_grid.hpp>

namespace vantage::planner::testing {

inline grid::OccupancyGrid blank_map(int width, int height, std::int8_t fill,
                                     double resolution = 0.05) {
  grid::GridGeometry g;
  g.resolution = resolution;
  g.width = width;
  g.height = height;
  return grid::OccupancyGrid(g, fill);
}

inline void fill_rect(grid::OccupancyGrid& map, int x0, int y0, int x1, int y1, std::int8_t value) {
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) map.at({x, y}) = value;
  }
}

/// Two rooms side by side, 0.05 m cells: the west room x in [0.25, 4.75] m, the east room
/// x in [5.25, 9.75] m, y in [0.25, 5.75] m, joined by a 1 m door in the wall at x = 5 m.
inline grid::OccupancyGrid two_rooms() {
  auto map = blank_map(200, 120, grid::kOccupied);
  fill_rect(map, 5, 5, 94, 114, grid::kFree);
  fill_rect(map, 105, 5, 194, 114, grid::kFree);
  fill_rect(map, 95, 50, 104, 69, grid::kFree);  // the door
  return map;
}

struct AngleMapper {
  mapping::DenseAngleGrid grid;

  explicit AngleMapper(const grid::GridGeometry& g, int bins = 4) {
    grid.geometry = g;
    grid.bins = bins;
    grid.log_odds.assign(g.cell_count() * static_cast<std::size_t>(bins), 0.0f);
    free_stamp_.assign(g.cell_count(), 0);
    hit_stamp_.assign(g.cell_count() * static_cast<std::size_t>(bins), 0);
  }

  float& at(grid::CellIndex c, int bin) {
    return grid.log_odds[grid.geometry.linear(c) * static_cast<std::size_t>(grid.bins) +
                         static_cast<std::size_t>(bin)];
  }

  /// One 360-beam scan of `world` from `origin`, `repeats` times (the frames of a panorama).
  /// Beams end at occupied cells (a hit) and at unknown cells of the world (no return).
  void insert_panorama(const grid::OccupancyGrid& world, const Eigen::Vector2d& origin,
                       double range = 5.0, int repeats = 5) {
    const grid::GridGeometry& g = grid.geometry;
    const auto bins = static_cast<std::size_t>(grid.bins);
    for (int r = 0; r < repeats; ++r) {
      ++scan_;
      freed_.clear();
      hits_.clear();
      for (int k = 0; k < 360; ++k) {
        const double a = k * std::numbers::pi / 180.0;
        const Eigen::Vector2d end = origin + range * Eigen::Vector2d(std::cos(a), std::sin(a));
        const auto bin = static_cast<std::size_t>(grid.bin_of(a));
        for (const grid::LineStep& s : grid::GridLine(g, origin, end)) {
          const int v = world.value_or(s.cell, grid::kUnknown);
          if (v < 0) break;
          const std::size_t i = g.linear(s.cell);
          if (v >= 65) {
            if (hit_stamp_[i * bins + bin] != scan_) {
              hit_stamp_[i * bins + bin] = scan_;
              hits_.push_back(i * bins + bin);
            }
            break;
          }
          if (free_stamp_[i] != scan_) {
            free_stamp_[i] = scan_;
            freed_.push_back(i);
          }
        }
      }
      // A cell that ended a beam gets no free update from this scan (occupied takes precedence).
      for (const std::size_t h : hits_) free_stamp_[h / bins] = 0;
      for (const std::size_t i : freed_) {
        if (free_stamp_[i] != scan_) continue;
        for (std::size_t b = 0; b < bins; ++b) {
          float& l = grid.log_odds[i * bins + b];
          l = std::max(-2.0f, l - 0.5f);
        }
      }
      for (const std::size_t h : hits_) {
        float& l = grid.log_odds[h];
        l = std::min(3.5f, l + 0.85f);
      }
    }
  }

  /// The seed's flattening: max p if any bin is above 0.5, else min p if any is below, else -1.
  grid::OccupancyGrid flatten() const {
    grid::OccupancyGrid out(grid.geometry, grid::kUnknown);
    const auto bins = static_cast<std::size_t>(grid.bins);
    for (std::size_t i = 0; i < grid.geometry.cell_count(); ++i) {
      double lo = 0.5, hi = 0.5;
      for (std::size_t b = 0; b < bins; ++b) {
        const float l = grid.log_odds[i * bins + b];
        if (l == 0.0f) continue;
        const double p = 1.0 / (1.0 + std::exp(-l));
        lo = std::min(lo, p);
        hi = std::max(hi, p);
      }
      if (hi > 0.5) {
        out.cells[i] = static_cast<std::int8_t>(std::lround(100 * hi));
      } else if (lo < 0.5) {
        out.cells[i] = static_cast<std::int8_t>(std::lround(100 * lo));
      }
    }
    return out;
  }

 private:
  std::uint32_t scan_ = 0;
  std::vector<std::uint32_t> free_stamp_, hit_stamp_;
  std::vector<std::size_t> freed_, hits_;
};

/// Fraction of the world's free cells the map knows as free (value <= 25).
inline double explored_fraction(const grid::OccupancyGrid& world, const grid::OccupancyGrid& map) {
  std::size_t free = 0, known = 0;
  for (std::size_t i = 0; i < world.cells.size(); ++i) {
    if (world.cells[i] != grid::kFree) continue;
    ++free;
    if (map.cells[i] >= 0 && map.cells[i] <= 25) ++known;
  }
  return free == 0 ? 1.0 : static_cast<double>(known) / static_cast<double>(free);
}

}  // namespace vantage::planner::testing
