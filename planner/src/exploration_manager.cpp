#include <cmath>

#include <fmt/format.h>

#include <vantage/base/options.hpp>
#include <vantage/planner/exploration_manager.hpp>

#include "check.hpp"

namespace vantage::planner {

std::string_view to_string(MissionState state) {
  switch (state) {
    case MissionState::kIdle:
      return "idle";
    case MissionState::kCapturing:
      return "capturing";
    case MissionState::kPlanning:
      return "planning";
    case MissionState::kNavigating:
      return "navigating";
    case MissionState::kFinished:
      return "finished";
  }
  return "unknown";
}

std::string_view to_string(StopReason reason) {
  switch (reason) {
    case StopReason::kNone:
      return "none";
    case StopReason::kInformationExhausted:
      return "information_exhausted";
    case StopReason::kNoCandidates:
      return "no_candidates";
    case StopReason::kAllExcluded:
      return "all_excluded";
    case StopReason::kNoFreeSpace:
      return "no_free_space";
    case StopReason::kTimeBudget:
      return "time_budget";
    case StopReason::kDistanceBudget:
      return "distance_budget";
    case StopReason::kPanoramaBudget:
      return "panorama_budget";
    case StopReason::kTooManyFailures:
      return "too_many_failures";
    case StopReason::kPlannerError:
      return "planner_error";
    case StopReason::kCaptureFailed:
      return "capture_failed";
    case StopReason::kCanceled:
      return "canceled";
  }
  return "unknown";
}

std::string_view to_string(ActionKind kind) {
  switch (kind) {
    case ActionKind::kNone:
      return "none";
    case ActionKind::kCapturePanorama:
      return "capture_panorama";
    case ActionKind::kPlan:
      return "plan";
    case ActionKind::kNavigate:
      return "navigate";
    case ActionKind::kStop:
      return "stop";
  }
  return "unknown";
}

const options::Schema<ExplorationOptions>& ExplorationOptions::schema() {
  static const options::Schema<ExplorationOptions> s = [] {
    options::Schema<ExplorationOptions> o;
    o.add("max_consecutive_failures", &ExplorationOptions::max_consecutive_failures, {1, 1000}, "",
          "Navigation failures in a row that end the mission")
        .add("failure_progress_distance", &ExplorationOptions::progress_distance, {0.0, 1000.0},
             "m",
             "Distance a failed navigation must have driven for the count of failures in a row "
             "to start afresh (the goal was lost to new map knowledge, not to a stuck robot)");
    return o;
  }();
  return s;
}

PlannerResult<void> ExplorationOptions::validate() const {
  if (auto e = schema().check_fields(*this)) {
    return fail(PlannerError::kInvalidOptions, "exploration.{}", *e);
  }
  if (!(budget.time > 0.0) || !(budget.distance > 0.0) || budget.panoramas < 1) {
    return fail(PlannerError::kInvalidOptions,
                "mission budgets must be positive (time {} s, distance {} m, panoramas {})",
                budget.time, budget.distance, budget.panoramas);
  }
  return {};
}

PlannerResult<ExplorationManager> ExplorationManager::create(
    const ExplorationOptions& options, std::unique_ptr<GoalSelector> selector) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  if (!selector) return fail(PlannerError::kInvalidOptions, "exploration needs a goal selector");
  return ExplorationManager(options, std::move(selector));
}

void ExplorationManager::log(Time now, std::string text) {
  events_.push_back({now, std::move(text)});
}

void ExplorationManager::track(const Pose2& pose) {
  const Eigen::Vector2d p = pose.translation();
  if (last_position_) distance_ += (p - *last_position_).norm();
  last_position_ = p;
}

std::optional<StopReason> ExplorationManager::budget_spent(Time now) const {
  if (elapsed(now) >= options_.budget.time) return StopReason::kTimeBudget;
  if (distance_ >= options_.budget.distance) return StopReason::kDistanceBudget;
  return std::nullopt;
}

ManagerAction ExplorationManager::stop(Time now, StopReason reason, std::string_view detail) {
  state_ = MissionState::kFinished;
  stop_reason_ = reason;
  goal_.reset();
  log(now, fmt::format("mission finished: {}{}{}", to_string(reason), detail.empty() ? "" : ": ",
                       detail));
  return {ActionKind::kStop, {0.0, 0.0}, 0.0};
}

ManagerAction ExplorationManager::start(Time now, const Pose2& pose) {
  detail::check(state_ == MissionState::kIdle, "ExplorationManager::start: mission not started");
  started_ = now;
  track(pose);
  state_ = MissionState::kCapturing;
  log(now, fmt::format("mission started at ({:.2f}, {:.2f}) with planner {}", pose.x, pose.y,
                       selector_->name()));
  return {ActionKind::kCapturePanorama, pose.translation(), pose.yaw};
}

ManagerAction ExplorationManager::capture_finished(Time now, const Pose2& pose) {
  if (state_ == MissionState::kFinished) return {};
  detail::check(state_ == MissionState::kCapturing,
                "ExplorationManager::capture_finished: no capture was asked for");
  track(pose);
  captures_.push_back(pose.translation());
  log(now, fmt::format("panorama {} at ({:.2f}, {:.2f})", captures_.size(), pose.x, pose.y));
  if (static_cast<int>(captures_.size()) >= options_.budget.panoramas) {
    return stop(now, StopReason::kPanoramaBudget,
                fmt::format("{} panoramas captured", captures_.size()));
  }
  if (auto spent = budget_spent(now)) return stop(now, *spent, "");
  state_ = MissionState::kPlanning;
  return {ActionKind::kPlan, {0.0, 0.0}, 0.0};
}

ManagerAction ExplorationManager::plan(Time now, const Pose2& pose, const grid::OccupancyGrid& map,
                                       const mapping::DenseAngleGrid* angle_grid,
                                       std::span<const Eigen::Vector2d> reserved) {
  PlanningMaps maps;
  maps.map = &map;
  maps.angle_grid = angle_grid;
  maps.reserved = reserved;
  return plan(now, pose, maps);
}

ManagerAction ExplorationManager::capture_failed(Time now, std::string_view why) {
  if (state_ == MissionState::kFinished) return {};
  detail::check(state_ == MissionState::kCapturing,
                "ExplorationManager::capture_failed: no capture was asked for");
  return stop(now, StopReason::kCaptureFailed, why);
}

ManagerAction ExplorationManager::cancel(Time now, std::string_view why) {
  if (state_ == MissionState::kFinished) return {};
  if (state_ == MissionState::kIdle) started_ = now;
  return stop(now, StopReason::kCanceled, why);
}

ManagerAction ExplorationManager::plan(Time now, const Pose2& pose, const PlanningMaps& maps) {
  if (state_ == MissionState::kFinished) return {};
  detail::check(state_ == MissionState::kPlanning,
                "ExplorationManager::plan: planning was not asked for");
  detail::check(maps.map != nullptr, "ExplorationManager::plan: no map");
  track(pose);
  if (auto spent = budget_spent(now)) return stop(now, *spent, "");
  PlanningRequest request;
  request.map = maps.map;
  request.angle_grid = maps.angle_grid;
  request.label_uncertainty = maps.label_uncertainty;
  request.robot = pose;
  request.captures = captures_;
  request.reserved = maps.reserved;
  request.blacklist = blacklist_;
  auto decision = selector_->select(request);
  DecisionRecord record;
  record.index = static_cast<int>(decisions_.size());
  record.stamp = now;
  record.robot = pose;
  record.panoramas = static_cast<int>(captures_.size());
  if (!decision) {
    record.decision.planner = std::string(selector_->name());
    record.decision.reason = decision.error().message;
    record.stop = StopReason::kPlannerError;
    decisions_.push_back(std::move(record));
    return stop(now, StopReason::kPlannerError, decision.error().message);
  }
  record.decision = std::move(*decision);
  const GoalDecision& d = record.decision;
  if (d.outcome == SelectionOutcome::kGoal) {
    goal_ = d.goal->position;
    navigation_start_ = pose.translation();
    state_ = MissionState::kNavigating;
    const ManagerAction action{ActionKind::kNavigate, d.goal->position, d.goal->yaw};
    log(now, fmt::format("decision {}: {}", record.index, d.reason));
    decisions_.push_back(std::move(record));
    return action;
  }
  StopReason reason = StopReason::kNoCandidates;
  if (d.outcome == SelectionOutcome::kInformationExhausted)
    reason = StopReason::kInformationExhausted;
  if (d.outcome == SelectionOutcome::kAllExcluded) reason = StopReason::kAllExcluded;
  if (d.outcome == SelectionOutcome::kNoFreeSpace) reason = StopReason::kNoFreeSpace;
  record.stop = reason;
  const std::string why = d.reason;
  decisions_.push_back(std::move(record));
  return stop(now, reason, why);
}

ManagerAction ExplorationManager::navigation_finished(Time now, const Pose2& pose, bool reached,
                                                      std::string_view why) {
  if (state_ == MissionState::kFinished) return {};
  detail::check(state_ == MissionState::kNavigating,
                "ExplorationManager::navigation_finished: no navigation was under way");
  track(pose);
  const Eigen::Vector2d goal = goal_.value_or(pose.translation());
  goal_.reset();
  if (reached) {
    failures_in_a_row_ = 0;
    log(now, fmt::format("reached ({:.2f}, {:.2f})", goal.x(), goal.y()));
    if (auto spent = budget_spent(now)) return stop(now, *spent, "");
    state_ = MissionState::kCapturing;
    return {ActionKind::kCapturePanorama, pose.translation(), pose.yaw};
  }
  const double progress = (pose.translation() - navigation_start_).norm();
  failures_in_a_row_ = progress >= options_.progress_distance ? 1 : failures_in_a_row_ + 1;
  blacklist_.push_back(goal);
  log(now, fmt::format("could not reach ({:.2f}, {:.2f}){}{}: blacklisted", goal.x(), goal.y(),
                       why.empty() ? "" : ": ", why));
  if (failures_in_a_row_ >= options_.max_consecutive_failures) {
    return stop(now, StopReason::kTooManyFailures,
                fmt::format("{} navigation failures in a row", failures_in_a_row_));
  }
  if (auto spent = budget_spent(now)) return stop(now, *spent, "");
  state_ = MissionState::kPlanning;
  return {ActionKind::kPlan, {0.0, 0.0}, 0.0};
}

ManagerAction ExplorationManager::update(Time now, const Pose2& pose) {
  if (state_ == MissionState::kIdle || state_ == MissionState::kFinished) return {};
  track(pose);
  if (auto spent = budget_spent(now)) {
    return stop(now, *spent,
                *spent == StopReason::kTimeBudget ? fmt::format("{:.1f} s elapsed", elapsed(now))
                                                  : fmt::format("{:.1f} m driven", distance_));
  }
  return {};
}

}  // namespace vantage::planner
