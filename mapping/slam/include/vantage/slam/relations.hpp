#pragma once
// The relative-relations metric of Kummerle et al. 2009 ("On measuring the accuracy of SLAM
// algorithms"): for each ground-truth relation delta*_ij (the pose at t_j in the frame of the
// pose at t_i) the error is e = delta*_ij^-1 * (x_i^-1 * x_j); reported are the mean and the
// (population) standard deviation of |translation(e)| in metres and |rotation(e)| in degrees
// over the relations whose two ends are both on the evaluated trajectory.
//
// Time alignment: relation files carry absolute timestamps, trajectories the log's. A relation
// end at t is the trajectory pose whose timestamp plus `time_offset` is nearest to t, if that is
// within `tolerance`; relations with an end that has no such pose, or whose two ends fall on the
// same pose (Kummerle's Intel file has relations between timestamps 5-25 ms apart), are not
// used. With no offset
// given it is estimated: the offset at which the most trajectory timestamps coincide (within
// the tolerance) with a relation timestamp, refined to the median residual of those matches.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include <vantage/base/pose2.hpp>
#include <vantage/base/result.hpp>

namespace vantage::slam {

enum class RelationsError {
  kFile,       ///< the file cannot be opened or read
  kMalformed,  ///< a line that is not `t1 t2 x y z roll pitch yaw`
  kNoOverlap,  ///< no relation has both ends on the trajectory
};

std::string_view to_string(RelationsError code);

template <typename T>
using RelationsResult = Result<T, RelationsError>;

struct Relation {
  double t1 = 0.0;  ///< seconds (absolute in Kummerle's files)
  double t2 = 0.0;
  Pose2 delta;  ///< the pose at t2 in the frame of the pose at t1 (x, y, yaw)
  std::size_t line = 0;
};

/// Reads `t1 t2 x y z roll pitch yaw` lines (z, roll, pitch ignored; # comments and blank lines
/// skipped). Errors name the file and line.
RelationsResult<std::vector<Relation>> read_relations(const std::filesystem::path& path);
RelationsResult<std::vector<Relation>> parse_relations(std::string_view text,
                                                       std::string_view origin);

struct TimedPose {
  double timestamp = 0.0;  ///< seconds on the trajectory's clock
  Pose2 pose;
};

struct RelationsOptions {
  std::optional<double> time_offset;  ///< relation time = trajectory time + offset; unset: estimate
  /// Seconds. GMapping's logs print 6 significant digits (10 ms steps beyond 1000 s): half a
  /// step plus 1 ms of jitter.
  double tolerance = 0.006;
};

struct RelationsReport {
  std::size_t relations_total = 0;
  std::size_t relations_used = 0;
  std::size_t relations_same_pose = 0;  ///< both ends matched one pose: not measurable, not used
  double time_offset = 0.0;             ///< the offset used (given or estimated)
  double trans_mean = 0.0;              ///< metres
  double trans_std = 0.0;
  double trans_max = 0.0;
  double rot_mean_deg = 0.0;
  double rot_std_deg = 0.0;
  double rot_max_deg = 0.0;
  double trans_sq_mean = 0.0;  ///< m^2
};

/// The offset that best aligns trajectory timestamps with relation timestamps (see above).
/// Returns nothing when no trajectory timestamp lies within the tolerance of any relation
/// timestamp for any offset.
std::optional<double> estimate_time_offset(std::span<const Relation> relations,
                                           std::span<const double> trajectory_times,
                                           double tolerance);

/// Scores `trajectory` (any order of timestamps) on `relations`.
RelationsResult<RelationsReport> evaluate_relations(std::span<const Relation> relations,
                                                    std::span<const TimedPose> trajectory,
                                                    const RelationsOptions& options = {});

}  // namespace vantage::slam
