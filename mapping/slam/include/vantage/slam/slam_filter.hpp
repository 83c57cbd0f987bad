#pragma once
// 2D SLAM with a Rao-Blackwellized particle filter (Grisetti, Stachniss, Burgard 2007, the
// filter of OpenSLAM GMapping): every particle carries a trajectory and its own occupancy map
// (copy-on-write tiles shared between particles); the improved proposal matches the scan
// against the particle's map; the filter resamples only when the effective sample size drops
// below resample_threshold * particles.
//
// Frames: odometry poses are the robot (base) in `odom`; scans are in the laser frame, mounted
// at a pose in the base frame; the filter estimates the robot in `map`. The map frame coincides
// with odom at the first scan (SLAM) or is the frame of the given map (localization).
//
// Also a localization-only mode: the map is fixed and the particles localise against it. Maps
// are saved and loaded in map_server format with vantage::grid::save_map / load_map:
//   grid::save_map(filter.occupancy_grid(), "lab");            // lab.pgm + lab.yaml
//   auto file = grid::load_map("lab.yaml");
//   auto localizer = SlamFilter::create_localization(options, file->grid, start_pose);

#include <cstddef>
#include <memory>
#include <random>
#include <vector>

#include <vantage/base/planar_scan.hpp>
#include <vantage/base/pose2.hpp>
#include <vantage/base/time.hpp>
#include <vantage/grid/occupancy_grid.hpp>
#include <vantage/slam/motion_model.hpp>
#include <vantage/slam/scan_matcher.hpp>
#include <vantage/slam/slam_options.hpp>
#include <vantage/slam/tile_map.hpp>

namespace vantage::slam {

/// One pose of a particle's trajectory, at a processed scan.
struct TrajectoryPoint {
  Time stamp;
  std::size_t input_index = 0;  ///< which process() call (0-based) brought the scan
  Pose2 pose;                   ///< robot in map
  Pose2 odom;                   ///< robot in odom (the input)
};

/// What one call of process() did.
struct StepResult {
  bool processed = false;  ///< the scan passed the update gates and updated the filter
  bool resampled = false;
  double neff = 0.0;       ///< effective sample size after the weight update
  int failed_matches = 0;  ///< particles whose scan matching fell back to odometry
  long evaluations = 0;    ///< scan evaluations (score or likelihood) over all particles
  Pose2 pose;              ///< best particle's robot pose in map
  Pose2 map_to_odom;       ///< map <- odom correction (pose * odom^-1)
};

/// A read-only view of one particle, for inspection.
struct ParticleView {
  Pose2 pose;
  double weight = 0.0;      ///< normalised
  double log_weight = 0.0;  ///< accumulated since the last resampling
  const TileMap* map = nullptr;
};

class SlamFilter {
 public:
  /// A mapping filter with an empty map.
  static SlamResult<SlamFilter> create(const SlamOptions& options);
  /// A localization-only filter on a fixed map; the particles start around `initial_pose`
  /// (robot in the map's frame) with options.initial_xy_std / initial_yaw_std.
  static SlamResult<SlamFilter> create_localization(const SlamOptions& options,
                                                    const grid::OccupancyGrid& map,
                                                    const Pose2& initial_pose);

  /// Feeds one scan: `odom` is the robot pose in odom at the scan's time, `laser_mount` the
  /// laser in the base frame. Fails only for an unusable scan (no beams, bad angles).
  SlamResult<StepResult> process(const Pose2& odom, const PlanarScan& scan,
                                 const Pose2& laser_mount = {});

  bool localization_only() const { return map_fixed_; }
  const SlamOptions& options() const { return options_; }
  std::size_t inputs() const { return inputs_; }
  std::size_t processed_scans() const { return processed_; }
  std::size_t resamplings() const { return resamplings_; }

  /// Index of the best particle: the largest log-likelihood accumulated over its lineage.
  std::size_t best_index() const;
  Pose2 best_pose() const;
  /// map <- odom for the best particle at the last processed scan.
  Pose2 map_to_odom() const;
  /// The best particle's map as an occupancy grid (occ_thresh), cropped to the observed cells.
  grid::OccupancyGrid occupancy_grid() const;
  /// The best particle's map.
  const TileMap& best_map() const;
  /// The best particle's trajectory over the processed scans, oldest first.
  std::vector<TrajectoryPoint> trajectory() const;

  std::size_t particle_count() const { return particles_.size(); }
  ParticleView particle(std::size_t i) const;
  /// Tile and block bytes referenced by all particles, shared storage counted once.
  std::size_t map_storage_bytes() const;

  SlamFilter(SlamFilter&&) noexcept = default;
  SlamFilter& operator=(SlamFilter&&) = delete;
  ~SlamFilter();

 private:
  struct Node {
    TrajectoryPoint point;
    std::shared_ptr<Node> parent;
  };
  struct Particle {
    Pose2 pose;
    TileMap map;
    double log_weight = 0.0;      ///< since the last resampling
    double log_weight_sum = 0.0;  ///< over the lineage
    std::shared_ptr<Node> node;
  };

  SlamFilter(const SlamOptions& options, TileMap map, bool map_fixed);
  PrepareOptions prepare_options(const PlanarScan& scan) const;
  /// Draws the new pose of particle `p` for odometry increment `delta`; returns false when scan
  /// matching failed and the pose came from the motion model alone.
  bool propose(Particle& p, const Pose2& delta, const PreparedScan& scan, long& evaluations);
  void update_weights_and_resample(const PreparedScan& scan, StepResult& result);
  void append_nodes(const TrajectoryPoint& point);
  static void release_chain(std::shared_ptr<Node> node);

  SlamOptions options_;
  ScanMatcher matcher_;
  MotionModel motion_;
  std::mt19937_64 rng_;
  bool map_fixed_ = false;
  std::vector<Particle> particles_;
  std::vector<double> weights_;  ///< normalised, after the last update

  bool started_ = false;
  Pose2 last_odom_;            ///< odometry at the previous input
  Pose2 last_processed_odom_;  ///< odometry at the last processed scan
  Time last_processed_stamp_;
  double linear_travel_ = 0.0;
  double angular_travel_ = 0.0;
  std::size_t inputs_ = 0;
  std::size_t processed_ = 0;
  std::size_t resamplings_ = 0;
};

}  // namespace vantage::slam
