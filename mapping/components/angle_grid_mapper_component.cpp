#include <algorithm>
#include <cmath>

#include <vantage/base/depth_camera.hpp>
#include <vantage/base/options.hpp>
#include <vantage/component.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/convert/laser_scan.hpp>
#include <vantage/convert/occupancy_grid.hpp>
#include <vantage/mapping/components/angle_grid_mapper.hpp>
#include <vantage/mapping/convert/angle_grid.hpp>
#include <vantage/mapping/convert/panorama.hpp>
#include <vantage/option_binding.hpp>
#include <vantage/qos.hpp>

namespace vantage::mapping {

namespace {

constexpr std::size_t kMaxPendingScans = 400;  // 10 s of a 40 Hz laser

bool is_power_of_ten(std::uint64_t n) {
  while (n >= 10 && n % 10 == 0) n /= 10;
  return n == 1;
}

// The mapper's parameters: the grid's options under their own names (the ranges bounded to
// 1 km, 30 m by default), the planar scan of panoramas as panorama_<option> (its depth range is
// the camera's, camera.depth_min/max), and the node's frames, inputs and publication periods.
struct MapperOptions {
  AngleGridOptions grid{.max_range = 30.0, .max_clearing_range = 30.0};
  std::string map_frame = "map";
  std::string base_frame = "base_link";
  double footprint_radius = 0.2;
  std::int64_t scan_decimation = 1;
  double transform_timeout_s = 0.5;
  bool use_scan = false;
  bool use_panorama = true;
  PanoramaScanOptions panorama_scan;
  DepthCameraSpec camera;
  double update_period_s = 0.5;
  double full_period_s = 5.0;
  double flat_period_s = 1.0;

  Result<void, AngleGridError> validate() const {
    using E = AngleGridError;
    const PanoramaScanOptions& p = panorama_scan;
    if (!(p.elevation_min <= p.elevation_max)) {
      return fail(E::kInvalidOptions,
                  "panorama_elevation_min ({}) must not exceed panorama_elevation_max ({})",
                  p.elevation_min, p.elevation_max);
    }
    if (full_period_s < update_period_s) {
      return fail(E::kInvalidOptions, "full_period_s ({}) must be at least update_period_s ({})",
                  full_period_s, update_period_s);
    }
    if (map_frame.empty() || base_frame.empty()) {
      return fail(E::kInvalidOptions, "map_frame and base_frame must not be empty");
    }
    return {};
  }

  static const options::Schema<MapperOptions>& schema() {
    using O = MapperOptions;
    static const options::Schema<O> s = [] {
      options::Schema<O> s;
      s.nest("", &O::grid, AngleGridOptions::schema())
          .without("max_range")
          .without("max_clearing_range")
          .add_real<double>(
              "max_range", [](auto& o) -> auto& { return o.grid.max_range; }, {0.1, 1000.0}, "m",
              "Longer readings clear up to it and mark no occupied cell")
          .add_real<double>(
              "max_clearing_range", [](auto& o) -> auto& { return o.grid.max_clearing_range; },
              {0.0, 1000.0}, "m",
              "A beam without return clears up to it (bounded by the scan's range_max); 0 = none")
          .add("map_frame", &O::map_frame, "Frame of the grid")
          .add("base_frame", &O::base_frame, "Robot frame whose footprint is forced free")
          .add("footprint_radius", &O::footprint_radius, {0.0, 5.0}, "m",
               "Radius around base_frame forced free at each scan; 0 = off")
          .add("scan_decimation", &O::scan_decimation, {1, 1000}, "",
               "Insert every n-th scan of `scan`")
          .add("transform_timeout_s", &O::transform_timeout_s, {0.0, 30.0}, "s",
               "Time a scan waits for its map_frame transform before it is dropped")
          .add("use_scan", &O::use_scan,
               "Also insert laser scans from `scan` (the grid then records laser viewpoints, "
               "not only what the camera saw)")
          .add("use_panorama", &O::use_panorama, "Insert the horizon of panoramas from `panorama`")
          .nest("camera", &O::camera, DepthCameraSpec::schema());
      // The planar scan's options, named panorama_<option> here.
      const options::Schema<PanoramaScanOptions>& scan = PanoramaScanOptions::schema();
      const options::Field* f = scan.find("elevation_min");
      s.add_real<double>(
          "panorama_elevation_min", [](auto& o) -> auto& { return o.panorama_scan.elevation_min; },
          *f->real_range, f->unit, f->description);
      f = scan.find("elevation_max");
      s.add_real<double>(
          "panorama_elevation_max", [](auto& o) -> auto& { return o.panorama_scan.elevation_max; },
          *f->real_range, f->unit, f->description);
      f = scan.find("columns_per_beam");
      s.add_integer<int>(
          "panorama_columns_per_beam",
          [](auto& o) -> auto& { return o.panorama_scan.columns_per_beam; }, *f->integer_range,
          f->unit, f->description);
      f = scan.find("no_return_min_width");
      s.add_real<double>(
          "panorama_no_return_min_width",
          [](auto& o) -> auto& { return o.panorama_scan.no_return_min_width; }, *f->real_range,
          f->unit, f->description);
      s.add("update_period_s", &O::update_period_s, {0.01, 60.0}, "s",
            "Time between incremental updates on angle_grid (when the grid changed)")
          .add("full_period_s", &O::full_period_s, {0.1, 3600.0}, "s",
               "Time between full snapshots on angle_grid/full (when the grid changed)")
          .add("flat_period_s", &O::flat_period_s, {1.0, 3600.0}, "s",
               "Time between flattened grids on angle_grid/flat (when the grid changed)");
      return s;
    }();
    return s;
  }
};

}  // namespace

AngleGridMapper::AngleGridMapper(const NodeOptions& options) : Node("angle_grid_mapper", options) {
  // Read-only: the grid's layout and the publication timers are fixed once made.
  const auto bound = vantage::bind(*this, "", MapperOptions::schema());
  if (!bound) return;
  const MapperOptions o = bound->get();
  map_frame_ = o.map_frame;
  base_frame_ = o.base_frame;
  footprint_radius_ = o.footprint_radius;
  scan_decimation_ = o.scan_decimation;
  transform_timeout_ = from_seconds(o.transform_timeout_s);
  panorama_scan_ = o.panorama_scan;
  panorama_scan_.range_min = o.camera.depth_min;
  panorama_scan_.range_max = o.camera.depth_max;
  camera_ = o.camera;
  auto grid = AngleGrid::create(o.grid);
  if (!grid) {
    report_configuration_error(grid.error().message);
    return;
  }
  grid_ = std::move(*grid);

  listener_ = std::make_unique<tf::TransformListener>(*this, buffer_);
  // Updates of the last two full periods stay available to late joiners.
  const double update_period = o.update_period_s, full_period = o.full_period_s,
               flat_period = o.flat_period_s;
  const auto history = static_cast<std::size_t>(
      std::clamp(std::ceil(2.0 * full_period / update_period) + 2.0, 2.0, 1000.0));
  update_publisher_ = create_publisher<vantage_msgs::msg::AngleGrid>(
      "angle_grid", QoS{}.reliable().transient_local().keep_last(history));
  full_publisher_ =
      create_publisher<vantage_msgs::msg::AngleGrid>("angle_grid/full", QoS::latched());
  flat_publisher_ =
      create_publisher<nav_msgs::msg::OccupancyGrid>("angle_grid/flat", QoS::latched());
  if (o.use_scan) {
    scan_subscription_ = create_subscription<sensor_msgs::msg::LaserScan>(
        "scan", QoS::sensor_data(),
        [this](std::shared_ptr<const sensor_msgs::msg::LaserScan> m) { on_scan(std::move(m)); });
  }
  if (o.use_panorama) {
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
      o.grid.bins, o.grid.resolution, o.grid.tile_size, map_frame_, update_period, full_period,
      history, flat_period);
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
  // A panorama's depth is the fusion of its frames; each direction was in several of them, and
  // inserting each frame's horizon (as the seed does) would give that direction that much
  // evidence. The stitched scan is inserted as often.
  const int views =
      static_cast<int>(std::lround(camera_.views_per_direction(panorama->frame_count)));
  ScanInsertStats stats;
  for (int i = 0; i < views; ++i) stats = grid_->insert_scan(*scan, pose);
  if (footprint_radius_ > 0.0) grid_->force_free(pose.translation(), footprint_radius_);
  ++panoramas_inserted_;
  latest_stamp_ = std::max(latest_stamp_, panorama->end_stamp);
  if (grid_->changed_tile_count() > 0) flat_dirty_ = true;
  logger().info(
      "inserted panorama {} at ({:.2f}, {:.2f}) {} times ({} frames): {} beams, {} free cells, {} "
      "occupied",
      msg.capture_id(), pose.x, pose.y, views, panorama->frame_count, stats.beams_used,
      stats.free_cells, stats.occupied_cells);
}

void AngleGridMapper::publish_update() {
  process_pending();
  if (grid_->changed_tile_count() == 0) return;
  full_dirty_ = true;
  const Time stamp = latest_stamp_.is_zero() ? now() : latest_stamp_;
  update_publisher_->publish(convert::to_message(grid_->export_changes(), stamp, map_frame_));
}

void AngleGridMapper::publish_full() {
  publish_update();
  // The last snapshot stays with late joiners (latched): an unchanged grid is not sent again.
  if (!full_dirty_ && full_publisher_->published_count() > 0) return;
  full_dirty_ = false;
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
