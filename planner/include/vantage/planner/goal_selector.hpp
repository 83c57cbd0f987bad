#pragma once
// The goal-selection interface every exploration planner implements (csqmi, frontier,
// nbv_lines, and the planners other modules register as plugins): given the maps, the robot and the
// history, choose where to capture the next panorama, and say why, candidate by candidate.
// Positions are metres in the frame of the map (`map`).

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <vantage/base/options_fwd.hpp>
#include <vantage/base/pose2.hpp>
#include <vantage/grid/occupancy_grid.hpp>
#include <vantage/mapping/dense_angle_grid.hpp>
#include <vantage/planner/planner_error.hpp>

namespace vantage::planner {

struct PlanningRequest {
  /// The flattened occupancy grid (-1 unknown, 0..100); required.
  const grid::OccupancyGrid* map = nullptr;
  /// The angle grid, same geometry as `map`; required by csqmi, ignored by the others.
  const mapping::DenseAngleGrid* angle_grid = nullptr;
  Pose2 robot;
  std::span<const Eigen::Vector2d> captures;   ///< past panorama positions, oldest first
  std::span<const Eigen::Vector2d> reserved;   ///< goals held by other robots
  std::span<const Eigen::Vector2d> blacklist;  ///< goals that proved unreachable
  /// Optional: label uncertainty of the object map (the fusion of detections), frame `map`, in its
  /// own geometry (it need not match `map`): 0..100 = uncertainty in percent, -1 = no data.
  /// Read by label-based gains; ignored by csqmi, frontier and nbv_lines.
  const grid::OccupancyGrid* label_uncertainty = nullptr;
};

enum class CandidateStatus {
  kEligible,     ///< could be chosen
  kLowGain,      ///< gain below the planner's stopping threshold
  kReserved,     ///< too near another robot's goal
  kBlacklisted,  ///< too near a goal that proved unreachable
  kUnreachable,  ///< no path from the robot
};
std::string_view to_string(CandidateStatus status);

struct Candidate {
  Eigen::Vector2d position{0.0, 0.0};  ///< metres
  double yaw = 0.0;                    ///< heading at the goal, radians
  double gain = 0.0;    ///< the planner's gain: bits (csqmi), metres of frontier or of gap
  double travel = 0.0;  ///< path length from the robot on the grid, metres (inf: unreachable)
  double score = 0.0;   ///< what the choice maximises (gain traded against travel)
  int group = -1;       ///< the skeleton segment, frontier or sample the candidate stands for
  CandidateStatus status = CandidateStatus::kEligible;
};

enum class SelectionOutcome {
  kGoal,                  ///< a goal was chosen
  kNoCandidates,          ///< nothing to choose from (no skeleton, no frontier, no samples)
  kInformationExhausted,  ///< every candidate's gain is below the threshold
  kAllExcluded,           ///< candidates exist but all are reserved, blacklisted or unreachable
  kNoFreeSpace,           ///< the robot is not in or near free space
};
std::string_view to_string(SelectionOutcome outcome);

struct GoalDecision {
  std::string planner;
  SelectionOutcome outcome = SelectionOutcome::kNoCandidates;
  std::optional<Candidate> goal;
  std::vector<Candidate> candidates;  ///< eligible ones first, each part by score descending
  std::string reason;                 ///< one line for a person
  /// Planner-specific figures (skeleton cells, segments, panoramas evaluated, frontiers ...).
  std::vector<std::pair<std::string, double>> metrics;
};

class GoalSelector {
 public:
  virtual ~GoalSelector() = default;
  virtual std::string_view name() const = 0;
  /// Whether select() needs PlanningRequest::angle_grid (a caller waits for one).
  virtual bool needs_angle_grid() const { return false; }
  /// Chooses the next goal. Fails only when the request is malformed (no map, an angle grid of
  /// another geometry ...); "nothing left to explore" is a decision, not a failure.
  virtual PlannerResult<GoalDecision> select(const PlanningRequest& request) = 0;
};

/// Keeps goals apart from other robots' goals and away from goals that failed.
struct ExclusionOptions {
  double goal_separation = 0.5;   ///< metres from another robot's goal (the seed's pan_goal_tol)
  double blacklist_radius = 0.5;  ///< metres from a blacklisted goal
  /// Metres from a past capture: a panorama taken there already saw what can be seen from
  /// there (what it did not resolve, too near or hidden, another one there will not either).
  /// 0 = off.
  double revisit_radius = 0.5;

  PlannerResult<void> validate() const;
  /// Names, ranges, units and descriptions of the options above (parameters of a planner).
  static const options::Schema<ExclusionOptions>& schema();
};

/// kBlacklisted / kReserved when `position` is too near one of the request's blacklisted or
/// reserved goals, kLowGain when it is within revisit_radius of a past capture, else kEligible.
CandidateStatus exclusion_status(const PlanningRequest& request, const Eigen::Vector2d& position,
                                 const ExclusionOptions& options);

/// Completes a decision: candidates with gain < min_gain become kLowGain, eligible candidates
/// are sorted by score (descending) ahead of the others, the best eligible one is the goal, and
/// outcome and reason are set.
GoalDecision finish_decision(std::string planner, std::vector<Candidate> candidates,
                             double min_gain);

/// Checks the parts of a request every planner needs (a map with consistent geometry).
PlannerResult<void> check_request(const PlanningRequest& request, bool needs_angle_grid);

}  // namespace vantage::planner
