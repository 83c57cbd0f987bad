#include <vantage/convert/occupancy_grid.hpp>

#include <cmath>

#include <vantage/convert/geometry.hpp>

namespace vantage::convert {

Result<grid::OccupancyGrid, GridError> from_message(const nav_msgs::msg::OccupancyGrid& msg) {
  const auto& info = msg.info();
  const Pose2 origin = to_pose2(info.origin());
  if (std::abs(origin.yaw) > 1e-9) {
    return fail(GridError::kRotatedOrigin, "occupancy grid origin is rotated by {} rad", origin.yaw);
  }
  if (msg.data().size() != static_cast<std::size_t>(info.width()) * info.height()) {
    return fail(GridError::kBadSize, "{}x{} occupancy grid carries {} cells", info.width(),
                info.height(), msg.data().size());
  }
  grid::GridGeometry g;
  g.origin = {origin.x, origin.y};
  g.resolution = info.resolution();
  g.width = static_cast<int>(info.width());
  g.height = static_cast<int>(info.height());
  grid::OccupancyGrid out(g);
  out.cells = msg.data();
  return out;
}

nav_msgs::msg::OccupancyGrid to_message(const grid::OccupancyGrid& grid, Time stamp,
                                        const std::string& frame_id) {
  nav_msgs::msg::OccupancyGrid m;
  m.header().stamp(to_time_msg(stamp));
  m.header().frame_id(frame_id);
  m.info().map_load_time(to_time_msg(stamp));
  m.info().resolution(static_cast<float>(grid.geometry.resolution));
  m.info().width(static_cast<std::uint32_t>(grid.geometry.width));
  m.info().height(static_cast<std::uint32_t>(grid.geometry.height));
  m.info().origin(to_pose_msg(Pose2{grid.geometry.origin.x(), grid.geometry.origin.y(), 0.0}));
  m.data(grid.cells);
  return m;
}

}  // namespace vantage::convert
