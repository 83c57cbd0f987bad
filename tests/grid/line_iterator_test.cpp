#include <gtest/gtest.h>

#include <random>
#include <vector>

#include <vantage/grid/line_iterator.hpp>

namespace vantage::grid {
namespace {

GridGeometry unit_grid() {
  GridGeometry g;
  g.origin = {0.0, 0.0};
  g.resolution = 1.0;
  g.width = 10;
  g.height = 10;
  return g;
}

std::vector<CellIndex> cells_of(const GridGeometry& g, Eigen::Vector2d a, Eigen::Vector2d b) {
  std::vector<CellIndex> out;
  for (const auto& s : GridLine(g, a, b)) out.push_back(s.cell);
  return out;
}

TEST(GridLineTest, HorizontalLineVisitsEveryCellOnce) {
  const auto cells = cells_of(unit_grid(), {0.5, 2.5}, {4.5, 2.5});
  ASSERT_EQ(cells.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(cells[i], (CellIndex{i, 2}));
}

TEST(GridLineTest, NegativeDirectionWalksBackwards) {
  const auto cells = cells_of(unit_grid(), {4.5, 7.5}, {4.5, 3.2});
  ASSERT_EQ(cells.size(), 5u);
  EXPECT_EQ(cells.front(), (CellIndex{4, 7}));
  EXPECT_EQ(cells.back(), (CellIndex{4, 3}));
}

TEST(GridLineTest, SingleCellSegment) {
  const auto cells = cells_of(unit_grid(), {3.2, 3.3}, {3.8, 3.9});
  ASSERT_EQ(cells.size(), 1u);
  EXPECT_EQ(cells[0], (CellIndex{3, 3}));
}

TEST(GridLineTest, StepDistancesTileTheSegment) {
  const GridGeometry g = unit_grid();
  const Eigen::Vector2d a{0.3, 0.2}, b{7.9, 5.4};
  double expected_enter = 0.0;
  CellIndex previous{0, 0};
  bool first = true;
  const GridLine line(g, a, b);
  for (const auto& s : line) {
    EXPECT_NEAR(s.enter, expected_enter, 1e-9);
    EXPECT_GE(s.exit, s.enter);
    if (!first) {  // 4-connected: exactly one axis changes by one
      EXPECT_EQ(std::abs(s.cell.x - previous.x) + std::abs(s.cell.y - previous.y), 1);
    }
    expected_enter = s.exit;
    previous = s.cell;
    first = false;
  }
  EXPECT_EQ(previous, g.cell_at(b));
  EXPECT_NEAR(expected_enter, line.length(), 1e-9);
}

TEST(GridLineTest, EveryVisitedCellIntersectsTheSegment) {
  const GridGeometry g = unit_grid();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.01, 9.99);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector2d a{u(rng), u(rng)}, b{u(rng), u(rng)};
    const Eigen::Vector2d d = b - a;
    for (const auto& s : GridLine(g, a, b)) {
      // The midpoint of the step lies inside the cell it reports.
      const Eigen::Vector2d mid = a + d * (0.5 * (s.enter + s.exit) / d.norm());
      EXPECT_EQ(g.cell_at(mid), s.cell) << "trial " << trial;
    }
  }
}

TEST(GridLineTest, HonoursOriginAndResolution) {
  GridGeometry g;
  g.origin = {-1.0, -2.0};
  g.resolution = 0.05;
  g.width = 100;
  g.height = 100;
  const auto cells = cells_of(g, {-1.0 + 0.025, -2.0 + 0.025}, {-1.0 + 0.025 + 0.5, -2.0 + 0.025});
  ASSERT_EQ(cells.size(), 11u);
  EXPECT_EQ(cells.back(), (CellIndex{10, 0}));
}

TEST(CastRayTest, ReturnsDistanceToFirstBlockedCell) {
  const GridGeometry g = unit_grid();
  auto wall_at_x6 = [](CellIndex c) { return c.x == 6; };
  const auto hit = cast_ray(g, {1.5, 5.5}, {1.0, 0.0}, 20.0, wall_at_x6);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NEAR(*hit, 4.5, 1e-12);
  const auto diagonal = cast_ray(g, {1.5, 5.5}, Eigen::Vector2d(1.0, 1.0).normalized(), 20.0,
                                 wall_at_x6);
  ASSERT_TRUE(diagonal.has_value());
  EXPECT_NEAR(*diagonal, 4.5 * std::sqrt(2.0), 1e-9);
}

TEST(CastRayTest, MissWithinRangeReturnsNothing) {
  const auto hit = cast_ray(unit_grid(), {1.5, 5.5}, {1.0, 0.0}, 3.0,
                            [](CellIndex c) { return c.x == 6; });
  EXPECT_FALSE(hit.has_value());
}

}  // namespace
}  // namespace vantage::grid
