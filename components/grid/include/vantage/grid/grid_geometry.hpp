#pragma once
// Geometry of a regular 2D grid in a planar frame (usually `map`): square cells of `resolution`
// metres, `width` columns along +x and `height` rows along +y, cell (0, 0) with its lower-left
// corner at `origin`. Cells are stored row-major from the origin (index = y * width + x), the
// layout of nav_msgs/OccupancyGrid.

#include <cmath>
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

namespace vantage::grid {

struct CellIndex {
  int x = 0;  ///< column
  int y = 0;  ///< row
  constexpr bool operator==(const CellIndex&) const = default;
};

struct GridGeometry {
  Eigen::Vector2d origin{0.0, 0.0};  ///< metres, lower-left corner of cell (0, 0)
  double resolution = 0.05;          ///< metres per cell
  int width = 0;                     ///< cells along x
  int height = 0;                    ///< cells along y

  std::size_t cell_count() const {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  }
  bool contains(CellIndex c) const { return c.x >= 0 && c.y >= 0 && c.x < width && c.y < height; }
  std::size_t linear(CellIndex c) const {
    return static_cast<std::size_t>(c.y) * static_cast<std::size_t>(width) +
           static_cast<std::size_t>(c.x);
  }
  CellIndex from_linear(std::size_t i) const {
    return {static_cast<int>(i % static_cast<std::size_t>(width)),
            static_cast<int>(i / static_cast<std::size_t>(width))};
  }
  /// The cell containing a point (metres); may lie outside the grid.
  CellIndex cell_at(const Eigen::Vector2d& p) const {
    return {static_cast<int>(std::floor((p.x() - origin.x()) / resolution)),
            static_cast<int>(std::floor((p.y() - origin.y()) / resolution))};
  }
  /// Centre of a cell, metres.
  Eigen::Vector2d center(CellIndex c) const {
    return {origin.x() + (c.x + 0.5) * resolution, origin.y() + (c.y + 0.5) * resolution};
  }
  /// Upper-right corner of the grid, metres.
  Eigen::Vector2d max_corner() const {
    return {origin.x() + width * resolution, origin.y() + height * resolution};
  }
  bool operator==(const GridGeometry&) const = default;
};

}  // namespace vantage::grid
