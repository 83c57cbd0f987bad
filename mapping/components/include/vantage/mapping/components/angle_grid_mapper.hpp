#pragma once
// vantage::mapping::AngleGridMapper: the angle-enhanced occupancy grid (vantage::angle_grid) as a
// component (node name angle_grid_mapper).
//
// By default the grid records what the camera saw (as in Mox et al.): only panoramas are
// inserted, and it is the planners' map; navigation keeps SLAM's laser map. use_scan adds the
// laser's scans (an ablation: the bins then also record laser viewpoints).
//
// Subscribes
//   scan        (use_scan) sensor_msgs/LaserScan, sensor-data QoS. The sensor pose is map_frame <-
//   the
//               scan's frame at its stamp, from TF (a level laser, z up); a scan waits up to
//               transform_timeout_s for that transform, then is dropped with a warning. Every
//               scan_decimation-th scan is inserted; cells within footprint_radius of base_frame
//               at the scan's stamp are then forced free (the robot stands there).
//   panorama    vantage_msgs/Panorama, reliable: the rows around its horizon as a planar scan
//               (to_planar_scan, the panorama_* options; depth from camera.depth_min to
//               camera.depth_max) from the panorama centre, inserted once for each frame that
//               saw a direction on average (DepthCameraSpec::views_per_direction of its
//               frame_count), as if each frame's horizon were inserted.
// Publishes
//   angle_grid       vantage_msgs/AngleGrid, full = false: the tiles changed since the previous
//                    update, every update_period_s when something changed, numbered 1, 2 ...
//                    Reliable, transient local, keeping the updates of the last two full
//                    periods (so a late joiner gets every update since the latest snapshot).
//   angle_grid/full  vantage_msgs/AngleGrid, full = true: every tile, numbered like the last
//                    incremental update (0 at start: the empty grid). Latched (reliable,
//                    transient local, depth 1); published at start and every full_period_s
//                    when the grid changed since the previous snapshot, each time right after
//                    the incremental update it completes.
//   angle_grid/flat  nav_msgs/OccupancyGrid, latched: AngleGrid::flatten(), every flat_period_s
//                    (at least 1 s) when the grid changed since the previous one.
// A late joiner subscribes to angle_grid/full and angle_grid with transient local durability and
// feeds both into an AngleGridFollower (vantage/mapping/angle_grid_follower.hpp): it has the
// mapper's grid, bit for bit, as soon as the latched snapshot arrives. A subscriber that loses
// updates (volatile durability, a broken link) waits at most full_period_s for the next snapshot.

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>

#include <vantage/base/depth_camera.hpp>
#include <vantage/mapping/angle_grid.hpp>
#include <vantage/mapping/panorama_scan.hpp>
#include <vantage/node.hpp>
#include <vantage/tf/transform_buffer.hpp>
#include <vantage/tf/transform_listener.hpp>

#include <nav_msgs/msg/occupancy_grid.hpp>
#include <sensor_msgs/msg/laser_scan.hpp>
#include <vantage_msgs/msg/angle_grid.hpp>
#include <vantage_msgs/msg/panorama.hpp>

namespace vantage::mapping {

class AngleGridMapper : public Node {
 public:
  explicit AngleGridMapper(const NodeOptions& options);

  /// The grid as built so far (nothing when the configuration was rejected).
  const AngleGrid* grid() const { return grid_ ? &*grid_ : nullptr; }
  std::uint64_t scans_inserted() const { return scans_inserted_; }
  std::uint64_t scans_dropped() const { return scans_dropped_; }
  std::uint64_t panoramas_inserted() const { return panoramas_inserted_; }

 private:
  void on_scan(std::shared_ptr<const sensor_msgs::msg::LaserScan> scan);
  void on_panorama(const vantage_msgs::msg::Panorama& panorama);
  // Inserts the queued scans whose transforms are known, in order; drops those that waited too
  // long.
  void process_pending();
  void insert_scan(const sensor_msgs::msg::LaserScan& scan, const Pose2& sensor_pose);
  void publish_update();
  void publish_full();
  void publish_flat();
  void warn_dropped(const std::string& what);

  std::string map_frame_;
  std::string base_frame_;
  double footprint_radius_ = 0.0;
  std::int64_t scan_decimation_ = 1;
  Duration transform_timeout_{0};
  PanoramaScanOptions panorama_scan_;
  DepthCameraSpec camera_;

  std::optional<AngleGrid> grid_;
  tf::TransformBuffer buffer_;
  std::unique_ptr<tf::TransformListener> listener_;
  std::deque<std::shared_ptr<const sensor_msgs::msg::LaserScan>> pending_;
  std::uint64_t scans_received_ = 0;
  std::uint64_t scans_inserted_ = 0;
  std::uint64_t scans_dropped_ = 0;
  std::uint64_t panoramas_inserted_ = 0;
  Time latest_stamp_;
  bool flat_dirty_ = false;
  bool full_dirty_ = false;  // changed since the last full snapshot

  std::shared_ptr<Subscription<sensor_msgs::msg::LaserScan>> scan_subscription_;
  std::shared_ptr<Subscription<vantage_msgs::msg::Panorama>> panorama_subscription_;
  std::shared_ptr<Publisher<vantage_msgs::msg::AngleGrid>> update_publisher_;
  std::shared_ptr<Publisher<vantage_msgs::msg::AngleGrid>> full_publisher_;
  std::shared_ptr<Publisher<nav_msgs::msg::OccupancyGrid>> flat_publisher_;
  std::shared_ptr<Timer> update_timer_;
  std::shared_ptr<Timer> full_timer_;
  std::shared_ptr<Timer> flat_timer_;
};

}  // namespace vantage::mapping
