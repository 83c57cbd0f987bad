#include <cmath>
#include <limits>
#include <numbers>
#include <queue>
#include <random>

#include <gtest/gtest.h>

#include <vantage/base/options.hpp>
#include <vantage/grid/line_iterator.hpp>
#include <vantage/planner/navigator.hpp>

namespace vantage::planner {
namespace {

using grid::CellIndex;
using grid::OccupancyGrid;

OccupancyGrid blank_map(int width, int height, std::int8_t fill, double resolution = 0.05) {
  grid::GridGeometry g;
  g.resolution = resolution;
  g.width = width;
  g.height = height;
  return OccupancyGrid(g, fill);
}

void fill_rect(OccupancyGrid& map, int x0, int y0, int x1, int y1, std::int8_t value) {
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) map.at({x, y}) = value;
  }
}

Costmap costmap_of(const OccupancyGrid& map, CostmapOptions options = {}) {
  auto builder = CostmapBuilder::create(options);
  EXPECT_TRUE(builder.has_value());
  return builder->build(map);
}

TEST(CostmapTest, LethalInscribedAndDecayingCosts) {
  auto map = blank_map(60, 20, grid::kFree);
  fill_rect(map, 30, 0, 30, 19, grid::kOccupied);  // a wall at x = 30
  const Costmap c = costmap_of(map);
  EXPECT_EQ(c.at({30, 10}), kLethalCost);
  EXPECT_EQ(c.at({27, 10}), kInscribedCost);  // 0.15 m from the wall
  EXPECT_EQ(c.at({26, 10}), kInscribedCost);  // 0.20 m: touching
  EXPECT_LT(c.at({25, 10}), kInscribedCost);  // 0.25 m
  EXPECT_GT(c.at({25, 10}), c.at({22, 10}));  // decaying with distance
  EXPECT_EQ(c.at({0, 10}), 0);                // beyond the inflation radius
  EXPECT_NEAR(c.at({25, 10}), std::lround(252 * std::exp(-5.0 * 0.05)), 1);
  EXPECT_FALSE(c.passable({27, 10}));
  EXPECT_TRUE(c.passable({20, 10}));
}

TEST(CostmapTest, UnknownSpaceIsConfigurable) {
  auto map = blank_map(40, 20, grid::kUnknown);
  fill_rect(map, 0, 0, 19, 19, grid::kFree);
  EXPECT_EQ(costmap_of(map).at({30, 10}), kLethalCost);
  CostmapOptions optimistic;
  optimistic.unknown = UnknownSpace::kFree;
  EXPECT_EQ(costmap_of(map, optimistic).at({30, 10}), 0);
}

// Brute force: Dijkstra over the same graph and costs, without a heuristic.
double dijkstra_cost(const Costmap& c, CellIndex s, CellIndex t, double weight) {
  const auto& g = c.geometry;
  std::vector<double> d(g.cell_count(), std::numeric_limits<double>::infinity());
  using E = std::pair<double, std::size_t>;
  std::priority_queue<E, std::vector<E>, std::greater<>> q;
  d[g.linear(s)] = 0.0;
  q.push({0.0, g.linear(s)});
  while (!q.empty()) {
    const auto [du, u] = q.top();
    q.pop();
    if (du > d[u]) continue;
    const CellIndex cu = g.from_linear(u);
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const CellIndex v{cu.x + dx, cu.y + dy};
        if (!c.passable(v)) continue;
        if (dx != 0 && dy != 0 &&
            (!c.passable({cu.x + dx, cu.y}) || !c.passable({cu.x, cu.y + dy}))) {
          continue;
        }
        const double len = (dx != 0 && dy != 0) ? g.resolution * std::numbers::sqrt2 : g.resolution;
        const double nd = du + len * (1.0 + weight * c.at(v) / 252.0);
        if (nd < d[g.linear(v)]) {
          d[g.linear(v)] = nd;
          q.push({nd, g.linear(v)});
        }
      }
    }
  }
  return d[g.linear(t)];
}

TEST(AStarTest, OptimalAgainstBruteForceDijkstraOnRandomGrids) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 40; ++trial) {
    auto map = blank_map(40, 30, grid::kFree, 0.1);
    for (auto& v : map.cells) v = unit(rng) < 0.08 ? grid::kOccupied : grid::kFree;
    CostmapOptions options;
    options.robot_radius = 0.0;
    options.inflation_radius = 0.4;
    options.cost_scaling = 3.0;
    const Costmap c = costmap_of(map, options);
    std::uniform_int_distribution<int> x(0, 39), y(0, 29);
    const CellIndex s{x(rng), y(rng)}, t{x(rng), y(rng)};
    const double weight = trial % 2 == 0 ? 0.0 : 3.0;
    const auto path = astar(c, s, t, weight);
    const double expected = c.passable(s) && c.passable(t)
                                ? dijkstra_cost(c, s, t, weight)
                                : std::numeric_limits<double>::infinity();
    if (!std::isfinite(expected)) {
      EXPECT_FALSE(path.has_value()) << "trial " << trial;
      continue;
    }
    ASSERT_TRUE(path.has_value()) << "trial " << trial;
    EXPECT_NEAR(path->cost, expected, 1e-9) << "trial " << trial;
    EXPECT_EQ(path->cells.front(), s);
    EXPECT_EQ(path->cells.back(), t);
    // The path is connected, passable and its cost adds up.
    double cost = 0.0;
    for (std::size_t k = 1; k < path->cells.size(); ++k) {
      const CellIndex a = path->cells[k - 1], b = path->cells[k];
      ASSERT_LE(std::max(std::abs(a.x - b.x), std::abs(a.y - b.y)), 1);
      ASSERT_TRUE(c.passable(b));
      cost +=
          step_cost((a.x != b.x && a.y != b.y) ? 0.1 * std::numbers::sqrt2 : 0.1, c.at(b), weight);
    }
    EXPECT_NEAR(cost, path->cost, 1e-9);
    ++compared;
  }
  EXPECT_GT(compared, 20);
}

TEST(AStarTest, NoCornerCutting) {
  auto map = blank_map(3, 3, grid::kFree, 0.1);
  map.at({1, 0}) = grid::kOccupied;
  map.at({0, 1}) = grid::kOccupied;
  CostmapOptions options;
  options.robot_radius = 0.0;
  options.inflation_radius = 0.0;
  const Costmap c = costmap_of(map, options);
  EXPECT_FALSE(astar(c, {0, 0}, {1, 1}, 0.0).has_value());
}

TEST(GlobalPlannerTest, MovesAnImpassableGoalAndStartAndReportsFailures) {
  auto map = blank_map(100, 40, grid::kOccupied);
  fill_rect(map, 5, 5, 94, 34, grid::kFree);
  const Costmap c = costmap_of(map);
  auto planner = GlobalPlanner::create({});
  ASSERT_TRUE(planner.has_value());
  // Goal 0.1 m from the wall (inscribed), start 0.15 m from another wall.
  const Path p = planner->plan(c, {0.45, 1.0}, {4.6, 1.0});
  ASSERT_TRUE(p.ok()) << to_string(p.status);
  EXPECT_TRUE(c.passable(p.cells.back()));
  EXPECT_LT((p.points.back() - Eigen::Vector2d(4.6, 1.0)).norm(), 0.5);
  EXPECT_EQ(p.points.front(), Eigen::Vector2d(0.45, 1.0));
  EXPECT_GT(p.length, 3.5);
  EXPECT_EQ(planner->plan(c, {-1.0, 1.0}, {2.0, 1.0}).status, PlanStatus::kStartOutside);
  EXPECT_EQ(planner->plan(c, {2.0, 1.0}, {2.0, -3.0}).status, PlanStatus::kGoalBlocked);
  auto split = map;
  fill_rect(split, 50, 0, 52, 39, grid::kOccupied);
  EXPECT_EQ(planner->plan(costmap_of(split), {1.0, 1.0}, {4.0, 1.0}).status, PlanStatus::kNoPath);
}

TEST(GlobalPlannerTest, GoalMovesToWhereTheRobotCanStopWithTheGivenClearance) {
  auto map = blank_map(100, 40, grid::kOccupied);
  fill_rect(map, 5, 5, 94, 34, grid::kFree);  // free x in [0.25, 4.75) m
  const CostmapOptions options;
  const Costmap c = costmap_of(map, options);
  auto planner = GlobalPlanner::create({});
  ASSERT_TRUE(planner.has_value());
  // 0.22 m from the wall: passable (beyond the 0.2 m radius) but not 0.3 m clear.
  const Eigen::Vector2d goal(4.53, 1.0);
  const Path near = planner->plan(c, {1.0, 1.0}, goal);
  ASSERT_TRUE(near.ok());
  EXPECT_LT((near.points.back() - goal).norm(), 0.06);
  const std::uint8_t clear = options.cost_at(0.3);
  const Path stoppable = planner->plan(c, {1.0, 1.0}, goal, clear);
  ASSERT_TRUE(stoppable.ok());
  EXPECT_LE(c.at(stoppable.cells.back()), clear);
  // Costmap distances run from cell centre to cell centre: half a cell more than to the face.
  EXPECT_LE(stoppable.points.back().x(), 4.75 - 0.3 + 0.025 + 1e-9);
  EXPECT_GT(stoppable.points.back().x(), 4.75 - 0.4);
  // No cell with that clearance within goal_tolerance: the nearest passable one, as before.
  EXPECT_TRUE(planner->plan(c, {1.0, 1.0}, goal, 0).ok());
}

TEST(CostmapTest, CostAtADistanceIsWhatTheBuilderGivesThere) {
  const CostmapOptions o;
  EXPECT_EQ(o.cost_at(0.0), kLethalCost);
  EXPECT_EQ(o.cost_at(o.robot_radius), kInscribedCost);
  EXPECT_EQ(o.cost_at(o.robot_radius + 1e-6), kMaxFreeCost);
  EXPECT_EQ(o.cost_at(o.inflation_radius + 0.01), 0);
  EXPECT_GT(o.cost_at(0.25), o.cost_at(0.35));
  auto map = blank_map(40, 40, grid::kFree);
  map.at({20, 20}) = grid::kOccupied;
  const Costmap c = costmap_of(map, o);
  EXPECT_EQ(c.at({26, 20}), o.cost_at(0.3));  // six cells from the obstacle
}

TEST(GlobalPlannerTest, PathBlockedWhenTheMapChangesAlongIt) {
  auto map = blank_map(100, 40, grid::kOccupied);
  fill_rect(map, 5, 5, 94, 34, grid::kFree);
  auto planner = GlobalPlanner::create({});
  const Path p = planner->plan(costmap_of(map), {1.0, 1.0}, {4.0, 1.0});
  ASSERT_TRUE(p.ok());
  EXPECT_FALSE(path_blocked(costmap_of(map), p));
  auto changed = map;
  fill_rect(changed, 50, 15, 51, 25, grid::kOccupied);  // across the straight line
  EXPECT_TRUE(path_blocked(costmap_of(changed), p));
  auto elsewhere = map;
  fill_rect(elsewhere, 50, 31, 51, 34, grid::kOccupied);
  EXPECT_FALSE(path_blocked(costmap_of(elsewhere), p));
}

// A laser at the robot centre seeing the true map, 360 beams.
PlanarScan simulate_scan(const OccupancyGrid& world, const Pose2& pose, Time stamp) {
  PlanarScan scan;
  scan.stamp = stamp;
  scan.angle_min = -std::numbers::pi;
  scan.angle_increment = 2.0 * std::numbers::pi / 360.0;
  scan.range_min = 0.05;
  scan.range_max = 8.0;
  for (int i = 0; i < 360; ++i) {
    const double a = pose.yaw + scan.angle(static_cast<std::size_t>(i));
    const auto hit =
        grid::cast_ray(world.geometry, pose.translation(), {std::cos(a), std::sin(a)},
                       scan.range_max, [&](CellIndex c) { return world.value_or(c, 100) >= 65; });
    scan.ranges.push_back(hit ? static_cast<float>(*hit) : std::numeric_limits<float>::infinity());
  }
  return scan;
}

struct Sim {
  Pose2 pose;
  double v = 0.0, w = 0.0;
  void step(const Twist& cmd, double dt) {
    v = cmd.linear;
    w = cmd.angular;
    pose.x += v * std::cos(pose.yaw) * dt;
    pose.y += v * std::sin(pose.yaw) * dt;
    pose.yaw = normalize_angle(pose.yaw + w * dt);
  }
};

double clearance_to_walls(const OccupancyGrid& world, const Eigen::Vector2d& p) {
  double best = 1e9;
  for (int y = 0; y < world.geometry.height; ++y) {
    for (int x = 0; x < world.geometry.width; ++x) {
      if (world.at({x, y}) >= 65) {
        best = std::min(best, (world.geometry.center({x, y}) - p).norm() - 0.5 * 0.05);
      }
    }
  }
  return best;
}

TEST(PathFollowerTest, ReachesTheGoalWithinTheLimits) {
  auto world = blank_map(120, 80, grid::kOccupied);
  fill_rect(world, 2, 2, 117, 77, grid::kFree);
  auto follower = PathFollower::create({});
  ASSERT_TRUE(follower.has_value());
  const FollowerOptions& o = follower->options();
  Sim sim{{1.0, 1.0, std::numbers::pi}};  // facing away from the path
  const std::vector<Eigen::Vector2d> path = {{1.0, 1.0}, {2.0, 1.5}, {3.0, 2.0}, {5.0, 3.0}};
  const double dt = 0.05;
  Time now = Time::from_seconds(10.0);
  follower->set_path(path, now);
  Twist last{};
  FollowerOutput out;
  int steps = 0;
  for (; steps < 1000; ++steps) {
    const PlanarScan scan = simulate_scan(world, sim.pose, now);
    out = follower->update(now, sim.pose, &scan, Pose2{});
    EXPECT_LE(std::abs(out.cmd.linear), o.max_linear + 1e-9);
    EXPECT_LE(std::abs(out.cmd.angular), o.max_angular + 1e-9);
    EXPECT_LE(std::abs(out.cmd.linear - last.linear), o.max_linear_accel * dt + 1e-9);
    EXPECT_LE(std::abs(out.cmd.angular - last.angular), o.max_angular_accel * dt + 1e-9);
    last = out.cmd;
    if (out.state == FollowerState::kSucceeded && std::abs(out.cmd.linear) < 1e-9) break;
    sim.step(out.cmd, dt);
    now += from_seconds(dt);
  }
  EXPECT_EQ(out.state, FollowerState::kSucceeded);
  EXPECT_LT((sim.pose.translation() - path.back()).norm(), o.goal_tolerance + 0.05);
  EXPECT_LT(steps, 600);
}

TEST(PathFollowerTest, StopsForAnObstacleAheadAndFailsAfterRecoveries) {
  // A corridor with a box across it that the path ignores.
  auto world = blank_map(160, 40, grid::kOccupied);
  fill_rect(world, 2, 2, 157, 37, grid::kFree);
  fill_rect(world, 80, 2, 83, 37, grid::kOccupied);
  FollowerOptions options;
  options.max_recoveries = 1;
  options.recovery_rotation = 1.0;
  auto follower = PathFollower::create(options);
  Sim sim{{1.0, 1.0, 0.0}};
  follower->set_path({{1.0, 1.0}, {7.0, 1.0}}, Time::from_seconds(0.0));
  Time now = Time::from_seconds(0.0);
  const double dt = 0.05;
  double closest = 1e9;
  bool was_blocked = false, recovered = false;
  FollowerOutput out;
  for (int steps = 0; steps < 4000; ++steps) {
    const PlanarScan scan = simulate_scan(world, sim.pose, now);
    out = follower->update(now, sim.pose, &scan, Pose2{});
    was_blocked = was_blocked || out.state == FollowerState::kBlocked;
    recovered = recovered || out.replan;
    if (out.replan) follower->set_path({sim.pose.translation(), {7.0, 1.0}}, now, true);
    if (out.state == FollowerState::kFailed) break;
    sim.step(out.cmd, dt);
    now += from_seconds(dt);
    closest = std::min(closest, clearance_to_walls(world, sim.pose.translation()) - 0.2);
  }
  EXPECT_TRUE(was_blocked);
  EXPECT_TRUE(recovered);
  EXPECT_EQ(out.state, FollowerState::kFailed);
  EXPECT_GT(closest, 0.0) << "the robot touched a wall";
  EXPECT_LT(sim.pose.x, 4.0 - 0.2);
}

TEST(PathFollowerTest, NoScanNoForwardMotion) {
  auto follower = PathFollower::create({});
  follower->set_path({{0.0, 0.0}, {3.0, 0.0}}, Time::from_seconds(0.0));
  Time now = Time::from_seconds(0.0);
  for (int i = 0; i < 40; ++i) {
    const FollowerOutput out = follower->update(now, {0.0, 0.0, 0.0}, nullptr, Pose2{});
    EXPECT_LE(out.cmd.linear, 0.0);
    now += from_seconds(0.05);
  }
  EXPECT_EQ(follower->state(), FollowerState::kBlocked);
}

TEST(FollowerOptionsTest, RejectsNonPositiveLimits) {
  FollowerOptions o;
  o.max_linear = 0.0;
  EXPECT_FALSE(PathFollower::create(o).has_value());
}

TEST(NavigatorOptionsTest, SchemaNamesThePartsAsTheNavigatorComponentDoes) {
  const auto& s = NavigatorOptions::schema();
  for (const char* name :
       {"costmap.free_threshold", "costmap.robot_radius", "costmap.inflation_radius",
        "global_planner.cost_weight", "controller.max_linear", "controller.robot_radius",
        "controller.max_recoveries", "max_replans"}) {
    EXPECT_NE(s.find(name), nullptr) << name;
  }
  EXPECT_EQ(s.find("controller.max_linear")->unit, "m/s");
  EXPECT_FALSE(s.check_fields(NavigatorOptions{}));
  EXPECT_TRUE(NavigatorOptions{}.validate());
}

TEST(NavigatorOptionsTest, RangesAreCheckedOnceAndCrossChecksStay) {
  NavigatorOptions o;
  o.follower.max_linear = 50.0;
  auto r = o.validate();
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, PlannerError::kInvalidOptions);
  EXPECT_NE(r.error().message.find("controller.max_linear"), std::string::npos)
      << r.error().message;

  o = {};
  o.costmap.free_threshold = 70;
  o.costmap.occupied_threshold = 50;
  EXPECT_FALSE(NavigatorOptions::schema().check_fields(o));  // each is in [0, 100]
  r = o.validate();
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("free_threshold"), std::string::npos) << r.error().message;

  CostmapOptions c;
  c.robot_radius = 0.5;
  c.inflation_radius = 0.3;
  EXPECT_FALSE(CostmapBuilder::create(c).has_value());
  GlobalPlannerOptions g;
  g.goal_tolerance = -1.0;
  EXPECT_FALSE(GlobalPlanner::create(g).has_value());
}

// Drives the simulated robot with the navigator on scans of `world_at(step)` until the
// navigator stops being active or `max_steps` steps of 50 ms have passed; `each(step, out)` sees
// every output (and may change the navigator's map).
template <typename WorldAt, typename Each>
NavigatorOutput drive(Navigator& nav, Sim& sim, Time& now, int max_steps, WorldAt&& world_at,
                      Each&& each) {
  constexpr double kDt = 0.05;
  NavigatorOutput out;
  for (int step = 0; step < max_steps; ++step) {
    const PlanarScan scan = simulate_scan(world_at(step), sim.pose, now);
    out = nav.step(now, sim.pose, &scan, Pose2{});
    each(step, out);
    if (out.state != NavigationState::kActive) break;
    sim.step(out.cmd, kDt);
    now += from_seconds(kDt);
  }
  return out;
}

NavigatorOutput drive(Navigator& nav, Sim& sim, Time& now, int max_steps,
                      const OccupancyGrid& world) {
  return drive(
      nav, sim, now, max_steps, [&](int) -> const OccupancyGrid& { return world; },
      [](int, const NavigatorOutput&) {});
}

// A navigator on `world` with the robot of `sim` at `now`, driving to `goal`.
Navigator navigator_to(const OccupancyGrid& world, const Sim& sim, Time now,
                       const Eigen::Vector2d& goal) {
  auto nav = Navigator::create({});
  EXPECT_TRUE(nav.has_value());
  nav->update_map(world, now);
  EXPECT_EQ(nav->set_goal(goal, sim.pose, now), NavigationState::kActive);
  return std::move(*nav);
}

TEST(NavigatorTest, DrivesToAGoalAndReplansWhenTheMapBlocksThePath) {
  auto world = blank_map(120, 80, grid::kOccupied);
  fill_rect(world, 2, 2, 117, 77, grid::kFree);
  Time now = Time::from_seconds(0.0);
  Sim sim{{1.0, 1.0, 0.0}};
  Navigator nav = navigator_to(world, sim, now, {5.0, 1.0});
  const Path first = nav.path();
  // A wall appears across the straight path, with a way round it (y > 2.5 m).
  auto changed = world;
  fill_rect(changed, 60, 2, 62, 50, grid::kOccupied);
  bool replanned = false;
  const NavigatorOutput out = drive(
      nav, sim, now, 3000,
      [&](int step) -> const OccupancyGrid& {
        if (step == 20) nav.update_map(changed, now);
        return step >= 20 ? changed : world;
      },
      [&](int step, const NavigatorOutput& o) {
        replanned = replanned || (step >= 20 && o.path_changed);
      });
  EXPECT_TRUE(replanned);
  EXPECT_EQ(out.state, NavigationState::kSucceeded) << nav.failure();
  EXPECT_LT((sim.pose.translation() - Eigen::Vector2d(5.0, 1.0)).norm(), 0.2);
  EXPECT_GT(nav.path().length, first.length);
}

TEST(NavigatorTest, ReachesAGoalSetCloseToAWallWithTheFollowersMarginAhead) {
  // A corridor ending in a wall at x = 5 m, the goal 0.22 m from it: the robot stops where the
  // follower keeps its safety margin to the wall, within the goal tolerance of the goal.
  auto world = blank_map(120, 40, grid::kOccupied);
  fill_rect(world, 2, 2, 99, 37, grid::kFree);
  Time now = Time::from_seconds(0.0);
  Sim sim{{1.0, 1.0, 0.0}};
  Navigator nav = navigator_to(world, sim, now, {4.78, 1.0});
  const NavigatorOutput out = drive(nav, sim, now, 3000, world);
  EXPECT_EQ(out.state, NavigationState::kSucceeded) << nav.failure();
  EXPECT_LT(sim.pose.x, 5.0 - 0.29);
  EXPECT_GT(sim.pose.x, 4.4);
}

TEST(NavigatorTest, GoesRoundAGapTooNarrowForTheFollowerToDriveThrough) {
  // A wall across the room at x = 3 m with a 0.45 m gap at y = 1 m (the 0.4 m robot fits, but
  // not with the follower's 0.05 m beside it on either side) and an open end beyond y = 3.2 m.
  auto world = blank_map(120, 80, grid::kOccupied);
  fill_rect(world, 2, 2, 117, 77, grid::kFree);
  fill_rect(world, 60, 2, 61, 14, grid::kOccupied);
  fill_rect(world, 60, 24, 61, 63, grid::kOccupied);
  Time now = Time::from_seconds(0.0);
  Sim sim{{1.0, 1.0, 0.0}};
  Navigator nav = navigator_to(world, sim, now, {5.0, 1.0});
  EXPECT_GT(nav.path().length, 5.0);  // round the wall's end, not through the gap
  const NavigatorOutput out = drive(nav, sim, now, 6000, world);
  EXPECT_EQ(out.state, NavigationState::kSucceeded) << nav.failure();
}

TEST(NavigatorTest, FailsWithoutAPath) {
  auto world = blank_map(100, 40, grid::kOccupied);
  fill_rect(world, 2, 2, 40, 37, grid::kFree);
  fill_rect(world, 60, 2, 97, 37, grid::kFree);
  auto nav = Navigator::create({});
  nav->update_map(world, Time{});
  EXPECT_EQ(nav->set_goal({4.0, 1.0}, {1.0, 1.0, 0.0}, Time{}), NavigationState::kFailed);
  EXPECT_NE(nav->failure().find("no_path"), std::string::npos) << nav->failure();
}

}  // namespace
}  // namespace vantage::planner
