#include <set>
#include <string>

#include <gtest/gtest.h>

#include <vantage/grid/map_io.hpp>
#include <vantage/planner/frontier.hpp>

#include "test_worlds.hpp"

namespace vantage::planner {
namespace {

using grid::CellIndex;
using testing::blank_map;
using testing::fill_rect;

bool free_cell(const grid::OccupancyGrid& m, CellIndex c, const FrontierOptions& o) {
  const int v = m.value_or(c, grid::kUnknown);
  return v >= 0 && v <= o.free_threshold;
}
bool unknown_cell(const grid::OccupancyGrid& m, CellIndex c, const FrontierOptions& o) {
  const int v = m.value_or(c, grid::kUnknown);
  return !(v >= 0 && v <= o.free_threshold) && v < o.occupied_threshold;
}

// Brute force: every free cell with an unknown 4-neighbour that touches (8-adjacent) the
// traversable space reachable from the start, found by scanning the whole map.
std::set<std::pair<int, int>> brute_force_frontier_cells(const grid::OccupancyGrid& m,
                                                         CellIndex start,
                                                         const FrontierOptions& o) {
  const auto& g = m.geometry;
  const int r = static_cast<int>(std::lround(o.obstacle_inflation / g.resolution));
  const auto traversable = [&](CellIndex c) {
    if (!free_cell(m, c, o)) return false;
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) {
        if (dx * dx + dy * dy > r * r) continue;
        if (m.value_or({c.x + dx, c.y + dy}, grid::kUnknown) >= o.occupied_threshold) return false;
      }
    }
    return true;
  };
  std::vector<std::uint8_t> reached(g.cell_count(), 0);
  std::vector<CellIndex> queue{start};
  reached[g.linear(start)] = 1;
  for (std::size_t h = 0; h < queue.size(); ++h) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const CellIndex q{queue[h].x + dx, queue[h].y + dy};
        if (!g.contains(q) || reached[g.linear(q)] || !traversable(q)) continue;
        reached[g.linear(q)] = 1;
        queue.push_back(q);
      }
    }
  }
  std::set<std::pair<int, int>> out;
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const CellIndex c{x, y};
      if (!free_cell(m, c, o)) continue;
      if (!unknown_cell(m, {x + 1, y}, o) && !unknown_cell(m, {x - 1, y}, o) &&
          !unknown_cell(m, {x, y + 1}, o) && !unknown_cell(m, {x, y - 1}, o)) {
        continue;
      }
      bool touches = false;
      for (int dy = -1; dy <= 1 && !touches; ++dy) {
        for (int dx = -1; dx <= 1 && !touches; ++dx) {
          const CellIndex q{x + dx, y + dy};
          touches = g.contains(q) && reached[g.linear(q)] && (dx != 0 || dy != 0);
        }
      }
      if (touches) out.insert({x, y});
    }
  }
  return out;
}

TEST(FrontierTest, DoorIntoAnUnknownRoom) {
  auto map = blank_map(200, 120, grid::kOccupied);
  fill_rect(map, 5, 5, 94, 114, grid::kFree);
  fill_rect(map, 95, 50, 104, 69, grid::kFree);      // door passage, known
  fill_rect(map, 105, 5, 194, 114, grid::kUnknown);  // east room, unseen
  FrontierOptions options;
  const auto frontiers = detect_frontiers(map, {1.5, 3.0}, options);
  ASSERT_EQ(frontiers.size(), 1u);
  const Frontier& f = frontiers[0];
  EXPECT_NEAR(f.length, 1.0, 0.11);  // the 20 cells across the door's far end
  EXPECT_NEAR(f.centroid.x(), 5.225, 0.03);
  EXPECT_NEAR(f.centroid.y(), 3.0, 0.05);
  for (const CellIndex& c : f.cells) EXPECT_EQ(c.x, 104);
  // The goal is traversable space near the centroid.
  EXPECT_LT((map.geometry.center(f.goal) - f.centroid).norm(), 0.5);
  EXPECT_EQ(map.at(f.goal), grid::kFree);
}

TEST(FrontierTest, ShortFrontiersAreDropped) {
  auto map = blank_map(120, 120, grid::kOccupied);
  fill_rect(map, 5, 5, 114, 114, grid::kFree);
  fill_rect(map, 60, 0, 79, 4, grid::kUnknown);  // a 1 m gap in the wall onto unknown space
  FrontierOptions options;
  options.min_frontier_length = 1.2;
  EXPECT_TRUE(detect_frontiers(map, {3.0, 3.0}, options).empty());
  options.min_frontier_length = 0.75;
  const auto found = detect_frontiers(map, {3.0, 3.0}, options);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_NEAR(found[0].length, 1.0, 1e-9);
}

TEST(FrontierTest, MatchesBruteForceOnThePartialMaps) {
  for (const std::string name : {"bucket", "classroom_incomplete", "cubicles"}) {
    auto file = grid::load_map(std::string(VANTAGE_SOURCE_DIR) + "/tests/data/maps/partial/" +
                               name + ".yaml");
    ASSERT_TRUE(file.has_value()) << file.error().message;
    const grid::OccupancyGrid& m = file->grid;
    FrontierOptions o;
    o.obstacle_inflation = std::max(2.0 * m.geometry.resolution, 0.1);
    o.min_frontier_length = 0.0;
    // Start at the free cell with the most free space around it.
    CellIndex start{};
    int best = -1;
    const int r = static_cast<int>(std::lround(o.obstacle_inflation / m.geometry.resolution)) + 1;
    for (int y = 0; y < m.geometry.height; y += 2) {
      for (int x = 0; x < m.geometry.width; x += 2) {
        int n = 0;
        for (int dy = -3 * r; dy <= 3 * r; dy += r) {
          for (int dx = -3 * r; dx <= 3 * r; dx += r) n += free_cell(m, {x + dx, y + dy}, o);
        }
        if (free_cell(m, {x, y}, o) && n > best) {
          best = n;
          start = {x, y};
        }
      }
    }
    const auto frontiers = detect_frontiers(m, m.geometry.center(start), o);
    ASSERT_FALSE(frontiers.empty()) << name;
    std::set<std::pair<int, int>> found;
    for (const Frontier& f : frontiers) {
      for (const CellIndex& c : f.cells) {
        EXPECT_TRUE(free_cell(m, c, o)) << name;
        EXPECT_TRUE(found.insert({c.x, c.y}).second) << name << ": a cell in two frontiers";
      }
    }
    const auto expected = brute_force_frontier_cells(m, start, o);
    // Every frontier cell next to the reached space is found (the detector also follows a
    // frontier along cells beside it, so it may hold more).
    for (const auto& c : expected) {
      EXPECT_TRUE(found.count(c)) << name << ": missed frontier cell " << c.first << ","
                                  << c.second;
    }
    FrontierOptions long_only = o;
    long_only.min_frontier_length = 0.75;
    for (const Frontier& f : detect_frontiers(m, m.geometry.center(start), long_only)) {
      EXPECT_GE(f.length, 0.75 - 1e-9) << name;
    }
  }
}

TEST(FrontierSelectorTest, ChoosesTheFrontierReachedByTheShortestPath) {
  // Two corridors, one above the other, joined at their right ends. The robot stands at the
  // left end of the lower one. Frontier A (the upper corridor's left end, unknown beyond) is 3 m
  // away through the wall but about 19 m by the corridors; frontier B (an opening in the lower
  // corridor's side) is 5.3 m away along it.
  auto map = blank_map(200, 100, grid::kOccupied);
  fill_rect(map, 5, 5, 194, 34, grid::kFree);
  fill_rect(map, 160, 35, 194, 64, grid::kFree);
  fill_rect(map, 5, 65, 194, 94, grid::kFree);
  fill_rect(map, 5, 65, 9, 94, grid::kUnknown);    // A
  fill_rect(map, 100, 0, 130, 4, grid::kUnknown);  // B
  auto selector = FrontierGoalSelector::create({});
  ASSERT_TRUE(selector.has_value());
  PlanningRequest r;
  r.map = &map;
  r.robot = {0.5, 1.0, 0.0};
  const std::vector<Eigen::Vector2d> captures = {{0.5, 1.0}};
  r.captures = captures;
  auto d = (*selector)->select(r);
  ASSERT_TRUE(d.has_value());
  ASSERT_EQ(d->outcome, SelectionOutcome::kGoal);
  ASSERT_EQ(d->candidates.size(), 2u);
  EXPECT_GT(d->goal->position.x(), 4.5) << "B, the one along the corridor";
  EXPECT_LT(d->goal->position.y(), 1.0);
  EXPECT_LT(d->goal->travel, 7.0);
  const Candidate& other = d->candidates[1];
  EXPECT_LT(other.position.x(), 1.0) << "A";
  EXPECT_GT(other.travel, 15.0);
  EXPECT_NEAR(d->goal->gain, 1.55, 0.06);  // 31 cells
}

TEST(FrontierSelectorTest, CompleteMapHasNoCandidates) {
  auto map = blank_map(100, 100, grid::kOccupied);
  fill_rect(map, 5, 5, 94, 94, grid::kFree);
  auto selector = FrontierGoalSelector::create({});
  PlanningRequest r;
  r.map = &map;
  r.robot = {2.5, 2.5, 0.0};
  auto d = (*selector)->select(r);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->outcome, SelectionOutcome::kNoCandidates);
  EXPECT_NE(d->reason.find("complete"), std::string::npos);
}

TEST(FrontierSelectorTest, BlacklistedFrontiersAreExcluded) {
  auto map = blank_map(200, 40, grid::kOccupied);
  fill_rect(map, 0, 5, 194, 34, grid::kFree);
  fill_rect(map, 0, 5, 4, 34, grid::kUnknown);
  auto selector = FrontierGoalSelector::create({});
  PlanningRequest r;
  r.map = &map;
  r.robot = {5.0, 1.0, 0.0};
  auto first = (*selector)->select(r);
  ASSERT_TRUE(first.has_value() && first->goal.has_value());
  const std::vector<Eigen::Vector2d> blacklist = {first->goal->position};
  r.blacklist = blacklist;
  auto second = (*selector)->select(r);
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(second->outcome, SelectionOutcome::kAllExcluded);
  EXPECT_EQ(second->candidates.front().status, CandidateStatus::kBlacklisted);
}

}  // namespace
}  // namespace vantage::planner
