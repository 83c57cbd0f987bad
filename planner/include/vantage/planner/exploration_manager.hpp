#pragma once
// The exploration loop as a pure state machine: capture a panorama, choose a goal, navigate to
// it, capture again, ... until the planner finds nothing worth a panorama or a mission budget
// (time, distance, panoramas) is spent. Goals the robot failed to reach are blacklisted. Every
// planning decision (candidates, scores, chosen goal, reason) and every event of the mission is
// kept as a record for the component to publish and log.
//
// The caller drives it with events and carries out the action each returns:
//   start()               -> kCapturePanorama
//   capture_finished()    -> kPlan (or kStop: panorama budget)
//   capture_failed()      -> kStop (the panorama could not be taken)
//   plan(maps)            -> kNavigate (goal) or kStop (nothing left, planner error)
//   navigation_finished() -> kCapturePanorama (reached) or kPlan (failed: blacklisted) or kStop
//   update(pose)          -> kStop when the time or distance budget runs out, else kNone
// Times are those of the mission's clock (simulated or real).

#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include <vantage/base/options_fwd.hpp>
#include <vantage/base/pose2.hpp>
#include <vantage/base/time.hpp>
#include <vantage/planner/goal_selector.hpp>

namespace vantage::planner {

struct MissionBudget {
  double time = std::numeric_limits<double>::infinity();      ///< seconds from start()
  double distance = std::numeric_limits<double>::infinity();  ///< metres driven
  int panoramas = std::numeric_limits<int>::max();            ///< panoramas captured
};

struct ExplorationOptions {
  MissionBudget budget;
  int max_consecutive_failures = 3;  ///< navigation failures in a row before giving up
  /// Metres; a failed navigation that took the robot at least this far from where it started
  /// (the goal was lost to what the map learnt on the way, not to a stuck robot) still
  /// blacklists its goal but starts the count of failures in a row afresh.
  double progress_distance = 1.0;

  PlannerResult<void> validate() const;
  /// max_consecutive_failures and failure_progress_distance (the budgets, infinite here, are
  /// set by their owner: a component says "0 = none").
  static const options::Schema<ExplorationOptions>& schema();
};

enum class MissionState { kIdle, kCapturing, kPlanning, kNavigating, kFinished };
std::string_view to_string(MissionState state);

enum class StopReason {
  kNone,
  kInformationExhausted,  ///< every candidate's gain fell below the planner's threshold
  kNoCandidates,          ///< nothing left to go to (no frontier, no skeleton, no samples)
  kAllExcluded,           ///< what is left is blacklisted or held by other robots
  kNoFreeSpace,           ///< the robot is not in free space
  kTimeBudget,
  kDistanceBudget,
  kPanoramaBudget,
  kTooManyFailures,  ///< max_consecutive_failures navigation failures in a row
  kPlannerError,     ///< the planner rejected its input
  kCaptureFailed,    ///< a panorama could not be captured
  kCanceled,         ///< the mission was stopped from outside
};
std::string_view to_string(StopReason reason);

enum class ActionKind { kNone, kCapturePanorama, kPlan, kNavigate, kStop };
std::string_view to_string(ActionKind kind);

struct ManagerAction {
  ActionKind kind = ActionKind::kNone;
  Eigen::Vector2d goal{0.0, 0.0};  ///< kNavigate: metres, map frame
  double yaw = 0.0;                ///< kNavigate: heading at the goal
};

/// One planning decision, as published and logged.
struct DecisionRecord {
  int index = 0;  ///< 0, 1, 2 ... in the mission
  Time stamp;
  Pose2 robot;
  int panoramas = 0;  ///< captured before this decision
  GoalDecision decision;
  StopReason stop = StopReason::kNone;  ///< set when this decision ended the mission
};

/// What a planning step reads: the maps of one moment and the goals of other robots.
struct PlanningMaps {
  /// The flattened occupancy grid (-1 unknown, 0..100), frame `map`; required.
  const grid::OccupancyGrid* map = nullptr;
  /// The angle grid in the geometry of `map`; required by selectors that need it.
  const mapping::DenseAngleGrid* angle_grid = nullptr;
  /// Label uncertainty (0..100 %, -1 no data), frame `map`, any geometry; optional.
  const grid::OccupancyGrid* label_uncertainty = nullptr;
  std::span<const Eigen::Vector2d> reserved;  ///< goals held by other robots
};

/// Anything else that happened: captures, arrivals, failures, blacklisting, stops.
struct MissionEvent {
  Time stamp;
  std::string text;
};

class ExplorationManager {
 public:
  static PlannerResult<ExplorationManager> create(const ExplorationOptions& options,
                                                  std::unique_ptr<GoalSelector> selector);

  ManagerAction start(Time now, const Pose2& pose);
  /// The panorama at `pose` is in the maps.
  ManagerAction capture_finished(Time now, const Pose2& pose);
  /// Chooses the next goal on the current maps; `reserved` = other robots' goals.
  ManagerAction plan(Time now, const Pose2& pose, const grid::OccupancyGrid& map,
                     const mapping::DenseAngleGrid* angle_grid,
                     std::span<const Eigen::Vector2d> reserved = {});
  /// The same with every input of a planning step; `maps.map` must be set.
  ManagerAction plan(Time now, const Pose2& pose, const PlanningMaps& maps);
  /// The panorama asked for could not be taken (`why` says what happened): the mission ends.
  ManagerAction capture_failed(Time now, std::string_view why);
  /// Ends the mission from outside (an operator, a supervisor); no-op once finished.
  ManagerAction cancel(Time now, std::string_view why);
  ManagerAction navigation_finished(Time now, const Pose2& pose, bool reached,
                                    std::string_view why = {});
  /// Pose updates: distance driven and the time and distance budgets.
  ManagerAction update(Time now, const Pose2& pose);

  MissionState state() const { return state_; }
  StopReason stop_reason() const { return stop_reason_; }
  const GoalSelector& selector() const { return *selector_; }
  /// Replaces the goal selector (new options at run time); the mission goes on with its
  /// history. A null selector is ignored.
  void replace_selector(std::unique_ptr<GoalSelector> selector) {
    if (selector) selector_ = std::move(selector);
  }
  const std::vector<Eigen::Vector2d>& captures() const { return captures_; }
  const std::vector<Eigen::Vector2d>& blacklist() const { return blacklist_; }
  std::optional<Eigen::Vector2d> current_goal() const { return goal_; }
  double distance_driven() const { return distance_; }
  double elapsed(Time now) const { return started_ ? to_seconds(now - *started_) : 0.0; }
  const std::vector<DecisionRecord>& decisions() const { return decisions_; }
  const std::vector<MissionEvent>& events() const { return events_; }

 private:
  ExplorationManager(const ExplorationOptions& options, std::unique_ptr<GoalSelector> selector)
      : options_(options), selector_(std::move(selector)) {}
  ManagerAction stop(Time now, StopReason reason, std::string_view detail);
  /// A budget that ran out at `now`, if any.
  std::optional<StopReason> budget_spent(Time now) const;
  void track(const Pose2& pose);
  void log(Time now, std::string text);

  ExplorationOptions options_;
  std::unique_ptr<GoalSelector> selector_;
  MissionState state_ = MissionState::kIdle;
  StopReason stop_reason_ = StopReason::kNone;
  std::optional<Time> started_;
  std::optional<Eigen::Vector2d> last_position_;
  double distance_ = 0.0;
  std::vector<Eigen::Vector2d> captures_;
  std::vector<Eigen::Vector2d> blacklist_;
  std::optional<Eigen::Vector2d> goal_;
  Eigen::Vector2d navigation_start_ = Eigen::Vector2d::Zero();
  int failures_in_a_row_ = 0;
  std::vector<DecisionRecord> decisions_;
  std::vector<MissionEvent> events_;
};

}  // namespace vantage::planner
