#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <queue>

#include <vantage/base/options.hpp>
#include <vantage/planner/global_planner.hpp>

namespace vantage::planner {

std::string_view to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOk:
      return "ok";
    case PlanStatus::kStartOutside:
      return "start_outside";
    case PlanStatus::kStartBlocked:
      return "start_blocked";
    case PlanStatus::kGoalBlocked:
      return "goal_blocked";
    case PlanStatus::kNoPath:
      return "no_path";
  }
  return "unknown";
}

const options::Schema<GlobalPlannerOptions>& GlobalPlannerOptions::schema() {
  static const options::Schema<GlobalPlannerOptions> schema = [] {
    options::Schema<GlobalPlannerOptions> s;
    s.add("cost_weight", &GlobalPlannerOptions::cost_weight, {0.0, 1000.0}, "",
          "How much inflation cost lengthens a step")
        .add("goal_tolerance", &GlobalPlannerOptions::goal_tolerance, {0.0, 10.0}, "m",
             "Distance an impassable goal may move to a passable cell")
        .add("escape_distance", &GlobalPlannerOptions::escape_distance, {0.0, 10.0}, "m",
             "Distance an impassable start may leave through non-lethal cells");
    return s;
  }();
  return schema;
}

PlannerResult<void> GlobalPlannerOptions::validate() const {
  if (auto e = schema().check_fields(*this)) {
    return fail(PlannerError::kInvalidOptions, "global_planner.{}", *e);
  }
  return {};
}

std::optional<CellPath> astar(const Costmap& costmap, grid::CellIndex start, grid::CellIndex goal,
                              double cost_weight) {
  const grid::GridGeometry& g = costmap.geometry;
  if (!costmap.passable(start) || !costmap.passable(goal)) return std::nullopt;
  const double res = g.resolution;
  const auto heuristic = [&](grid::CellIndex c) {
    const double dx = std::abs(c.x - goal.x), dy = std::abs(c.y - goal.y);
    return res * (std::max(dx, dy) + (std::numbers::sqrt2 - 1.0) * std::min(dx, dy));
  };
  const std::size_t n = g.cell_count();
  std::vector<double> cost(n, std::numeric_limits<double>::infinity());
  std::vector<std::int32_t> parent(n, -1);
  std::vector<std::uint8_t> closed(n, 0);
  using Entry = std::pair<double, std::int32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  const auto s = static_cast<std::int32_t>(g.linear(start));
  const auto t = static_cast<std::int32_t>(g.linear(goal));
  cost[static_cast<std::size_t>(s)] = 0.0;
  open.push({heuristic(start), s});
  while (!open.empty()) {
    const std::int32_t i = open.top().second;
    open.pop();
    const auto ui = static_cast<std::size_t>(i);
    if (closed[ui] != 0) continue;
    closed[ui] = 1;
    if (i == t) break;
    const grid::CellIndex c = g.from_linear(ui);
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const grid::CellIndex q{c.x + dx, c.y + dy};
        if (!costmap.passable(q)) continue;
        const bool diagonal = dx != 0 && dy != 0;
        if (diagonal &&
            (!costmap.passable({c.x + dx, c.y}) || !costmap.passable({c.x, c.y + dy}))) {
          continue;
        }
        const std::size_t j = g.linear(q);
        if (closed[j] != 0) continue;
        const double nc = cost[ui] + step_cost(diagonal ? res * std::numbers::sqrt2 : res,
                                               costmap.cost[j], cost_weight);
        if (nc < cost[j]) {
          cost[j] = nc;
          parent[j] = i;
          open.push({nc + heuristic(q), static_cast<std::int32_t>(j)});
        }
      }
    }
  }
  if (closed[static_cast<std::size_t>(t)] == 0) return std::nullopt;
  CellPath path;
  path.cost = cost[static_cast<std::size_t>(t)];
  for (std::int32_t i = t; i >= 0; i = parent[static_cast<std::size_t>(i)]) {
    path.cells.push_back(g.from_linear(static_cast<std::size_t>(i)));
  }
  std::reverse(path.cells.begin(), path.cells.end());
  for (std::size_t k = 1; k < path.cells.size(); ++k) {
    const bool diagonal =
        path.cells[k].x != path.cells[k - 1].x && path.cells[k].y != path.cells[k - 1].y;
    path.length += diagonal ? res * std::numbers::sqrt2 : res;
  }
  return path;
}

namespace {

// Breadth-first search from `from` through cells with cost below `limit`, up to `radius`
// metres, for the nearest cell costing at most `target_cost` (Euclidean, among those reached).
std::optional<std::vector<grid::CellIndex>> route_to_passable(const Costmap& costmap,
                                                              grid::CellIndex from, double radius,
                                                              std::uint8_t limit,
                                                              std::uint8_t target_cost =
                                                                  kMaxFreeCost) {
  const grid::GridGeometry& g = costmap.geometry;
  if (!g.contains(from)) return std::nullopt;
  const auto target = [&](grid::CellIndex c) { return costmap.at(c) <= target_cost; };
  if (target(from)) return std::vector<grid::CellIndex>{from};
  const int r = static_cast<int>(std::ceil(radius / g.resolution));
  const int side = 2 * r + 1;
  std::vector<std::int32_t> parent(static_cast<std::size_t>(side) * side, -2);
  const auto local = [&](grid::CellIndex c) {
    return (c.y - from.y + r) * side + (c.x - from.x + r);
  };
  std::vector<grid::CellIndex> queue{from};
  parent[static_cast<std::size_t>(local(from))] = -1;
  std::optional<grid::CellIndex> best;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const grid::CellIndex c = queue[head];
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const grid::CellIndex q{c.x + dx, c.y + dy};
        if ((dx == 0 && dy == 0) || !g.contains(q) || std::abs(q.x - from.x) > r ||
            std::abs(q.y - from.y) > r) {
          continue;
        }
        const double d = std::hypot(q.x - from.x, q.y - from.y) * g.resolution;
        auto& p = parent[static_cast<std::size_t>(local(q))];
        if (p != -2 || d > radius) continue;
        p = local(c);
        if (target(q)) {
          if (d < best_d) {
            best_d = d;
            best = q;
          }
          continue;
        }
        if (costmap.at(q) < limit) queue.push_back(q);
      }
    }
  }
  if (!best) return std::nullopt;
  std::vector<grid::CellIndex> route;
  for (std::int32_t i = local(*best); i >= 0; i = parent[static_cast<std::size_t>(i)]) {
    route.push_back({from.x - r + i % side, from.y - r + i / side});
  }
  std::reverse(route.begin(), route.end());
  return route;
}

}  // namespace

PlannerResult<GlobalPlanner> GlobalPlanner::create(const GlobalPlannerOptions& options) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  return GlobalPlanner(options);
}

Path GlobalPlanner::plan(const Costmap& costmap, const Eigen::Vector2d& start,
                         const Eigen::Vector2d& goal, std::uint8_t goal_max_cost) const {
  const grid::GridGeometry& g = costmap.geometry;
  Path out;
  const grid::CellIndex s = g.cell_at(start), t = g.cell_at(goal);
  if (!g.contains(s)) {
    out.status = PlanStatus::kStartOutside;
    return out;
  }
  // Leave an impassable start through cells that are not lethal (the robot is already there).
  const auto escape = route_to_passable(costmap, s, options_.escape_distance, kLethalCost);
  if (!escape) {
    out.status = PlanStatus::kStartBlocked;
    return out;
  }
  // A goal without the clearance to stop at moves to the nearest cell with it, or else to the
  // nearest passable cell (any path to it).
  auto reach = route_to_passable(costmap, t, options_.goal_tolerance, 255,
                                 std::min(goal_max_cost, kMaxFreeCost));
  if (!reach) reach = route_to_passable(costmap, t, options_.goal_tolerance, 255);
  if (!reach) {
    out.status = PlanStatus::kGoalBlocked;
    return out;
  }
  const auto core = astar(costmap, escape->back(), reach->back(), options_.cost_weight);
  if (!core) {
    out.status = PlanStatus::kNoPath;
    return out;
  }
  out.status = PlanStatus::kOk;
  out.cells.assign(escape->begin(), escape->end() - 1);
  out.cells.insert(out.cells.end(), core->cells.begin(), core->cells.end());
  out.cost = core->cost;
  out.points.push_back(start);
  for (std::size_t k = 1; k < out.cells.size(); ++k) out.points.push_back(g.center(out.cells[k]));
  if (out.cells.size() == 1) out.points.push_back(g.center(out.cells.front()));
  for (std::size_t k = 1; k < out.points.size(); ++k) {
    out.length += (out.points[k] - out.points[k - 1]).norm();
  }
  return out;
}

bool path_blocked(const Costmap& costmap, const Path& path, std::size_t from) {
  // The escape part of a path may cross impassable cells; only cells the planner chose to enter
  // through passable space matter, so a cell counts as blocked when it became lethal, or when
  // it is now impassable and lies after the first passable cell.
  bool in_core = false;
  for (std::size_t k = 0; k < path.cells.size(); ++k) {
    const grid::CellIndex c = path.cells[k];
    const bool passable = costmap.passable(c);
    in_core = in_core || passable;
    if (k < from) continue;
    if (!costmap.geometry.contains(c) || costmap.at(c) == kLethalCost) return true;
    if (in_core && !passable) return true;
  }
  return false;
}

}  // namespace vantage::planner
