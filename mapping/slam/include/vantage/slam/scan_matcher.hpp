#pragma once
// GMapping's scan matcher on a TileMap: the score and likelihood of a scan at a pose, the
// hill-climbing optimiser, and the integration of a scan into a map.
//
// For every beam the matcher looks, in a (2 kernel_size + 1)^2 window around the cell of the
// beam's end point, for the occupied cell (TileMap::occupied) whose mean hit point is nearest to
// the end point, at distance d. score = sum exp(-d^2 / sigma); log-likelihood = sum -d^2 / lsigma,
// with -0.5 / lsigma for beams that find no cell in observed space. A beam whose end point cell
// was never observed (a surface earlier scans did not see) carries no evidence about the pose: it
// adds 0.95 to the score (a typical match) and nothing to the likelihood. GMapping counts it as a
// miss, which pulls each match towards poses that slide new surface onto mapped surface; in
// simulation, with a 270 degree laser, that bias made the heading lag ~10 % behind every turn.
// (GMapping also looks up a "free" cell in front
// of each candidate, but converts the offset to it like an absolute position, so the cell lies
// about half the map away and rarely rejects anything. Checking the cell really in front of the
// hit rejects the walls grazing beams see and made the Intel result worse: no such check here.)

#include <vector>

#include <Eigen/Core>

#include <vantage/base/planar_scan.hpp>
#include <vantage/base/pose2.hpp>
#include <vantage/slam/tile_map.hpp>

namespace vantage::slam {

/// A scan in the robot (base) frame, ready for matching and integration.
struct PreparedScan {
  struct MatchBeam {
    Eigen::Vector2d end;  ///< end point, metres, base frame
  };
  struct Ray {
    Eigen::Vector2d end;  ///< end point (cropped at max_urange), metres, base frame
    bool hit = false;     ///< the beam ended here (not cropped)
  };
  Eigen::Vector2d origin{0.0, 0.0};  ///< laser position, base frame
  std::vector<MatchBeam> match;      ///< every (lskip + 1)-th beam with a return within max_urange
  std::vector<Ray> rays;             ///< beams integrated into the map
};

struct PrepareOptions {
  double max_range = 80.0;   ///< beams beyond (and beams without return) are ignored
  double max_urange = 80.0;  ///< beams are cropped here
  int lskip = 0;             ///< beams skipped between two matched beams (by beam index)
};

/// Converts a scan in the laser frame, mounted at `laser_mount` in the base frame. NaN, zero,
/// below-range_min and beyond-max_range readings are dropped. As in GMapping, only every
/// (lskip + 1)-th beam (counting all beams, valid or not) is matched, for the score and the
/// likelihood alike; every valid beam is integrated into the map.
PreparedScan prepare_scan(const PlanarScan& scan, const Pose2& laser_mount,
                          const PrepareOptions& options);

struct MatcherOptions {
  double resolution = 0.05;  ///< cell size of the maps this matcher reads
  double sigma = 0.05;
  int kernel_size = 1;
  double lstep = 0.05;
  double astep = 0.05;
  int iterations = 5;
  double lsigma = 0.075;
};

class ScanMatcher {
 public:
  /// `options` must be valid (positive sigma, lsigma, steps and resolution); the maps given to
  /// the methods below must have options.resolution.
  explicit ScanMatcher(const MatcherOptions& options);

  struct Evaluation {
    double score = 0.0;
    double log_likelihood = 0.0;
    int matched = 0;  ///< beams that found a cell
  };
  /// Score and likelihood of `scan` with the robot at `pose` (map frame).
  Evaluation evaluate(const TileMap& map, const PreparedScan& scan, const Pose2& pose) const;
  double score(const TileMap& map, const PreparedScan& scan, const Pose2& pose) const;
  /// evaluate(map, scan, pose).log_likelihood, without computing the score.
  double log_likelihood(const TileMap& map, const PreparedScan& scan, const Pose2& pose) const;

  struct Match {
    Pose2 pose;
    double score = 0.0;
    int evaluations = 0;
  };
  /// Hill climbing from `start` (GMapping's ScanMatcher::optimize): steps of lstep / astep
  /// along +-x, +-y (map frame) and +-theta, halving the steps `iterations` times.
  Match optimize(const TileMap& map, const PreparedScan& scan, const Pose2& start) const;

  const MatcherOptions& options() const { return options_; }

 private:
  /// Without the likelihood, stops early (returning a lower score) once the score cannot
  /// exceed `to_beat`.
  /// Without kScore, score and matched stay 0.
  template <bool kLikelihood, bool kScore = true>
  Evaluation evaluate_impl(const TileMap& map, const PreparedScan& scan, const Pose2& pose,
                           double to_beat) const;
  /// exp(-d^2 res^2 / sigma) for d^2 in cells^2, interpolated in a table.
  double score_of(double d2_cells) const;

  MatcherOptions options_;
  double exp_step_ = 1.0;
  std::vector<double> exp_table_;
};

/// The match beams of `scan` whose end point, with the robot at `pose`, lies in a cell `map` has
/// observed (no rays). A beam ending where the map never looked (a surface earlier scans did not
/// see) carries no evidence about the pose; matched as a miss it pulls the match towards poses
/// that slide the new surface onto the mapped one, a bias that accumulates with every turn.
PreparedScan observed_part(const TileMap& map, const PreparedScan& scan, const Pose2& pose);

/// Adds `scan` with the robot at `pose` to `map`: every cell a ray crosses before its end cell
/// is visited (a miss), the end cell of a ray that was not cropped gets a hit at the end point.
/// Rays are walked with vantage::grid::GridLine.
void integrate_scan(TileMap& map, const PreparedScan& scan, const Pose2& pose);

}  // namespace vantage::slam
