#pragma once
// A dense snapshot of an angle-enhanced occupancy grid, the form planners read.
//
// Every cell holds `bins` angular bins evenly dividing 360 degrees. Bin b covers ray directions
// [b * 2pi / bins, (b + 1) * 2pi / bins), where the direction of a ray is the direction in which
// it travels (from the sensor towards the cell), in the grid frame, counter-clockwise from +x.
// A surface seen from one side is occupied only in the bins of the rays that saw it; the other
// bins of that cell stay unknown. bins = 1 is a plain occupancy grid.

#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

#include <vantage/grid/grid_geometry.hpp>

namespace vantage::mapping {

struct DenseAngleGrid {
  grid::GridGeometry geometry;
  int bins = 1;
  /// Log-odds of occupancy; index = geometry.linear(cell) * bins + bin; 0 = unknown (p = 0.5).
  std::vector<float> log_odds;

  float at(grid::CellIndex c, int bin) const {
    return log_odds[geometry.linear(c) * static_cast<std::size_t>(bins) +
                    static_cast<std::size_t>(bin)];
  }
  /// The bin of a ray travelling in `direction` (radians, any value).
  int bin_of(double direction) const { return angle_bin(direction, bins); }

  static int angle_bin(double direction, int bins) {
    constexpr double kTwoPi = 2.0 * std::numbers::pi;
    double a = std::fmod(direction, kTwoPi);
    if (a < 0) a += kTwoPi;
    const int b = static_cast<int>(a * bins / kTwoPi);
    return b >= bins ? bins - 1 : b;
  }
};

}  // namespace vantage::mapping
