#pragma once
// Options of the Rao-Blackwellized particle filter, named and defaulted as the parameters of
// ROS slam_gmapping (OpenSLAM GMapping) that users of gmapping know. Lengths in metres, angles
// in radians, times in seconds.

#include <cstdint>
#include <optional>
#include <string_view>

#include <vantage/base/options_fwd.hpp>
#include <vantage/base/pose2.hpp>
#include <vantage/base/result.hpp>
#include <vantage/base/yaml_reader.hpp>

namespace vantage::slam {

enum class SlamError {
  kInvalidOptions,  ///< an option is out of range or inconsistent
  kInvalidScan,     ///< a scan that cannot be used (no beams, bad angles)
  kInvalidMap,      ///< a localization map that cannot be used
  kMapIo,           ///< a map file cannot be read or written
};

std::string_view to_string(SlamError code);

template <typename T>
using SlamResult = Result<T, SlamError>;

/// How each particle's new pose is drawn.
enum class Proposal {
  /// The improved proposal of Grisetti, Stachniss, Burgard 2007: scan matching against the
  /// particle's map, then a Gaussian fitted to poses sampled on a grid around the match (the
  /// llsample / lasample options), each weighted by observation likelihood times motion model
  /// (eq. 19-20); the new pose is drawn from it and the weight multiplied by the normaliser of
  /// those samples. The matching starts from a pose drawn from the motion model around the
  /// odometry estimate rather than from the estimate itself: with raw odometry errors of up to
  /// 0.2 rad between scans (Intel log) the different starts reach the right basin where a single
  /// start would take every particle to the same wrong one.
  kGaussian,
  /// OpenSLAM GMapping's default path: a pose drawn from the motion model, refined by scan
  /// matching; the weight is multiplied by the observation likelihood at the refined pose.
  kScanMatch,
};

struct SlamOptions {
  // Filter.
  int particles = 30;               ///< number of particles
  double resample_threshold = 0.5;  ///< resample when Neff < resample_threshold * particles
  Proposal proposal = Proposal::kGaussian;
  std::uint64_t seed = 0;  ///< seed of the filter's random generator (same seed -> same result)

  // Update gates: a scan is processed when the robot travelled linear_update metres or turned
  // angular_update radians (summed over the odometry increments since the last processed scan),
  // or when temporal_update seconds passed (negative: off). The first scan is always processed.
  double linear_update = 1.0;
  double angular_update = 0.5;
  double temporal_update = -1.0;

  // Map.
  double delta = 0.05;   ///< cell size
  double xmin = -100.0;  ///< initial map extent (the map grows beyond it as needed)
  double ymin = -100.0;
  double xmax = 100.0;
  double ymax = 100.0;
  double occ_thresh = 0.25;  ///< occupancy above which a published cell is occupied (100)

  // Laser. Beams longer than max_range (or without return) are ignored; beams are used up to
  // max_urange and cropped there (free space only). Unset: the scan's range_max - 0.01, and
  // max_urange = max_range.
  std::optional<double> max_range;
  std::optional<double> max_urange;

  // Scan matcher (GMapping's ScanMatcher).
  double sigma = 0.05;  ///< score kernel: a beam scores exp(-d^2 / sigma), d in metres
  int kernel_size = 1;  ///< search radius in cells for the cell a beam end point matches
  double lstep = 0.05;  ///< initial translational step of the hill climbing
  double astep = 0.05;  ///< initial rotational step of the hill climbing
  int iterations = 5;   ///< number of step halvings of the hill climbing
  double lsigma =
      0.075;           ///< likelihood: a beam contributes -d^2 / lsigma (unmatched: -0.5 / lsigma)
  double ogain = 3.0;  ///< weights are exp(sum of log-likelihoods / (ogain * particles))
  int lskip = 0;       ///< match every (lskip + 1)-th beam (score and likelihood)
  double minimum_score = 0.0;  ///< below this score the match failed: fall back to odometry

  // Motion model, GMapping's formulation: for an odometry increment (dx, dy, dtheta) in the
  // robot frame, the standard deviations of the sampled increment are
  //   x: srr |dx| + str |dtheta| + 0.3 srr |dy|,   y: srr |dy| + str |dtheta| + 0.3 srr |dx|,
  //   theta: stt |dtheta| + srt sqrt(dx^2 + dy^2).
  double srr = 0.1;
  double srt = 0.2;
  double str = 0.1;
  double stt = 0.2;

  // Gaussian proposal: poses sampled on a grid of +-llsamplerange (step llsamplestep) in x and
  // y and +-lasamplerange (step lasamplestep) in theta around the match.
  double llsamplerange = 0.01;
  double llsamplestep = 0.01;
  double lasamplerange = 0.005;
  double lasamplestep = 0.005;

  // Localization mode: the particles start around the given pose with these deviations.
  double initial_xy_std = 0.1;
  double initial_yaw_std = 0.05;

  /// Checks ranges and consistency; the message names the option.
  SlamResult<void> validate() const;
  /// Each option under its gmapping name with its range, unit and description; max_range and
  /// max_urange (unset by default) are not among them.
  static const options::Schema<SlamOptions>& schema();
};

/// Reads options from a YAML map with gmapping's parameter names (particles, delta,
/// linearUpdate, angularUpdate, temporalUpdate, resampleThreshold, sigma, kernelSize, lstep,
/// astep, iterations, lsigma, ogain, lskip, minimumScore, maxRange, maxUrange, srr, srt, str,
/// stt, llsamplerange, llsamplestep, lasamplerange, lasamplestep, xmin, ymin, xmax, ymax,
/// occ_thresh) plus proposal ("gaussian" | "scan_match"), seed, initial_xy_std,
/// initial_yaw_std. Absent keys keep their defaults; unknown keys and invalid values fail.
ConfigResult<SlamOptions> slam_options_from_yaml(YamlMap& map);

}  // namespace vantage::slam
