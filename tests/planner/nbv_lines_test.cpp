#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include <vantage/planner/planners.hpp>

#include "test_worlds.hpp"

namespace vantage::planner {
namespace {

using testing::blank_map;
using testing::fill_rect;

TEST(NbvScoreTest, IsGainTimesDistanceAndTurnDiscounts) {
  EXPECT_DOUBLE_EQ(nbv_score(2.0, 0.0, 0.0, 0.3, 0.2), 2.0);
  EXPECT_NEAR(nbv_score(2.0, 3.0, 0.5, 0.3, 0.2), 2.0 * std::exp(-0.9) * std::exp(-0.1), 1e-12);
  EXPECT_DOUBLE_EQ(nbv_score(2.0, 3.0, -0.5, 0.3, 0.2), nbv_score(2.0, 3.0, 0.5, 0.3, 0.2));
  EXPECT_DOUBLE_EQ(nbv_score(0.0, 1.0, 1.0, 0.3, 0.2), 0.0);
}

TEST(AssumedLinesTest, NeighbouringEndsOfDifferentLinesAreJoined) {
  // Two collinear walls with a 1 m gap, seen from in front of the gap.
  const std::vector<LineSegment> lines = {{{0.0, 0.0}, {1.0, 0.0}}, {{2.0, 0.0}, {3.0, 0.0}}};
  const auto assumed = assumed_lines(lines, {1.5, 1.0}, 0.2);
  // In angle order about the viewpoint: (0,0) (1,0) | (2,0) (3,0), and round the back from
  // (3,0) to (0,0).
  ASSERT_EQ(assumed.size(), 2u);
  EXPECT_NEAR(assumed[0].length(), 1.0, 1e-12);
  EXPECT_EQ(assumed[0].a, Eigen::Vector2d(1.0, 0.0));
  EXPECT_EQ(assumed[0].b, Eigen::Vector2d(2.0, 0.0));
  EXPECT_NEAR(assumed[1].length(), 3.0, 1e-12);
  EXPECT_TRUE(assumed_lines(lines, {1.5, 1.0}, 5.0).empty());  // no gap is that wide
  EXPECT_TRUE(assumed_lines({}, {0.0, 0.0}, 0.2).empty());
}

TEST(ExtractLinesTest, FindsTheWallsOfARoom) {
  auto map = blank_map(100, 80, grid::kOccupied);
  fill_rect(map, 10, 10, 89, 69, grid::kFree);
  const auto lines = extract_lines(map, AssumedLinesOptions{});
  ASSERT_FALSE(lines.empty());
  double longest = 0.0;
  for (const auto& l : lines) {
    longest = std::max(longest, l.length());
    // Every line runs along a wall surface (x = 0.475 / 4.525 or y = 0.475 / 3.525).
    const bool vertical = std::abs(l.a.x() - l.b.x()) < 0.06;
    const bool horizontal = std::abs(l.a.y() - l.b.y()) < 0.06;
    EXPECT_TRUE(vertical || horizontal);
  }
  EXPECT_GT(longest, 3.5);
}

// A room whose east wall has a 1 m doorway onto unknown space.
grid::OccupancyGrid room_with_doorway() {
  auto map = blank_map(140, 100, grid::kOccupied);
  fill_rect(map, 10, 10, 89, 89, grid::kFree);
  fill_rect(map, 90, 40, 94, 59, grid::kFree);     // the doorway through the wall
  fill_rect(map, 95, 0, 139, 99, grid::kUnknown);  // beyond: unseen
  return map;
}

TEST(AssumedLinesGainTest, CountsTheVisibleOpenGap) {
  const auto map = room_with_doorway();
  auto gain = AssumedLinesGain::create({});
  ASSERT_TRUE(gain.has_value());
  PlanningRequest r;
  r.map = &map;
  r.robot = {2.5, 2.5, 0.0};
  ASSERT_TRUE((*gain)->prepare(r).has_value());
  ASSERT_FALSE((*gain)->assumed().empty());
  // From the room's centre, through the doorway: about the 1 m of the gap.
  const double centre = (*gain)->gain({2.5, 2.5}, 0.0);
  EXPECT_GT(centre, 0.6);
  EXPECT_LT(centre, 1.3);
  // From the corner behind the wall beside the doorway the gap is hidden.
  EXPECT_LT((*gain)->gain({4.3, 0.7}, 0.0), 0.1 * centre);
  // A narrow field of view facing away sees nothing.
  AssumedLinesOptions narrow;
  narrow.fov = std::numbers::pi / 2.0;
  auto facing = AssumedLinesGain::create(narrow);
  ASSERT_TRUE((*facing)->prepare(r).has_value());
  EXPECT_NEAR((*facing)->gain({2.5, 2.5}, 0.0), centre, 1e-9);
  EXPECT_DOUBLE_EQ((*facing)->gain({2.5, 2.5}, std::numbers::pi), 0.0);
}

TEST(AssumedLinesGainTest, AGapOntoMappedSpaceShowsNothing) {
  auto map = room_with_doorway();
  fill_rect(map, 95, 10, 134, 89, grid::kFree);  // the next room is mapped
  fill_rect(map, 135, 0, 139, 99, grid::kOccupied);
  auto gain = AssumedLinesGain::create({});
  PlanningRequest r;
  r.map = &map;
  r.robot = {2.5, 2.5, 0.0};
  ASSERT_TRUE((*gain)->prepare(r).has_value());
  EXPECT_LT((*gain)->gain({2.5, 2.5}, 0.0), 0.1);
}

TEST(NbvLinesSelectorTest, ScoresEveryCandidateWithTheFormula) {
  const auto map = room_with_doorway();
  NbvLinesOptions options;
  options.sampling.samples = 60;
  auto selector = make_nbv_lines(options);
  ASSERT_TRUE(selector.has_value());
  PlanningRequest r;
  r.map = &map;
  r.robot = {1.0, 1.0, 0.3};
  auto d = (*selector)->select(r);
  ASSERT_TRUE(d.has_value());
  ASSERT_EQ(d->outcome, SelectionOutcome::kGoal) << d->reason;
  EXPECT_EQ(d->candidates.size(), 60u);
  for (const Candidate& c : d->candidates) {
    const double expected =
        nbv_score(c.gain, (c.position - r.robot.translation()).norm(),
                  angle_diff(c.yaw, r.robot.yaw), options.sampling.c1, options.sampling.c2);
    EXPECT_NEAR(c.score, expected, 1e-12);
  }
  EXPECT_GT(d->goal->gain, options.sampling.min_gain);
  // Same seed, same map: same decision.
  auto again = (*selector)->select(r);
  EXPECT_EQ(again->goal->position, d->goal->position);
}

TEST(NbvLinesSelectorTest, StopsWhenNoGapIsOpen) {
  auto map = blank_map(100, 100, grid::kOccupied);
  fill_rect(map, 10, 10, 89, 89, grid::kFree);
  auto selector = make_nbv_lines({});
  PlanningRequest r;
  r.map = &map;
  r.robot = {2.5, 2.5, 0.0};
  auto d = (*selector)->select(r);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->outcome, SelectionOutcome::kInformationExhausted) << d->reason;
}

}  // namespace
}  // namespace vantage::planner
