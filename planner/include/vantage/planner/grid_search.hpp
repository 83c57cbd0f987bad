#pragma once
// Shortest paths on a grid, for travel costs: path length on the grid, metres.

#include <cstdint>
#include <span>
#include <vector>

#include <vantage/grid/grid_geometry.hpp>

namespace vantage::planner {

/// Lengths (metres) of the shortest 8-connected paths from `start` through the cells where
/// `passable` (one value per cell, row-major) is non-zero, by Dijkstra; diagonal steps need both
/// cells beside them passable. Unreached cells hold +infinity. When `targets` is not empty the
/// search stops as soon as every reachable target is settled, and cells not settled by then
/// hold +infinity as well. The start cell counts as passable.
std::vector<float> path_lengths(const grid::GridGeometry& geometry,
                                std::span<const std::uint8_t> passable, grid::CellIndex start,
                                std::span<const grid::CellIndex> targets = {});

}  // namespace vantage::planner
