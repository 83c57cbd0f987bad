// vantage::mapping::Slam: the Rao-Blackwellized particle filter of vantage_slam (GMapping's
// algorithm) on /scan, as slam_gmapping runs it.
//
// Subscribes  scan (sensor_msgs/LaserScan, sensor data QoS; every throttle_scans-th scan is used)
// Uses TF    odom_frame <- base_frame at each scan's stamp (the odometry), base_frame <- the
//            scan's frame (the laser mount; a laser mounted upside down is mirrored)
// Publishes  map (nav_msgs/OccupancyGrid, reliable + transient local): when the map changed, at
//            most once per map_update_interval seconds (>= 1 s); in localization mode the given
//            map, once
//            /tf map_frame -> odom_frame every transform_publish_period seconds once the first
//            scan is processed, stamped now + transform_publish_period so that lookups at the
//            current time succeed (gmapping's tf_delay)
// Service    ~/save_map (vantage_msgs/srv/SaveMap): writes <name>.pgm + <name>.yaml
//
// A scan waits (at most tf_timeout seconds of node time) for the odometry at its stamp; scans
// are processed in arrival order. The map frame coincides with odom at the first scan
// (mapping), or is the frame of map_file (mode localization: the particles start around
// initial_pose and the map stays fixed). With output_directory set, the map is saved there as
// map.pgm + map.yaml when the component shuts down.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <vantage/base/options.hpp>
#include <vantage/component.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/convert/laser_scan.hpp>
#include <vantage/convert/occupancy_grid.hpp>
#include <vantage/grid/map_io.hpp>
#include <vantage/option_binding.hpp>
#include <vantage/qos.hpp>
#include <vantage/slam/slam_filter.hpp>
#include <vantage/tf/transform_broadcaster.hpp>
#include <vantage/tf/transform_buffer.hpp>
#include <vantage/tf/transform_listener.hpp>

#include <nav_msgs/msg/occupancy_grid.hpp>
#include <sensor_msgs/msg/laser_scan.hpp>
#include <vantage_msgs/srv/save_map.hpp>

namespace vantage::mapping {

namespace {

// The node's parameters: the filter's options under their gmapping names, the laser ranges
// (maxRange, maxUrange: -1 = from the scan), the node's rates and frames, and localization.
struct SlamNodeOptions {
  slam::SlamOptions filter;
  int throttle_scans = 1;
  double max_range = -1.0;
  double max_urange = -1.0;
  double map_update_interval = 5.0;
  double transform_publish_period = 0.05;
  double tf_timeout = 0.5;
  std::string base_frame = "base_link";
  std::string odom_frame = "odom";
  std::string map_frame = "map";
  std::string mode = "mapping";
  std::string map_file;
  std::vector<double> initial_pose{0.0, 0.0, 0.0};
  std::string output_directory;

  /// The filter's options with the laser ranges that are set.
  slam::SlamOptions slam_options() const {
    slam::SlamOptions o = filter;
    if (max_range > 0.0) o.max_range = max_range;
    if (max_urange > 0.0) o.max_urange = max_urange;
    return o;
  }

  slam::SlamResult<void> validate() const {
    using slam::SlamError;
    if (auto valid = slam_options().validate(); !valid) return valid;
    if (base_frame.empty() || odom_frame.empty() || map_frame.empty()) {
      return fail(SlamError::kInvalidOptions,
                  "parameters base_frame, odom_frame and map_frame must not be empty");
    }
    if (base_frame == odom_frame || odom_frame == map_frame || base_frame == map_frame) {
      return fail(SlamError::kInvalidOptions,
                  "parameters base_frame, odom_frame and map_frame must name three different "
                  "frames");
    }
    if (!std::isfinite(initial_pose[0] + initial_pose[1] + initial_pose[2])) {
      return fail(SlamError::kInvalidOptions,
                  "parameter 'initial_pose' must be three finite numbers [x, y, yaw]");
    }
    if (mode == "localization" && map_file.empty()) {
      return fail(SlamError::kInvalidOptions,
                  "mode localization needs parameter 'map_file' (a map YAML)");
    }
    if (mode == "mapping" && !map_file.empty()) {
      return fail(SlamError::kInvalidOptions,
                  "parameter 'map_file' is only used with mode localization");
    }
    return {};
  }

  static const options::Schema<SlamNodeOptions>& schema() {
    using O = SlamNodeOptions;
    static const options::Schema<O> s = [] {
      constexpr double kBig = 1e6;
      options::Schema<O> s;
      s.nest("", &O::filter, slam::SlamOptions::schema())
          .without("particles")
          .add_integer<int>(
              "particles", [](auto& o) -> auto& { return o.filter.particles; }, {1, 10000}, "",
              "Number of particles")
          .add("throttle_scans", &O::throttle_scans, {1, 1000}, "", "Use every n-th scan")
          .add("maxRange", &O::max_range, {-1.0, kBig}, "m",
               "Beams longer than this are ignored (-1: scan range_max - 0.01)")
          .add("maxUrange", &O::max_urange, {-1.0, kBig}, "m",
               "Beams are used up to this range (-1: maxRange)")
          .add("map_update_interval", &O::map_update_interval, {1.0, 3600.0}, "s",
               "Time between /map publications at least (only when the map changed)")
          .add("transform_publish_period", &O::transform_publish_period, {0.0, 10.0}, "s",
               "Time between map -> odom transforms (0: none)")
          .add("tf_timeout", &O::tf_timeout, {0.0, 60.0}, "s",
               "Time a scan waits for the odometry at its stamp")
          .add("base_frame", &O::base_frame, "The robot's frame")
          .add("odom_frame", &O::odom_frame, "The odometry frame")
          .add("map_frame", &O::map_frame, "The map frame")
          .add("mode", &O::mode, "mapping or localization", {"mapping", "localization"})
          .add("map_file", &O::map_file,
               "map_server YAML of the fixed map (mode localization only)")
          .add("initial_pose", &O::initial_pose, "m, m, rad",
               "Robot pose [x, y, yaw] in the map at the first scan (localization)", 3)
          .add("output_directory", &O::output_directory,
               "Folder for map.pgm + map.yaml at shutdown and relative ~/save_map names ('': no "
               "map at shutdown; names relative to the working directory)");
      return s;
    }();
    return s;
  }
};

}  // namespace

class Slam : public Node {
 public:
  explicit Slam(const NodeOptions& options);
  ~Slam() override;

 private:
  struct PendingScan {
    PlanarScan scan;
    std::string frame;
  };

  bool configure();

  void on_scan(const sensor_msgs::msg::LaserScan& msg);
  void process_pending();
  /// Odometry and laser mount of `s`; nothing while TF is not there yet (or never will be).
  enum class Lookup { kReady, kWait, kDrop };
  Lookup lookup(const PendingScan& s, Pose2& odom, Pose2& mount, bool& mirrored,
                std::string& problem) const;
  void publish_transform();
  void maybe_publish_map();
  void publish_map();
  Result<std::filesystem::path, grid::MapIoError> save(const std::string& name);
  void warn_dropped(const std::string& what);

  // Configuration.
  slam::SlamOptions options_;
  std::string base_frame_, odom_frame_, map_frame_;
  bool localization_ = false;
  Pose2 initial_pose_;
  std::string map_file_;
  std::string output_directory_;
  Duration map_update_interval_{};
  Duration transform_period_{};
  Duration tf_timeout_{};
  int throttle_scans_ = 1;

  // State.
  std::optional<slam::SlamFilter> filter_;
  std::optional<grid::OccupancyGrid> fixed_map_;
  std::deque<PendingScan> pending_;
  std::uint64_t scans_received_ = 0;
  std::uint64_t scans_dropped_ = 0;
  bool have_transform_ = false;
  Pose2 map_to_odom_;
  bool map_dirty_ = false;
  std::optional<Time> last_map_publish_;
  Time last_processed_stamp_;

  tf::TransformBuffer buffer_;
  std::unique_ptr<tf::TransformListener> listener_;
  std::unique_ptr<tf::TransformBroadcaster> broadcaster_;
  std::shared_ptr<Subscription<sensor_msgs::msg::LaserScan>> scan_sub_;
  std::shared_ptr<Publisher<nav_msgs::msg::OccupancyGrid>> map_pub_;
  std::shared_ptr<ServiceServer<vantage_msgs::srv::SaveMap>> save_service_;
  std::shared_ptr<Timer> transform_timer_;
  std::shared_ptr<Timer> map_timer_;
};

Slam::Slam(const NodeOptions& options) : Node("slam", options) {
  if (!configure()) return;

  listener_ = std::make_unique<tf::TransformListener>(*this, buffer_);
  broadcaster_ = std::make_unique<tf::TransformBroadcaster>(*this);
  map_pub_ = create_publisher<nav_msgs::msg::OccupancyGrid>("map", QoS::latched());
  scan_sub_ = create_subscription<sensor_msgs::msg::LaserScan>(
      "scan", QoS::sensor_data(), [this](const sensor_msgs::msg::LaserScan& msg) { on_scan(msg); });
  save_service_ = create_service<vantage_msgs::srv::SaveMap>(
      "~/save_map", [this](const vantage_msgs::srv::SaveMap::Request& request,
                           vantage_msgs::srv::SaveMap::Response& response) {
        auto saved = save(request.name());
        response.success(saved.has_value());
        response.message(saved ? "saved" : saved.error().message);
        response.yaml_file(saved ? saved->string() : std::string());
      });
  if (transform_period_.count() > 0) {
    transform_timer_ = create_timer(transform_period_, [this] { publish_transform(); });
  }
  // Checks often enough that a pending change goes out within a fifth of the interval of the
  // earliest allowed time.
  map_timer_ = create_timer(map_update_interval_ / 5, [this] {
    process_pending();
    maybe_publish_map();
  });
  if (localization_) {
    map_dirty_ = true;
    publish_map();
  }
  logger().info("{} with {} particles, frames {} -> {} -> {}",
                localization_ ? "localization on " + map_file_ : std::string("mapping"),
                options_.particles, map_frame_, odom_frame_, base_frame_);
}

Slam::~Slam() {
  if (output_directory_.empty() || !filter_ || filter_->processed_scans() == 0) return;
  auto saved = save("map");
  if (saved) {
    logger().info("saved the map to {}", saved->string());
  } else {
    logger().error("cannot save the map at shutdown: {}", saved.error().message);
  }
}

bool Slam::configure() {
  // Read-only: the filter is made once.
  const auto bound = vantage::bind(*this, "", SlamNodeOptions::schema());
  if (!bound) return false;
  const SlamNodeOptions o = bound->get();
  options_ = o.slam_options();
  throttle_scans_ = o.throttle_scans;
  map_update_interval_ = from_seconds(o.map_update_interval);
  transform_period_ = from_seconds(o.transform_publish_period);
  tf_timeout_ = from_seconds(o.tf_timeout);
  base_frame_ = o.base_frame;
  odom_frame_ = o.odom_frame;
  map_frame_ = o.map_frame;
  localization_ = o.mode == "localization";
  map_file_ = o.map_file;
  initial_pose_ = {o.initial_pose[0], o.initial_pose[1], normalize_angle(o.initial_pose[2])};
  output_directory_ = o.output_directory;

  if (localization_) {
    auto loaded = grid::load_map(map_file_);
    if (!loaded) {
      report_configuration_error("map_file: " + loaded.error().message);
      return false;
    }
    auto filter = slam::SlamFilter::create_localization(options_, loaded->grid, initial_pose_);
    if (!filter) {
      report_configuration_error(filter.error().message);
      return false;
    }
    fixed_map_ = std::move(loaded->grid);
    filter_.emplace(std::move(*filter));
  } else {
    auto filter = slam::SlamFilter::create(options_);
    if (!filter) {
      report_configuration_error(filter.error().message);
      return false;
    }
    filter_.emplace(std::move(*filter));
  }
  return true;
}

void Slam::on_scan(const sensor_msgs::msg::LaserScan& msg) {
  if (scans_received_++ % static_cast<std::uint64_t>(throttle_scans_) != 0) return;
  pending_.push_back({convert::from_message(msg), msg.header().frame_id()});
  process_pending();
  maybe_publish_map();
}

Slam::Lookup Slam::lookup(const PendingScan& s, Pose2& odom, Pose2& mount, bool& mirrored,
                          std::string& problem) const {
  const auto waitable = [](tf::TfError e) {
    return e == tf::TfError::kExtrapolationFuture || e == tf::TfError::kUnknownFrame ||
           e == tf::TfError::kNotConnected;
  };
  const auto odom_t = buffer_.lookup(odom_frame_, base_frame_, s.scan.stamp);
  if (!odom_t) {
    problem = odom_t.error().message;
    return waitable(odom_t.error().code) ? Lookup::kWait : Lookup::kDrop;
  }
  const auto mount_t = buffer_.lookup(base_frame_, s.frame, s.scan.stamp);
  if (!mount_t) {
    problem = mount_t.error().message;
    return waitable(mount_t.error().code) ? Lookup::kWait : Lookup::kDrop;
  }
  const Eigen::Vector3d up = mount_t->linear() * Eigen::Vector3d::UnitZ();
  if (std::abs(up.z()) < 0.99) {
    problem = "laser frame '" + s.frame + "' is not level in '" + base_frame_ + "'";
    return Lookup::kDrop;
  }
  mirrored = up.z() < 0.0;
  odom = Pose2::from_isometry3(*odom_t);
  mount = Pose2::from_isometry3(*mount_t);
  return Lookup::kReady;
}

void Slam::process_pending() {
  while (!pending_.empty()) {
    Pose2 odom, mount;
    bool mirrored = false;
    std::string problem;
    const Lookup l = lookup(pending_.front(), odom, mount, mirrored, problem);
    if (l == Lookup::kWait && now() - pending_.front().scan.stamp <= tf_timeout_) return;
    PendingScan s = std::move(pending_.front());
    pending_.pop_front();
    if (l != Lookup::kReady) {
      warn_dropped("scan at " + s.scan.stamp.to_string() + " dropped: " + problem);
      continue;
    }
    if (mirrored) {
      // Upside down: beam i at angle a in the laser frame points at -a in a level frame.
      PlanarScan& scan = s.scan;
      const double last = scan.angle(scan.ranges.size() - 1);
      std::reverse(scan.ranges.begin(), scan.ranges.end());
      std::reverse(scan.intensities.begin(), scan.intensities.end());
      scan.angle_min = -last;
    }
    auto step = filter_->process(odom, s.scan, mount);
    if (!step) {
      warn_dropped("scan at " + s.scan.stamp.to_string() + " unusable: " + step.error().message);
      continue;
    }
    if (!step->processed) continue;
    map_to_odom_ = step->map_to_odom;
    last_processed_stamp_ = s.scan.stamp;
    if (!localization_) map_dirty_ = true;
    if (static_cast<std::size_t>(step->failed_matches) == filter_->particle_count() &&
        filter_->processed_scans() > 1) {
      logger().warn("scan matching failed for every particle, using odometry");
    }
    if (!have_transform_) {
      have_transform_ = true;
      logger().info("first scan processed; publishing {} -> {}", map_frame_, odom_frame_);
      publish_transform();
    }
  }
}

void Slam::warn_dropped(const std::string& what) {
  ++scans_dropped_;
  // The 1st, 10th, 100th ...: a persistent fault does not flood the log.
  for (std::uint64_t p = 1; p <= scans_dropped_; p *= 10) {
    if (p == scans_dropped_) logger().warn("{} ({} scans dropped so far)", what, scans_dropped_);
  }
}

void Slam::publish_transform() {
  if (!have_transform_) return;
  broadcaster_->send(map_frame_, odom_frame_, now() + transform_period_,
                     map_to_odom_.to_isometry3());
}

void Slam::maybe_publish_map() {
  if (!map_dirty_) return;
  if (last_map_publish_ && now() - *last_map_publish_ < map_update_interval_) return;
  publish_map();
}

void Slam::publish_map() {
  const Time stamp = localization_ ? now() : last_processed_stamp_;
  const grid::OccupancyGrid grid = fixed_map_ ? *fixed_map_ : filter_->occupancy_grid();
  if (grid.cells.empty()) return;
  map_pub_->publish(convert::to_message(grid, stamp, map_frame_));
  last_map_publish_ = now();
  map_dirty_ = false;
}

Result<std::filesystem::path, grid::MapIoError> Slam::save(const std::string& name) {
  std::filesystem::path base =
      name.empty() ? std::filesystem::path("map") : std::filesystem::path(name);
  if (base.is_relative() && !output_directory_.empty()) base = output_directory_ / base;
  const grid::OccupancyGrid grid = fixed_map_ ? *fixed_map_ : filter_->occupancy_grid();
  if (grid.cells.empty()) {
    return fail(grid::MapIoError::kWrite, "{}: nothing to save, the map is still empty",
                base.string());
  }
  std::error_code ec;
  if (base.has_parent_path()) std::filesystem::create_directories(base.parent_path(), ec);
  if (ec) {
    return fail(grid::MapIoError::kWrite, "{}: cannot create the folder: {}",
                base.parent_path().string(), ec.message());
  }
  if (auto saved = grid::save_map(grid, base); !saved) return std::unexpected(saved.error());
  std::filesystem::path yaml = base;
  yaml += ".yaml";
  return yaml;
}

}  // namespace vantage::mapping

VANTAGE_REGISTER_COMPONENT(vantage::mapping::Slam)
