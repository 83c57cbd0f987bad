#include <algorithm>
#include <cmath>

#include <vantage/component.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/convert/laser_scan.hpp>
#include <vantage/convert/occupancy_grid.hpp>
#include <vantage/mapping/components/angle_grid_mapper.hpp>
#include <vantage/mapping/convert/angle_grid.hpp>
#include <vantage/mapping/convert/panorama.hpp>
#include <vantage/qos.hpp>

#include "parameters.hpp"

namespace vantage::mapping {

namespace {

constexpr std::size_t kMaxPendingScans = 400;  // 10 s of a 40 Hz laser

bool is_power_of_ten(std::uint64_t n) {
  while (n >= 10 && n % 10 == 0) n /= 10;
  return n == 1;
}

}  // namespace

AngleGridMapper::AngleGridMapper(const NodeOptions& options) : Node("angle_grid_mapper", options) {
  using detail::declare_bool;
  using detail::declare_double;
  using detail::declare_int;
  using detail::declare_string;

  AngleGridOptions grid;
  grid.bins = static_cast<int>(declare_int(*this, "bins", grid.bins, 1, 360,
                                           "Angular bins per cell, evenly dividing 360 degrees "
                                           "(1 = a plain occupancy grid)"));
  grid.resolution =
      declare_double(*this, "resolution", grid.resolution, 0.005, 10.0, "Cell edge, metres");
  grid.origin.x() = declare_double(*this, "origin_x", 0.0, -1e6, 1e6,
                                   "Lattice anchor x in map_frame, metres (corner of cell 0, 0)");
  grid.origin.y() = declare_double(*this, "origin_y", 0.0, -1e6, 1e6,
                                   "Lattice anchor y in map_frame, metres (corner of cell 0, 0)");
  grid.tile_size = static_cast<int>(
      declare_int(*this, "tile_size", grid.tile_size, 4, 256,
                  "Cells per side of the tiles exchanged on angle_grid (a power of two)"));
  grid.log_odds_hit = declare_double(*this, "log_odds_hit", grid.log_odds_hit, 0.0, 20.0,
                                     "Log-odds added to the seen bin of a beam's end cell");
  grid.log_odds_miss = declare_double(*this, "log_odds_miss", grid.log_odds_miss, -20.0, 0.0,
                                      "Log-odds added to every bin of a traversed cell");
  grid.log_odds_min =
      declare_double(*this, "log_odds_min", grid.log_odds_min, -100.0, 0.0, "Lower clamp");
  grid.log_odds_max =
      declare_double(*this, "log_odds_max", grid.log_odds_max, 0.0, 100.0, "Upper clamp");
  grid.log_odds_quantum =
      declare_double(*this, "log_odds_quantum", grid.log_odds_quantum, 1e-4, 1.0,
                     "Storage step of log-odds (values are int8 multiples of it)");
  grid.max_range =
      declare_double(*this, "max_range", 30.0, 0.1, 1000.0,
                     "Metres; longer readings clear up to it and mark no occupied cell");
  grid.max_clearing_range = declare_double(
      *this, "max_clearing_range", 30.0, 0.0, 1000.0,
      "Metres a beam without return clears (bounded by the scan's range_max); 0 = none");

  map_frame_ = declare_string(*this, "map_frame", "map", "Frame of the grid");
  base_frame_ = declare_string(*this, "base_frame", "base_link",
                               "Robot frame whose footprint is forced free");
  footprint_radius_ = declare_double(*this, "footprint_radius", 0.2, 0.0, 5.0,
                                     "Metres around base_frame forced free at each scan; 0 = "
                                     "off");
  scan_decimation_ =
      declare_int(*this, "scan_decimation", 1, 1, 1000, "Insert every n-th scan of `scan`");
  transform_timeout_ = from_seconds(
      declare_double(*this, "transform_timeout_s", 0.5, 0.0, 30.0,
                     "Seconds a scan waits for its map_frame transform before it is dropped"));
  const bool use_scan = declare_bool(*this, "use_scan", true, "Insert laser scans from `scan`");
  const bool use_panorama =
      declare_bool(*this, "use_panorama", true, "Insert the horizon of panoramas from `panorama`");
  panorama_scan_.elevation_min =
      declare_double(*this, "panorama_elevation_min", panorama_scan_.elevation_min, -1.4, 1.4,
                     "Radians; lowest row elevation of a panorama's planar scan");
  panorama_scan_.elevation_max =
      declare_double(*this, "panorama_elevation_max", panorama_scan_.elevation_max, -1.4, 1.4,
                     "Radians; highest row elevation of a panorama's planar scan");
  panorama_scan_.columns_per_beam = static_cast<int>(
      declare_int(*this, "panorama_columns_per_beam", panorama_scan_.columns_per_beam, 1, 4096,
                  "Panorama columns per beam (must divide the panorama's columns)"));
  panorama_scan_.range_min = declare_double(*this, "panorama_range_min", panorama_scan_.range_min,
                                            0.0, 100.0, "Metres; nearer depths are ignored");
  panorama_scan_.range_max = declare_double(*this, "panorama_range_max", panorama_scan_.range_max,
                                            0.01, 100.0, "Metres; farther depths clear up to it");
  const double update_period =
      declare_double(*this, "update_period_s", 0.5, 0.01, 60.0,
                     "Seconds between incremental updates on angle_grid (when the grid changed)");
  const double full_period = declare_double(*this, "full_period_s", 5.0, 0.1, 3600.0,
                                            "Seconds between full snapshots on angle_grid/full");
  const double flat_period =
      declare_double(*this, "flat_period_s", 1.0, 1.0, 3600.0,
                     "Seconds between flattened grids on angle_grid/flat (when the grid changed)");

  bool ok = true;
  if (auto valid = validate(grid); !valid) {
    report_configuration_error(valid.error().message);
    ok = false;
  }
  if (!(panorama_scan_.range_min < panorama_scan_.range_max)) {
    report_configuration_error(
        fmt::format("panorama_range_min ({}) must be less than panorama_range_max ({})",
                    panorama_scan_.range_min, panorama_scan_.range_max));
    ok = false;
  }
  if (!(panorama_scan_.elevation_min <= panorama_scan_.elevation_max)) {
    report_configuration_error(
        fmt::format("panorama_elevation_min ({}) must not exceed panorama_elevation_max ({})",
                    panorama_scan_.elevation_min, panorama_scan_.elevation_max));
    ok = false;
  }
  if (full_period < update_period) {
    report_configuration_error(fmt::format(
        "full_period_s ({}) must be at least update_period_s ({})", full_period, update_period));
    ok = false;
  }
  if (map_frame_.empty() || base_frame_.empty()) {
    report_configuration_error("map_frame and base_frame must not be empty");
    ok = false;
  }
  if (!ok) return;
  grid_ = std::move(*AngleGrid::create(grid));

  listener_ = std::make_unique<tf::TransformListener>(*this, buffer_);
  // Updates of the last two full periods stay available to late joiners.
  const auto history = static_cast<std::size_t>(
      std::clamp(std::ceil(2.0 * full_period / update_period) + 2.0, 2.0, 1000.0));
  update_publisher_ = create_publisher<vantage_msgs::msg::AngleGrid>(
      "angle_grid", QoS{}.reliable().transient_local().keep_last(history));
  full_publisher_ =
      create_publisher<vantage_msgs::msg::AngleGrid>("angle_grid/full", QoS::latched());
  flat_publisher_ =
      create_publisher<nav_msgs::msg::OccupancyGrid>("angle_grid/flat", QoS::latched());
  if (use_scan) {
    scan_subscription_ = create_subscription<sensor_msgs::msg::LaserScan>(
        "scan", QoS::sensor_data(),
        [this](std::shared_ptr<const sensor_msgs::msg::LaserScan> m) { on_scan(std::move(m)); });
  }
  if (use_panorama) {
    panorama_subscription_ = create_subscription<vantage_msgs::msg::Panorama>(
        "panorama", QoS{}.reliable().keep_last(4),
        [this](const vantage_msgs::msg::Panorama& m) { on_panorama(m); });
  }
  update_timer_ = create_timer(from_seconds(update_period), [this] { publish_update(); });
  full_timer_ = create_timer(from_seconds(full_period), [this] { publish_full(); });
  flat_timer_ = create_timer(from_seconds(flat_period), [this] { publish_flat(); });
  publish_full();
  logger().info(
      "angle grid: {} bins, {} m cells, tiles of {} in '{}'; updates every {} s, snapshots every "
      "{} s (history {}), flat grid every {} s",
      grid.bins, grid.resolution, grid.tile_size, map_frame_, update_period, full_period, history,
      flat_period);
}

void AngleGridMapper::on_scan(std::shared_ptr<const sensor_msgs::msg::LaserScan> scan) {
  if (scans_received_++ % static_cast<std::uint64_t>(scan_decimation_) != 0) return;
  pending_.push_back(std::move(scan));
  if (pending_.size() > kMaxPendingScans) {
    pending_.pop_front();
    ++scans_dropped_;
    warn_dropped("scan queue full: no transform for a long time");
  }
  process_pending();
}

void AngleGridMapper::process_pending() {
  while (!pending_.empty()) {
    const sensor_msgs::msg::LaserScan& msg = *pending_.front();
    const Time stamp = convert::from_msg(msg.header().stamp());
    auto pose = buffer_.lookup_pose2(map_frame_, msg.header().frame_id(), stamp);
    if (!pose) {
      const tf::TfError code = pose.error().code;
      const bool may_arrive = code == tf::TfError::kExtrapolationFuture ||
                              code == tf::TfError::kUnknownFrame ||
                              code == tf::TfError::kNotConnected;
      if (may_arrive && now() - stamp <= transform_timeout_) return;
      ++scans_dropped_;
      warn_dropped(fmt::format("no transform {} <- {} at {}: {}", map_frame_,
                               msg.header().frame_id(), stamp.to_string(), pose.error().message));
      pending_.pop_front();
      continue;
    }
    insert_scan(msg, *pose);
    pending_.pop_front();
  }
}

void AngleGridMapper::insert_scan(const sensor_msgs::msg::LaserScan& msg,
                                  const Pose2& sensor_pose) {
  const PlanarScan scan = convert::from_message(msg);
  grid_->insert_scan(scan, sensor_pose);
  if (footprint_radius_ > 0.0) {
    if (auto base = buffer_.lookup_pose2(map_frame_, base_frame_, scan.stamp)) {
      grid_->force_free(base->translation(), footprint_radius_);
    }
  }
  ++scans_inserted_;
  latest_stamp_ = std::max(latest_stamp_, scan.stamp);
  if (grid_->changed_tile_count() > 0) flat_dirty_ = true;
}

void AngleGridMapper::on_panorama(const vantage_msgs::msg::Panorama& msg) {
  auto panorama = convert::from_message(msg);
  if (!panorama) {
    logger().warn("ignoring panorama {}: {}", msg.capture_id(), panorama.error().message);
    return;
  }
  auto scan = to_planar_scan(*panorama, panorama_scan_);
  if (!scan) {
    logger().warn("ignoring panorama {}: {}", msg.capture_id(), scan.error().message);
    return;
  }
  Pose2 pose = panorama_scan_pose(*panorama);
  if (panorama->frame_id != map_frame_) {
    auto t = buffer_.lookup(map_frame_, panorama->frame_id, panorama->stamp);
    if (!t) {
      logger().warn("ignoring panorama {}: no transform {} <- {}: {}", msg.capture_id(), map_frame_,
                    panorama->frame_id, t.error().message);
      return;
    }
    pose = Pose2::from_isometry3(*t * panorama->pose);
  }
  const ScanInsertStats stats = grid_->insert_scan(*scan, pose);
  if (footprint_radius_ > 0.0) grid_->force_free(pose.translation(), footprint_radius_);
  ++panoramas_inserted_;
  latest_stamp_ = std::max(latest_stamp_, panorama->end_stamp);
  if (grid_->changed_tile_count() > 0) flat_dirty_ = true;
  logger().info("inserted panorama {} at ({:.2f}, {:.2f}): {} beams, {} free cells, {} occupied",
                msg.capture_id(), pose.x, pose.y, stats.beams_used, stats.free_cells,
                stats.occupied_cells);
}

void AngleGridMapper::publish_update() {
  process_pending();
  if (grid_->changed_tile_count() == 0) return;
  const Time stamp = latest_stamp_.is_zero() ? now() : latest_stamp_;
  update_publisher_->publish(convert::to_message(grid_->export_changes(), stamp, map_frame_));
}

void AngleGridMapper::publish_full() {
  publish_update();
  const Time stamp = latest_stamp_.is_zero() ? now() : latest_stamp_;
  full_publisher_->publish(convert::to_message(grid_->export_full(), stamp, map_frame_));
}

void AngleGridMapper::publish_flat() {
  if (!flat_dirty_) return;
  flat_dirty_ = false;
  const Time stamp = latest_stamp_.is_zero() ? now() : latest_stamp_;
  flat_publisher_->publish(convert::to_message(grid_->flatten(), stamp, map_frame_));
}

void AngleGridMapper::warn_dropped(const std::string& what) {
  if (is_power_of_ten(scans_dropped_)) {
    logger().warn("dropped {} scan(s) so far; latest: {}", scans_dropped_, what);
  }
}

}  // namespace vantage::mapping

VANTAGE_REGISTER_COMPONENT(vantage::mapping::AngleGridMapper)
