#include <algorithm>

#include <fmt/format.h>

#include <vantage/base/options.hpp>
#include <vantage/planner/navigator.hpp>

namespace vantage::planner {

std::string_view to_string(NavigationState state) {
  switch (state) {
    case NavigationState::kIdle:
      return "idle";
    case NavigationState::kActive:
      return "active";
    case NavigationState::kSucceeded:
      return "succeeded";
    case NavigationState::kFailed:
      return "failed";
  }
  return "unknown";
}

const options::Schema<NavigatorOptions>& NavigatorOptions::schema() {
  static const options::Schema<NavigatorOptions> schema = [] {
    options::Schema<NavigatorOptions> s;
    s.nest("costmap", &NavigatorOptions::costmap, CostmapOptions::schema())
        .nest("global_planner", &NavigatorOptions::planner, GlobalPlannerOptions::schema())
        .nest("controller", &NavigatorOptions::follower, FollowerOptions::schema())
        .add("max_replans", &NavigatorOptions::max_replans, {0, 100000}, "",
             "Replans per goal (map changes, recoveries) before it fails");
    return s;
  }();
  return schema;
}

PlannerResult<void> NavigatorOptions::validate() const {
  // The parts first: their messages name their options with the part ("controller.lookahead").
  if (auto ok = costmap.validate(); !ok) return ok;
  if (auto ok = planner.validate(); !ok) return ok;
  if (auto ok = follower.validate(); !ok) return ok;
  if (auto e = schema().check_fields(*this)) return fail(PlannerError::kInvalidOptions, "{}", *e);
  return {};
}

namespace {

// The costmap paths are planned on keeps the robot's centre as far from obstacles as the
// follower needs beside it (its robot_radius + safety_margin / 2): a path through a narrower gap
// is one the follower would refuse to drive.
CostmapOptions planning_costmap(const NavigatorOptions& o) {
  CostmapOptions c = o.costmap;
  c.robot_radius =
      std::max(c.robot_radius, o.follower.robot_radius + 0.5 * o.follower.safety_margin);
  c.inflation_radius = std::max(c.inflation_radius, c.robot_radius);
  return c;
}

}  // namespace

PlannerResult<Navigator> Navigator::create(const NavigatorOptions& options) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  auto costmaps = CostmapBuilder::create(planning_costmap(options));
  auto planner = GlobalPlanner::create(options.planner);
  auto follower = PathFollower::create(options.follower);
  if (!costmaps) return std::unexpected(costmaps.error());
  if (!planner) return std::unexpected(planner.error());
  if (!follower) return std::unexpected(follower.error());
  return Navigator(options, std::move(*costmaps), std::move(*planner), std::move(*follower));
}

void Navigator::update_map(const grid::OccupancyGrid& map, Time) {
  // A map that grew (a mapper's bounding box) moves the lattice: the path's cells are
  // re-indexed through their centres so that they name the same places.
  if (costmap_ && costmap_->geometry != map.geometry) {
    for (grid::CellIndex& c : path_.cells) c = map.geometry.cell_at(costmap_->geometry.center(c));
  }
  costmap_ = costmaps_.build(map);
  if (state_ == NavigationState::kActive &&
      path_blocked(*costmap_, path_, follower_.progress_index())) {
    replan_pending_ = true;
  }
}

bool Navigator::replan(const Pose2& pose, Time now, std::string_view why) {
  if (!costmap_ || !goal_) {
    state_ = NavigationState::kFailed;
    failure_ = "no map";
    follower_.clear();
    return false;
  }
  // The goal must leave the follower its safety margin, or the robot stops short of it.
  const std::uint8_t stop_cost = costmaps_.options().cost_at(options_.follower.robot_radius +
                                                             options_.follower.safety_margin);
  Path path = planner_.plan(*costmap_, pose.translation(), *goal_, stop_cost);
  if (!path.ok()) {
    state_ = NavigationState::kFailed;
    failure_ = fmt::format("no path ({}) {}", to_string(path.status), why);
    follower_.clear();
    return false;
  }
  path_ = std::move(path);
  path_changed_ = true;
  follower_.set_path(path_.points, now, /*keep_recoveries=*/state_ == NavigationState::kActive);
  state_ = NavigationState::kActive;
  return true;
}

NavigationState Navigator::set_goal(const Eigen::Vector2d& goal, const Pose2& pose, Time now) {
  goal_ = goal;
  replans_ = 0;
  failure_.clear();
  replan_pending_ = false;
  state_ = NavigationState::kIdle;
  replan(pose, now, "to the goal");
  return state_;
}

void Navigator::cancel() {
  goal_.reset();
  follower_.clear();
  state_ = NavigationState::kIdle;
}

NavigatorOutput Navigator::step(Time now, const Pose2& pose, const PlanarScan* scan,
                                const Pose2& laser_in_base) {
  last_pose_ = pose;
  if (state_ == NavigationState::kActive && replan_pending_) {
    replan_pending_ = false;
    if (++replans_ > options_.max_replans) {
      state_ = NavigationState::kFailed;
      failure_ = fmt::format("gave up after {} replans", options_.max_replans);
      follower_.clear();
    } else {
      replan(pose, now, "after a map change");
    }
  }
  NavigatorOutput out;
  const FollowerOutput f = follower_.update(now, pose, scan, laser_in_base);
  out.cmd = f.cmd;
  out.follower = f.state;
  if (state_ == NavigationState::kActive) {
    if (f.state == FollowerState::kSucceeded) {
      state_ = NavigationState::kSucceeded;
    } else if (f.state == FollowerState::kFailed) {
      state_ = NavigationState::kFailed;
      failure_ = fmt::format("blocked: {} recoveries did not help", follower_.recoveries());
    } else if (f.replan) {
      if (++replans_ > options_.max_replans) {
        state_ = NavigationState::kFailed;
        failure_ = fmt::format("gave up after {} replans", options_.max_replans);
        follower_.clear();
      } else {
        replan(pose, now, "after a recovery");
      }
    }
  }
  out.state = state_;
  out.path_changed = path_changed_;
  path_changed_ = false;
  return out;
}

}  // namespace vantage::planner
