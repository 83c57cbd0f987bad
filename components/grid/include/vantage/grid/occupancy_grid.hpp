#pragma once
// A plain occupancy grid with the values of nav_msgs/OccupancyGrid: -1 unknown, 0 free up to
// 100 occupied (percent probability).

#include <cstdint>
#include <vector>

#include <vantage/grid/grid_geometry.hpp>

namespace vantage::grid {

inline constexpr std::int8_t kUnknown = -1;
inline constexpr std::int8_t kFree = 0;
inline constexpr std::int8_t kOccupied = 100;

struct OccupancyGrid {
  GridGeometry geometry;
  std::vector<std::int8_t> cells;  ///< row-major from the origin, geometry.cell_count() values

  OccupancyGrid() = default;
  explicit OccupancyGrid(const GridGeometry& g, std::int8_t fill = kUnknown)
      : geometry(g), cells(g.cell_count(), fill) {}

  std::int8_t at(CellIndex c) const { return cells[geometry.linear(c)]; }
  std::int8_t& at(CellIndex c) { return cells[geometry.linear(c)]; }
  /// The value of a cell, or `outside` for cells beyond the grid.
  std::int8_t value_or(CellIndex c, std::int8_t outside) const {
    return geometry.contains(c) ? at(c) : outside;
  }
  bool operator==(const OccupancyGrid&) const = default;
};

}  // namespace vantage::grid
