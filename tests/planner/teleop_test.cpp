#include <cmath>
#include <filesystem>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vantage/planner/planners.hpp>
#include <vantage/planner/teleop.hpp>

#include "test_worlds.hpp"

namespace vantage::planner {
namespace {

using ::testing::HasSubstr;
using testing::two_rooms;

std::unique_ptr<TeleopGoalSelector> teleop(const grid::OccupancyGrid& map, double spacing = 2.0) {
  TeleopOptions o;
  o.spacing = spacing;
  auto s = TeleopGoalSelector::create(o, map);
  EXPECT_TRUE(s.has_value()) << s.error().message;
  return std::move(*s);
}

/// The two rooms as mapped while only the west room has been seen: unknown from cell column
/// `first_unseen` on (95: the door's west side, 100: its middle).
grid::OccupancyGrid west_room_seen(const grid::OccupancyGrid& world, int first_unseen) {
  grid::OccupancyGrid seen = world;
  for (int y = 0; y < seen.geometry.height; ++y) {
    for (int x = first_unseen; x < seen.geometry.width; ++x) seen.at({x, y}) = grid::kUnknown;
  }
  return seen;
}

TEST(TeleopTest, RouteCoversTheSkeletonOfTheBuildingsMap) {
  const grid::OccupancyGrid map = two_rooms();
  auto builder = SkeletonBuilder::create({});
  ASSERT_TRUE(builder.has_value());
  const Skeleton skeleton = builder->build(map, {2.0, 3.0});
  ASSERT_FALSE(skeleton.cells.empty());
  const std::vector<Eigen::Vector2d> route = route_waypoints(skeleton, 2.0);
  ASSERT_GE(route.size(), 3u);
  for (std::size_t a = 0; a < route.size(); ++a) {
    for (std::size_t b = a + 1; b < route.size(); ++b) {
      EXPECT_GE((route[a] - route[b]).norm(), 2.0 - 1e-9);
    }
  }
  bool both_rooms[2] = {false, false};
  for (const auto& w : route) both_rooms[w.x() < 5.0 ? 0 : 1] = true;
  EXPECT_TRUE(both_rooms[0] && both_rooms[1]);
  for (const grid::CellIndex& c : skeleton.cells) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& w : route) nearest = std::min(nearest, (w - map.geometry.center(c)).norm());
    EXPECT_LT(nearest, 2.0) << "skeleton cell (" << c.x << ", " << c.y << ")";
  }
}

// Driven as the exploration loop drives it: go to the goal, capture there, decide again.
TEST(TeleopTest, VisitsTheNearestUnvisitedWaypointUntilTheRouteIsComplete) {
  const grid::OccupancyGrid map = two_rooms();
  auto selector = teleop(map);
  PlanningRequest r;
  r.map = &map;  // what the robot has seen does not matter to the route
  r.robot = {2.0, 3.0, 0.0};
  std::vector<Eigen::Vector2d> captures = {{2.0, 3.0}};
  for (int step = 0; step < 100; ++step) {
    r.captures = captures;
    auto d = selector->select(r);
    ASSERT_TRUE(d.has_value()) << d.error().message;
    if (d->outcome != SelectionOutcome::kGoal) {
      EXPECT_EQ(d->outcome, SelectionOutcome::kInformationExhausted);
      EXPECT_THAT(d->reason, HasSubstr("route complete"));
      break;
    }
    for (const Candidate& c : d->candidates) {
      if (c.status == CandidateStatus::kEligible) {
        EXPECT_LE(d->goal->travel, c.travel);
      }
    }
    r.robot = {d->goal->position.x(), d->goal->position.y(), d->goal->yaw};
    captures.push_back(d->goal->position);
  }
  // Every waypoint was captured at (the start's within the revisit radius of the first).
  const auto& route = selector->waypoints();
  ASSERT_FALSE(route.empty());
  EXPECT_GE(captures.size(), route.size());
  EXPECT_LE(captures.size(), route.size() + 1);
  for (const auto& w : route) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& c : captures) nearest = std::min(nearest, (w - c).norm());
    EXPECT_LT(nearest, 0.5);
  }
}

// A request on `seen` from `robot` after panoramas at `captures` (which must outlive it).
PlanningRequest request_on(const grid::OccupancyGrid& seen, const Pose2& robot,
                           std::span<const Eigen::Vector2d> captures) {
  PlanningRequest r;
  r.map = &seen;
  r.robot = robot;
  r.captures = captures;
  return r;
}

// A driver goes where they can see first: with only the west room mapped, the waypoints in it
// come before the way to those beyond the door, whatever their distances.
TEST(TeleopTest, WaypointsInTheMappedFreeSpaceComeFirst) {
  const grid::OccupancyGrid world = two_rooms();
  const grid::OccupancyGrid seen = west_room_seen(world, 95);
  auto selector = teleop(world);
  const std::vector<Eigen::Vector2d> captures = {{3.8, 3.0}};
  PlanningRequest r = request_on(seen, {3.8, 3.0, 0.0}, captures);
  for (int step = 0; step < 3; ++step) {
    auto d = selector->select(r);
    ASSERT_TRUE(d.has_value() && d->goal.has_value());
    // Candidates stand for waypoints (group: the waypoint's index).
    const auto waypoint_x = [&](const Candidate& c) {
      return selector->waypoints()[static_cast<std::size_t>(c.group)].x();
    };
    bool east_waypoint_left = false, west_waypoint_left = false;
    for (const auto& c : d->candidates) {
      if (c.status != CandidateStatus::kEligible) continue;
      east_waypoint_left |= waypoint_x(c) > 5.0;
      west_waypoint_left |= waypoint_x(c) < 5.0;
    }
    ASSERT_TRUE(east_waypoint_left);
    if (!west_waypoint_left) break;
    EXPECT_LT(waypoint_x(*d->goal), 5.0) << "step " << step;
    r.robot = {d->goal->position.x(), d->goal->position.y(), 0.0};
  }
}

// A waypoint beyond the mapped free space is approached by the edge of that space on the way:
// with only the west room mapped and its waypoints visited, the goal is at the door.
TEST(TeleopTest, AWaypointBeyondTheMappedSpaceIsApproachedByItsEdge) {
  const grid::OccupancyGrid world = two_rooms();
  const grid::OccupancyGrid seen = west_room_seen(world, 100);
  auto selector = teleop(world);
  std::vector<Eigen::Vector2d> captures = {{2.0, 3.0}};
  PlanningRequest r = request_on(seen, {2.0, 3.0, 0.0}, captures);
  ASSERT_TRUE(selector->select(r).has_value());
  for (const auto& w : selector->waypoints()) {
    if (w.x() < 5.0) captures.push_back(w);
  }
  r.captures = captures;
  auto d = selector->select(r);
  ASSERT_TRUE(d.has_value() && d->goal.has_value()) << (d ? d->reason : d.error().message);
  EXPECT_GT(d->goal->position.x(), 4.5);
  EXPECT_LT(d->goal->position.x(), 5.0 + 1e-9) << "not beyond what was mapped";
  EXPECT_NEAR(d->goal->position.y(), 3.0, 0.6) << "at the door";
}

TEST(TeleopTest, TheBuildingsMapIsRequiredAndReadStrictly) {
  auto none = TeleopGoalSelector::create(TeleopOptions{});
  ASSERT_FALSE(none.has_value());
  EXPECT_EQ(none.error().code, PlannerError::kInvalidOptions);
  EXPECT_THAT(none.error().message, HasSubstr("teleop.world_map"));
  TeleopOptions missing;
  missing.world_map = "/nonexistent/map.yaml";
  auto bad = TeleopGoalSelector::create(missing);
  ASSERT_FALSE(bad.has_value());
  EXPECT_THAT(bad.error().message, HasSubstr("/nonexistent/map.yaml"));
  // As a plugin it declares the map and the spacing, and takes the clearance from the manager.
  const GoalSelectorFactory factory = builtin_goal_selectors();
  auto plugin = factory.find("teleop");
  ASSERT_TRUE(plugin.has_value());
  const options::OptionSet o = (*plugin)->default_options();
  EXPECT_NE(o.find("world_map"), nullptr);
  EXPECT_NE(o.find("spacing"), nullptr);
  EXPECT_EQ(o.find("clearance"), nullptr);
}

}  // namespace
}  // namespace vantage::planner
