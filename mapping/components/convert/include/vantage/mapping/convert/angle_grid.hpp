#pragma once
// vantage_msgs/AngleGrid <-> vantage::mapping::AngleGridUpdate: the tiles of an angle-enhanced
// occupancy grid (layout, update number, full or incremental), log-odds in quanta. Target
// vantage::mapping_convert.

#include <string>

#include <vantage/base/result.hpp>
#include <vantage/base/time.hpp>
#include <vantage/mapping/angle_grid.hpp>

#include <vantage_msgs/msg/angle_grid.hpp>

namespace vantage::convert {

enum class AngleGridMessageError {
  kBadLayout,  ///< bins, resolution, origin, tile size or quantum out of range
  kBadTile,    ///< a tile whose log_odds does not hold tile_size^2 * bins values
};

/// The update as a message (tiles moved out of `update`); header = stamp, frame_id (the grid
/// frame, usually map).
vantage_msgs::msg::AngleGrid to_message(mapping::AngleGridUpdate update, Time stamp,
                                        const std::string& frame_id);
/// The update a message carries, checked so that AngleGrid::apply can take it.
Result<mapping::AngleGridUpdate, AngleGridMessageError> from_message(
    const vantage_msgs::msg::AngleGrid& msg);

}  // namespace vantage::convert
