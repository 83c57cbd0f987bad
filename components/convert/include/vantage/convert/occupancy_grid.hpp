#pragma once
// nav_msgs/OccupancyGrid <-> vantage::grid::OccupancyGrid (same cell layout; yaw-free origin).

#include <string>

#include <nav_msgs/msg/occupancy_grid.hpp>

#include <vantage/base/result.hpp>
#include <vantage/base/time.hpp>
#include <vantage/grid/occupancy_grid.hpp>

namespace vantage::convert {

enum class GridError { kRotatedOrigin, kBadSize };

Result<grid::OccupancyGrid, GridError> from_message(const nav_msgs::msg::OccupancyGrid& msg);
nav_msgs::msg::OccupancyGrid to_message(const grid::OccupancyGrid& grid, Time stamp,
                                        const std::string& frame_id);

}  // namespace vantage::convert
