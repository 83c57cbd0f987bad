#pragma once
// Reader for CARMEN laser logs (.clf / .log / GMapping's corrected .gfs.log): ODOM, FLASER and
// ROBOTLASER1 messages in file order; every other line (PARAM, NEFF, RAWLASER, comments, ...)
// is skipped. A malformed ODOM / FLASER / ROBOTLASER1 line is an error naming the file, the
// line number and what is wrong.
//
// Message formats (one per line, whitespace separated; poses in metres and radians in the
// odometry frame; timestamps in seconds; every message ends with `ipc_timestamp host
// logger_timestamp`, and the ipc timestamp is the one used here):
//   ODOM x y theta tv rv accel ...
//   FLASER n r1 .. rn laser_x laser_y laser_theta robot_x robot_y robot_theta ...
//   ROBOTLASER1 type start_angle fov resolution max_range accuracy remission_mode n r1 .. rn
//               n_rem rem1 .. laser_x laser_y laser_theta robot_x robot_y robot_theta tv rv
//               forward_safety side_safety turn_axis ...
// FLASER lines do not carry the beam geometry; it is guessed from the beam count as CARMEN
// does (start -90 deg; 180/181 beams 1 deg apart, 360/361 0.5 deg, 400/401 0.25 deg, otherwise
// 180 deg spread over n - 1 intervals) with a maximum range of 80 m.

#include <cstddef>
#include <filesystem>
#include <istream>
#include <map>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <vantage/base/planar_scan.hpp>
#include <vantage/base/pose2.hpp>
#include <vantage/base/result.hpp>

namespace vantage::slam {

enum class CarmenError {
  kFile,        ///< the file cannot be opened or read
  kMalformed,   ///< a known message line with missing, extra or unparsable fields
  kNoOdometry,  ///< a laser line without the odometry the chosen OdometrySource needs
};

std::string_view to_string(CarmenError code);

template <typename T>
using CarmenResult = Result<T, CarmenError>;

struct CarmenOdometry {
  double timestamp = 0.0;  ///< ipc timestamp, seconds
  std::size_t line = 0;    ///< 1-based line number
  Pose2 pose;              ///< robot in odom
  double tv = 0.0;         ///< m/s
  double rv = 0.0;         ///< rad/s
  double accel = 0.0;
};

struct CarmenLaser {
  enum class Kind { kFlaser, kRobotLaser1 };
  Kind kind = Kind::kFlaser;
  double timestamp = 0.0;
  std::size_t line = 0;
  /// Ranges in metres in the laser frame; readings at or beyond the maximum range (no return)
  /// are +inf.
  PlanarScan scan;
  Pose2 laser_pose;  ///< laser in the odometry frame of the log
  Pose2 robot_pose;  ///< robot in the odometry frame of the log
};

using CarmenMessage = std::variant<CarmenOdometry, CarmenLaser>;

struct CarmenLog {
  std::vector<CarmenMessage> messages;        ///< in file order
  std::map<std::string, std::string> params;  ///< PARAM name -> value
  std::size_t lines = 0;
  std::size_t skipped_lines = 0;  ///< lines of other message types, comments, blank lines
  std::map<std::string, std::size_t> skipped_types;  ///< skipped message type -> line count
  std::size_t odometry_count = 0;
  std::size_t laser_count = 0;
};

/// Parses a log; `origin` names it in error messages.
CarmenResult<CarmenLog> parse_carmen_log(std::istream& in, std::string_view origin);
CarmenResult<CarmenLog> read_carmen_log(const std::filesystem::path& path);

/// Where the odometry of each laser scan comes from.
enum class OdometrySource {
  /// The robot pose carried by the laser line (raw CARMEN logs).
  kLaserLine,
  /// The ODOM line with the same timestamp just before the laser line (the rule the data README
  /// gives for intel.gfs.log). In a log written by GMapping these ODOM poses are the previous
  /// scan's corrected pose plus the odometry increment since, so they carry GMapping's
  /// corrections.
  kPrecedingOdom,
  /// Raw odometry rebuilt from a log written by GMapping: the increment from scan k-1 to k is
  /// the motion from scan k-1's corrected pose (its laser line) to the ODOM line preceding scan
  /// k, chained from the ODOM line preceding the first scan. This undoes the re-basing.
  kUncorrected,
};

/// One laser scan with its odometry.
struct CarmenScan {
  double timestamp = 0.0;
  std::size_t line = 0;
  PlanarScan scan;
  Pose2 odometry;     ///< robot in odom, from the chosen source
  Pose2 laser_mount;  ///< laser in the robot frame (laser_pose relative to robot_pose)
  Pose2 log_pose;     ///< the robot pose the laser line carries (corrected in .gfs logs)
};

/// True for a log written by GMapping (it has NEFF lines): its laser poses are corrected and its
/// ODOM lines re-based (use OdometrySource::kUncorrected for raw odometry).
bool written_by_gmapping(const CarmenLog& log);

/// The laser scans of a log with odometry from `source`. kPrecedingOdom and kUncorrected need an
/// ODOM line with the laser's timestamp (within 1e-6 s) before every laser line.
CarmenResult<std::vector<CarmenScan>> carmen_scans(const CarmenLog& log, OdometrySource source);

}  // namespace vantage::slam
