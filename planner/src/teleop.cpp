#include <cmath>
#include <deque>

#include <vantage/base/options.hpp>
#include <vantage/grid/map_io.hpp>
#include <vantage/planner/grid_search.hpp>
#include <vantage/planner/teleop.hpp>

namespace vantage::planner {

const options::Schema<TeleopOptions>& TeleopOptions::schema() {
  static const options::Schema<TeleopOptions> s = [] {
    using O = TeleopOptions;
    options::Schema<SkeletonOptions> skeleton = SkeletonOptions::schema();
    skeleton.without("clearance").without("max_attach_distance");
    options::Schema<O> o;
    o.add("world_map", &O::world_map, "The building's map (map_server YAML) the route is made on")
        .add("spacing", &O::spacing, {.min = 0.1, .max = 100.0, .min_exclusive = false}, "m",
             "Distance between waypoints along the route")
        .nest("", &O::skeleton, skeleton)
        .check_with([](const O& v) { return v.validate(); });
    return o;
  }();
  return s;
}

PlannerResult<void> TeleopOptions::validate() const {
  if (auto e = schema().check_fields(*this)) {
    return fail(PlannerError::kInvalidOptions, "teleop.{}", *e);
  }
  if (auto ok = skeleton.validate(); !ok) return ok;
  return exclusion.validate();
}

std::vector<Eigen::Vector2d> route_waypoints(const Skeleton& skeleton, double spacing) {
  std::vector<Eigen::Vector2d> out;
  if (!skeleton.start || skeleton.cells.empty()) return out;
  const grid::GridGeometry& g = skeleton.geometry;
  // Breadth-first over the skeleton, from its cell nearest the start.
  grid::CellIndex first = skeleton.cells.front();
  double best = std::numeric_limits<double>::infinity();
  for (const grid::CellIndex& c : skeleton.cells) {
    const double d = (g.center(c) - g.center(*skeleton.start)).squaredNorm();
    if (d < best) {
      best = d;
      first = c;
    }
  }
  std::vector<std::uint8_t> seen(g.cell_count(), 0);
  std::deque<grid::CellIndex> queue{first};
  seen[g.linear(first)] = 1;
  const double spacing2 = spacing * spacing;
  const auto add = [&](grid::CellIndex c) {
    const Eigen::Vector2d p = g.center(c);
    for (const Eigen::Vector2d& w : out) {
      if ((w - p).squaredNorm() < spacing2) return;
    }
    out.push_back(p);
  };
  while (!queue.empty()) {
    const grid::CellIndex c = queue.front();
    queue.pop_front();
    add(c);
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const grid::CellIndex n{c.x + dx, c.y + dy};
        if (!skeleton.on_skeleton(n) || seen[g.linear(n)] != 0) continue;
        seen[g.linear(n)] = 1;
        queue.push_back(n);
      }
    }
  }
  // Skeleton pieces the search did not reach (other components) are not part of the route.
  return out;
}

PlannerResult<std::unique_ptr<TeleopGoalSelector>> TeleopGoalSelector::create(
    const TeleopOptions& options) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  if (options.world_map.empty()) {
    return fail(PlannerError::kInvalidOptions,
                "teleop.world_map: the planner needs the building's map (a map_server YAML)");
  }
  auto map = grid::load_map(options.world_map);
  if (!map) {
    return fail(PlannerError::kInvalidOptions, "teleop.world_map: {}", map.error().message);
  }
  return create(options, std::move(map->grid));
}

PlannerResult<std::unique_ptr<TeleopGoalSelector>> TeleopGoalSelector::create(
    const TeleopOptions& options, grid::OccupancyGrid map) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  auto builder = SkeletonBuilder::create(options.skeleton);
  if (!builder) return std::unexpected(builder.error());
  return std::unique_ptr<TeleopGoalSelector>(
      new TeleopGoalSelector(options, std::move(map), std::move(*builder)));
}

TeleopGoalSelector::TeleopGoalSelector(const TeleopOptions& options, grid::OccupancyGrid map,
                                       SkeletonBuilder builder)
    : options_(options), map_(std::move(map)), builder_(std::move(builder)) {}

namespace {
// Metres of travel a waypoint beyond the mapped free space counts as (more than any path).
constexpr double kBeyondSeenPenalty = 1e6;
}  // namespace

PlannerResult<GoalDecision> TeleopGoalSelector::select(const PlanningRequest& request) {
  if (auto ok = check_request(request, false); !ok) return std::unexpected(ok.error());
  const Eigen::Vector2d robot = request.robot.translation();
  if (waypoints_.empty()) {
    skeleton_ = builder_.build(map_, robot);
    waypoints_ = route_waypoints(skeleton_, options_.spacing);
  }
  if (!skeleton_.start) {
    GoalDecision d = finish_decision("teleop", {}, 0.0);
    d.outcome = SelectionOutcome::kNoFreeSpace;
    d.reason = "the robot is not in or near the building map's free space";
    return d;
  }
  const grid::GridGeometry& g = map_.geometry;
  grid::CellIndex from = g.cell_at(robot);
  if (!skeleton_.in_region(from)) from = *skeleton_.start;
  // Path lengths over the building's free region from the robot, to every cell.
  const std::vector<float> travel = path_lengths(g, skeleton_.region, from);
  const grid::GridGeometry& seen = request.map->geometry;
  const auto seen_free = [&](const Eigen::Vector2d& p) {
    const grid::CellIndex at = seen.cell_at(p);
    const std::int8_t v = seen.contains(at) ? request.map->at(at) : grid::kUnknown;
    return v >= 0 && v <= options_.skeleton.free_threshold;
  };
  // The cell where the shortest path from the robot to `target` leaves the mapped free space
  // (the path walked back from the target, downhill in `travel`); the target when it does not.
  const auto edge_of_seen = [&](grid::CellIndex target) {
    std::vector<grid::CellIndex> path{target};
    for (grid::CellIndex c = target; !(c == from);) {
      grid::CellIndex next = c;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const grid::CellIndex n{c.x + dx, c.y + dy};
          if (g.contains(n) && travel[g.linear(n)] < travel[g.linear(next)]) next = n;
        }
      }
      if (next == c) break;
      path.push_back(next);
      c = next;
    }
    grid::CellIndex edge = target;
    for (auto it = path.rbegin(); it != path.rend(); ++it) {
      if (!seen_free(g.center(*it))) break;
      edge = *it;
    }
    return edge;
  };
  std::vector<Candidate> candidates;
  for (std::size_t i = 0; i < waypoints_.size(); ++i) {
    Candidate c;
    const grid::CellIndex target = g.cell_at(waypoints_[i]);
    c.travel = travel[g.linear(target)];
    // A driver goes where they can see: a waypoint beyond the free space the robot has mapped
    // (which the navigator may have no map of yet) is approached by the edge of that space on
    // the way to it, and comes after the waypoints already in it.
    const bool beyond = !seen_free(waypoints_[i]);
    grid::CellIndex goal = target;
    if (beyond && std::isfinite(c.travel)) {
      goal = edge_of_seen(target);
      if (!(goal == from)) c.travel = travel[g.linear(goal)];
    }
    c.position = goal == from ? waypoints_[i] : g.center(goal);
    const Eigen::Vector2d to = c.position - robot;
    c.yaw = to.squaredNorm() > 0.0 ? std::atan2(to.y(), to.x()) : request.robot.yaw;
    c.gain = 1.0;
    c.group = static_cast<int>(i);
    c.status = exclusion_status(request, c.position, options_.exclusion);
    if (c.status == CandidateStatus::kEligible && !std::isfinite(c.travel)) {
      c.status = CandidateStatus::kUnreachable;
    }
    c.score = std::isfinite(c.travel) ? -c.travel : -std::numeric_limits<double>::max();
    if (beyond) c.score -= kBeyondSeenPenalty;
    candidates.push_back(c);
  }
  GoalDecision d = finish_decision("teleop", std::move(candidates), 0.0);
  if (d.outcome == SelectionOutcome::kInformationExhausted) {
    d.reason = "route complete: every waypoint visited";
  }
  d.metrics = {{"waypoints", static_cast<double>(waypoints_.size())}};
  return d;
}

}  // namespace vantage::planner
