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
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <vantage/component.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/convert/laser_scan.hpp>
#include <vantage/convert/occupancy_grid.hpp>
#include <vantage/grid/map_io.hpp>
#include <vantage/qos.hpp>
#include <vantage/slam/slam_filter.hpp>
#include <vantage/tf/transform_broadcaster.hpp>
#include <vantage/tf/transform_buffer.hpp>
#include <vantage/tf/transform_listener.hpp>

#include <nav_msgs/msg/occupancy_grid.hpp>
#include <sensor_msgs/msg/laser_scan.hpp>
#include <vantage_msgs/srv/save_map.hpp>

namespace vantage::mapping {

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
  double declare_double(const std::string& name, double value, double lo, double hi,
                        const std::string& description);
  int declare_int(const std::string& name, int value, int lo, int hi,
                  const std::string& description);
  std::string declare_string(const std::string& name, const std::string& value,
                             const std::string& description);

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

double Slam::declare_double(const std::string& name, double value, double lo, double hi,
                            const std::string& description) {
  ParameterDescriptor d;
  d.description = description;
  d.floating_point_range = FloatingPointRange{lo, hi, 0.0};
  return declare_parameter<double>(name, value, d);
}

int Slam::declare_int(const std::string& name, int value, int lo, int hi,
                      const std::string& description) {
  ParameterDescriptor d;
  d.description = description;
  d.integer_range = IntegerRange{lo, hi, 0};
  return static_cast<int>(declare_parameter<std::int64_t>(name, value, d));
}

std::string Slam::declare_string(const std::string& name, const std::string& value,
                                 const std::string& description) {
  ParameterDescriptor d;
  d.description = description;
  return declare_parameter<std::string>(name, value, d);
}

bool Slam::configure() {
  slam::SlamOptions& o = options_;
  const double kBig = 1e6;
  // Filter.
  o.particles = declare_int("particles", o.particles, 1, 10000, "Number of particles");
  o.resample_threshold = declare_double("resampleThreshold", o.resample_threshold, 0.0, 1.0,
                                        "Resample when Neff < resampleThreshold * particles");
  const std::string proposal =
      declare_string("proposal", "gaussian",
                     "gaussian (the improved proposal of Grisetti et al. 2007) or scan_match "
                     "(OpenSLAM GMapping's default path)");
  {
    ParameterDescriptor d;
    d.description = "Seed of the filter's random generator (same seed, same input: same map)";
    d.integer_range = IntegerRange{0, std::numeric_limits<std::int64_t>::max(), 0};
    o.seed = static_cast<std::uint64_t>(declare_parameter<std::int64_t>("seed", 0, d));
  }
  // Update gates.
  o.linear_update = declare_double("linearUpdate", o.linear_update, 0.0, kBig,
                                   "Process a scan after the robot travelled this far, metres");
  o.angular_update = declare_double("angularUpdate", o.angular_update, 0.0, kBig,
                                    "Process a scan after the robot turned this much, radians");
  o.temporal_update =
      declare_double("temporalUpdate", o.temporal_update, -1.0, kBig,
                     "Process a scan when this many seconds passed since the last (< 0: off)");
  throttle_scans_ = declare_int("throttle_scans", 1, 1, 1000, "Use every n-th scan");
  // Map.
  o.delta = declare_double("delta", o.delta, 0.001, 10.0, "Map resolution, metres per cell");
  o.xmin = declare_double("xmin", o.xmin, -kBig, kBig, "Initial map extent, metres (it grows)");
  o.ymin = declare_double("ymin", o.ymin, -kBig, kBig, "Initial map extent, metres (it grows)");
  o.xmax = declare_double("xmax", o.xmax, -kBig, kBig, "Initial map extent, metres (it grows)");
  o.ymax = declare_double("ymax", o.ymax, -kBig, kBig, "Initial map extent, metres (it grows)");
  o.occ_thresh = declare_double("occ_thresh", o.occ_thresh, 0.0, 1.0,
                                "Occupancy above which a published cell is occupied (100)");
  // Laser.
  const double max_range =
      declare_double("maxRange", -1.0, -1.0, kBig,
                     "Beams longer than this are ignored, metres (-1: scan range_max - 0.01)");
  const double max_urange = declare_double(
      "maxUrange", -1.0, -1.0, kBig, "Beams are used up to this range, metres (-1: maxRange)");
  if (max_range > 0.0) o.max_range = max_range;
  if (max_urange > 0.0) o.max_urange = max_urange;
  // Scan matcher.
  o.sigma = declare_double("sigma", o.sigma, 1e-6, kBig, "Scan matcher score kernel, metres");
  o.kernel_size = declare_int("kernelSize", o.kernel_size, 0, 5,
                              "Search radius in cells for the cell a beam end matches");
  o.lstep = declare_double("lstep", o.lstep, 1e-6, kBig, "Initial translational step, metres");
  o.astep = declare_double("astep", o.astep, 1e-6, kBig, "Initial rotational step, radians");
  o.iterations = declare_int("iterations", o.iterations, 0, 30, "Step halvings of the matcher");
  o.lsigma = declare_double("lsigma", o.lsigma, 1e-6, kBig, "Beam likelihood sigma");
  o.ogain = declare_double("ogain", o.ogain, 1e-6, kBig, "Gain smoothing the weights");
  o.lskip = declare_int("lskip", o.lskip, 0, 1000, "Use every (lskip+1)-th beam for weights");
  o.minimum_score = declare_double("minimumScore", o.minimum_score, 0.0, kBig,
                                   "Below this score the match failed: use odometry");
  // Motion model.
  o.srr = declare_double("srr", o.srr, 0.0, 10.0, "Odometry error in translation from translation");
  o.srt = declare_double("srt", o.srt, 0.0, 10.0, "Odometry error in translation from rotation");
  o.str = declare_double("str", o.str, 0.0, 10.0, "Odometry error in rotation from translation");
  o.stt = declare_double("stt", o.stt, 0.0, 10.0, "Odometry error in rotation from rotation");
  // Proposal samples.
  o.llsamplerange = declare_double("llsamplerange", o.llsamplerange, 0.0, 10.0,
                                   "Translational sampling range of the proposal, metres");
  o.llsamplestep = declare_double("llsamplestep", o.llsamplestep, 1e-6, 10.0,
                                  "Translational sampling step of the proposal, metres");
  o.lasamplerange = declare_double("lasamplerange", o.lasamplerange, 0.0, 10.0,
                                   "Angular sampling range of the proposal, radians");
  o.lasamplestep = declare_double("lasamplestep", o.lasamplestep, 1e-6, 10.0,
                                  "Angular sampling step of the proposal, radians");
  // Node.
  map_update_interval_ = from_seconds(
      declare_double("map_update_interval", 5.0, 1.0, 3600.0,
                     "Seconds between /map publications at least (only when the map changed)"));
  transform_period_ =
      from_seconds(declare_double("transform_publish_period", 0.05, 0.0, 10.0,
                                  "Seconds between map -> odom transforms (0: none)"));
  tf_timeout_ = from_seconds(declare_double("tf_timeout", 0.5, 0.0, 60.0,
                                            "Seconds a scan waits for the odometry at its stamp"));
  base_frame_ = declare_string("base_frame", "base_link", "The robot's frame");
  odom_frame_ = declare_string("odom_frame", "odom", "The odometry frame");
  map_frame_ = declare_string("map_frame", "map", "The map frame");
  // Localization.
  const std::string mode = declare_string("mode", "mapping", "mapping or localization");
  map_file_ =
      declare_string("map_file", "", "map_server YAML of the fixed map (mode localization only)");
  const std::vector<double> initial_pose = declare_parameter<std::vector<double>>(
      "initial_pose", {0.0, 0.0, 0.0},
      ParameterDescriptor{"Robot pose [x, y, yaw] in the map at the first scan (localization)", "",
                          false, std::nullopt, std::nullopt});
  o.initial_xy_std = declare_double("initial_xy_std", o.initial_xy_std, 0.0, 100.0,
                                    "Initial particle spread in x and y, metres (localization)");
  o.initial_yaw_std = declare_double("initial_yaw_std", o.initial_yaw_std, 0.0, 10.0,
                                     "Initial particle spread in yaw, radians (localization)");
  output_directory_ =
      declare_string("output_directory", "",
                     "Folder for map.pgm + map.yaml at shutdown and relative ~/save_map names "
                     "('': no map at shutdown; names relative to the working directory)");

  bool ok = true;
  const auto error = [&](std::string message) {
    report_configuration_error(std::move(message));
    ok = false;
  };
  if (proposal == "gaussian") {
    o.proposal = slam::Proposal::kGaussian;
  } else if (proposal == "scan_match") {
    o.proposal = slam::Proposal::kScanMatch;
  } else {
    error("parameter 'proposal' must be gaussian or scan_match, got '" + proposal + "'");
  }
  if (auto valid = o.validate(); !valid) error(valid.error().message);
  if (base_frame_.empty() || odom_frame_.empty() || map_frame_.empty()) {
    error("parameters base_frame, odom_frame and map_frame must not be empty");
  } else if (base_frame_ == odom_frame_ || odom_frame_ == map_frame_ || base_frame_ == map_frame_) {
    error("parameters base_frame, odom_frame and map_frame must name three different frames");
  }
  if (initial_pose.size() != 3 ||
      !std::isfinite(initial_pose[0] + initial_pose[1] + initial_pose[2])) {
    error("parameter 'initial_pose' must be three finite numbers [x, y, yaw]");
  } else {
    initial_pose_ = {initial_pose[0], initial_pose[1], normalize_angle(initial_pose[2])};
  }
  if (mode == "localization") {
    localization_ = true;
    if (map_file_.empty()) error("mode localization needs parameter 'map_file' (a map YAML)");
  } else if (mode != "mapping") {
    error("parameter 'mode' must be mapping or localization, got '" + mode + "'");
  } else if (!map_file_.empty()) {
    error("parameter 'map_file' is only used with mode localization");
  }
  if (!ok) return false;

  if (localization_) {
    auto loaded = grid::load_map(map_file_);
    if (!loaded) {
      error("map_file: " + loaded.error().message);
      return false;
    }
    auto filter = slam::SlamFilter::create_localization(o, loaded->grid, initial_pose_);
    if (!filter) {
      error(filter.error().message);
      return false;
    }
    fixed_map_ = std::move(loaded->grid);
    filter_.emplace(std::move(*filter));
  } else {
    auto filter = slam::SlamFilter::create(o);
    if (!filter) {
      error(filter.error().message);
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
