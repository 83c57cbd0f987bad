#include <vector>

#include <gtest/gtest.h>

#include <vantage/slam/tile_map.hpp>

namespace vantage::slam {
namespace {

TileMap small_map() {
  return TileMap(0.05, {-1.0, -1.0}, {1.0, 1.0});
}

TEST(CellTest, HitsAndMissesGiveOccupancy) {
  Cell c;
  EXPECT_FALSE(c.known());
  EXPECT_EQ(c.occupancy(), -1.0);
  c.add_hit({0.0, 0.0});
  c.add_miss();
  c.add_miss();
  c.add_miss();
  EXPECT_EQ(c.hits, 1);
  EXPECT_EQ(c.visits, 4);
  EXPECT_DOUBLE_EQ(c.occupancy(), 0.25);
  EXPECT_TRUE(c.occupied(0.1));
  EXPECT_FALSE(c.occupied(0.3));
}

TEST(CellTest, MeanHitIsTheAverageOffset) {
  Cell c;
  c.add_hit({0.2, -0.4});
  c.add_hit({0.4, 0.0});
  EXPECT_NEAR(c.mean_offset().x(), 0.3, 1.0 / Cell::kMeanScale);
  EXPECT_NEAR(c.mean_offset().y(), -0.2, 1.0 / Cell::kMeanScale);
}

TEST(CellTest, SaturationHalvesCountsAndKeepsTheRatio) {
  Cell c;
  for (int i = 0; i < 1000; ++i) {
    if (i % 4 == 0) {
      c.add_hit({0.0, 0.0});
    } else {
      c.add_miss();
    }
  }
  EXPECT_LE(c.hits, c.visits);
  EXPECT_NEAR(c.occupancy(), 0.25, 0.02);
}

TEST(TileMapTest, UnwrittenCellsAreUnknownEverywhere) {
  const TileMap map = small_map();
  EXPECT_FALSE(map.cell({0, 0}).known());
  EXPECT_FALSE(map.cell({-100000, 5000}).known());
  EXPECT_FALSE(map.occupied({3, 3}));
  EXPECT_EQ(map.tile_count(), 0u);
  EXPECT_TRUE(map.known_bounds().empty());
}

TEST(TileMapTest, WritesReadBackAndSetOccupancyBits) {
  TileMap map = small_map();
  const grid::CellIndex c{7, 9};
  map.add_hit(c, {0.1, 0.1});
  EXPECT_TRUE(map.cell(c).known());
  EXPECT_TRUE(map.occupied(c));
  for (int i = 0; i < 20; ++i) map.add_miss(c);
  EXPECT_FALSE(map.occupied(c)) << "occupancy 1/21 is below the 0.1 threshold";
  EXPECT_EQ(map.tile_count(), 1u);
}

TEST(TileMapTest, GrowsInEveryDirection) {
  TileMap map = small_map();
  const std::vector<grid::CellIndex> far = {{-5000, -7000}, {9000, 12}, {3, 20000}, {-1, -1}};
  for (const auto& c : far) map.add_hit(c, {0.0, 0.0});
  for (const auto& c : far) EXPECT_TRUE(map.occupied(c)) << c.x << "," << c.y;
  const CellBox box = map.known_bounds();
  EXPECT_EQ(box.min.x, -5000);
  EXPECT_EQ(box.min.y, -7000);
  EXPECT_EQ(box.max.x, 9001);
  EXPECT_EQ(box.max.y, 20001);
}

TEST(TileMapTest, CopyingSharesEveryTile) {
  TileMap original = small_map();
  for (int i = 0; i < 60; ++i) original.add_hit({i, i / 2}, {0.0, 0.0});
  const std::size_t tiles = original.tile_count();
  ASSERT_GT(tiles, 3u);
  const TileMap copy = original;
  for (int i = 0; i < 60; ++i) {
    EXPECT_EQ(copy.tile_identity({i, i / 2}), original.tile_identity({i, i / 2}));
  }
  // Both maps together hold the storage of one map (plus a second directory).
  const std::size_t one = TileMap::shared_storage_bytes({&original});
  const std::size_t two = TileMap::shared_storage_bytes({&original, &copy});
  EXPECT_LT(two, one + one / 10);
}

TEST(TileMapTest, WriteUnsharesOnlyTheTouchedTile) {
  TileMap original = small_map();
  const grid::CellIndex a{1, 1}, b{40, 1}, c{1, 40};  // three different tiles
  for (const auto& cell : {a, b, c}) original.add_hit(cell, {0.0, 0.0});
  TileMap copy = original;
  copy.add_miss(b);
  EXPECT_NE(copy.tile_identity(b), original.tile_identity(b));
  EXPECT_EQ(copy.tile_identity(a), original.tile_identity(a));
  EXPECT_EQ(copy.tile_identity(c), original.tile_identity(c));
  EXPECT_EQ(original.tile_use_count(b), 1);
  EXPECT_EQ(copy.cell(b).visits, 2);
  EXPECT_EQ(original.cell(b).visits, 1) << "the original is untouched by the copy's write";
  // A second write to the now private tile copies nothing more.
  const void* before = copy.tile_identity(b);
  copy.add_miss(b);
  EXPECT_EQ(copy.tile_identity(b), before);
}

TEST(TileMapTest, WriterMatchesSingleWrites) {
  TileMap a = small_map();
  TileMap b = small_map();
  TileMap::Writer writer(b);
  for (int i = -40; i < 40; ++i) {
    a.add_miss({i, 2 * i});
    writer.add_miss({i, 2 * i});
    a.add_hit({i, -i}, {0.25, -0.25});
    writer.add_hit({i, -i}, {0.25, -0.25});
  }
  for (int i = -40; i < 40; ++i) {
    EXPECT_EQ(a.cell({i, 2 * i}), b.cell({i, 2 * i}));
    EXPECT_EQ(a.cell({i, -i}), b.cell({i, -i}));
    EXPECT_EQ(a.occupied({i, -i}), b.occupied({i, -i}));
  }
}

TEST(TileMapTest, OccupancyGridIsCroppedAndThresholded) {
  TileMap map(0.1, {0.0, 0.0}, {5.0, 5.0});
  map.add_hit({10, 20}, {0.0, 0.0});  // occupancy 1
  map.add_hit({12, 20}, {0.0, 0.0});  // occupancy 1/5
  for (int i = 0; i < 4; ++i) map.add_miss({12, 20});
  map.add_miss({11, 22});  // free
  const grid::OccupancyGrid g = map.to_occupancy_grid(0.25);
  EXPECT_EQ(g.geometry.width, 3);
  EXPECT_EQ(g.geometry.height, 3);
  EXPECT_NEAR(g.geometry.origin.x(), 1.0, 1e-12);
  EXPECT_NEAR(g.geometry.origin.y(), 2.0, 1e-12);
  EXPECT_EQ(g.at({0, 0}), grid::kOccupied);
  EXPECT_EQ(g.at({2, 0}), grid::kFree);
  EXPECT_EQ(g.at({1, 2}), grid::kFree);
  EXPECT_EQ(g.at({1, 1}), grid::kUnknown);
}

TEST(TileMapTest, FromOccupancyGridKeepsTheClasses) {
  grid::GridGeometry geometry;
  geometry.origin = {-1.0, 2.0};
  geometry.resolution = 0.05;
  geometry.width = 30;
  geometry.height = 20;
  grid::OccupancyGrid g(geometry, grid::kUnknown);
  g.at({3, 4}) = grid::kOccupied;
  g.at({4, 4}) = grid::kFree;
  const TileMap map = tile_map_from_occupancy_grid(g);
  EXPECT_TRUE(map.occupied({3, 4}));
  EXPECT_TRUE(map.cell({4, 4}).known());
  EXPECT_FALSE(map.occupied({4, 4}));
  EXPECT_FALSE(map.cell({5, 4}).known());
  EXPECT_EQ(map.to_occupancy_grid(0.25).at({1, 0}), grid::kFree);  // cropped at (3, 4)
}

}  // namespace
}  // namespace vantage::slam
