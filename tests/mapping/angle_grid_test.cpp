#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/mapping/angle_grid.hpp>

namespace vantage::mapping {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

AngleGridOptions test_options() {
  AngleGridOptions o;
  o.bins = 4;
  o.resolution = 0.1;
  o.tile_size = 8;
  return o;
}

AngleGrid make_grid(const AngleGridOptions& o = test_options()) {
  auto g = AngleGrid::create(o);
  EXPECT_TRUE(g.has_value()) << g.error().message;
  return std::move(*g);
}

PlanarScan make_scan(std::vector<float> ranges, double angle_min, double increment,
                     double range_max = 30.0) {
  PlanarScan s;
  s.angle_min = angle_min;
  s.angle_increment = increment;
  s.range_min = 0.05;
  s.range_max = range_max;
  s.ranges = std::move(ranges);
  return s;
}

float hit_value(const AngleGridOptions& o) {
  return static_cast<float>(17 * o.log_odds_quantum);
}
float miss_value(const AngleGridOptions& o) {
  return static_cast<float>(-10 * o.log_odds_quantum);
}

// Independent oracle: the cells containing densely sampled points of a segment (valid for
// segments that stay clear of cell corners).
std::set<std::pair<int, int>> sampled_cells(Eigen::Vector2d a, Eigen::Vector2d b, double res) {
  std::set<std::pair<int, int>> out;
  const int n = 200000;
  for (int i = 0; i <= n; ++i) {
    const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(i) / n);
    out.emplace(static_cast<int>(std::floor(p.x() / res)),
                static_cast<int>(std::floor(p.y() / res)));
  }
  return out;
}

TEST(AngleGridTest, OptionsAreValidated) {
  auto bad = [](auto change) {
    AngleGridOptions o;
    change(o);
    auto r = o.validate();
    return !r.has_value() && r.error().code == AngleGridError::kInvalidOptions;
  };
  EXPECT_TRUE(AngleGridOptions{}.validate().has_value());
  EXPECT_TRUE(bad([](AngleGridOptions& o) { o.bins = 0; }));
  EXPECT_TRUE(bad([](AngleGridOptions& o) { o.bins = 361; }));
  EXPECT_TRUE(bad([](AngleGridOptions& o) { o.resolution = 0.0; }));
  EXPECT_TRUE(bad([](AngleGridOptions& o) { o.tile_size = 24; }));
  EXPECT_TRUE(bad([](AngleGridOptions& o) { o.log_odds_hit = -1.0; }));
  EXPECT_TRUE(bad([](AngleGridOptions& o) { o.log_odds_miss = 0.2; }));
  EXPECT_TRUE(bad([](AngleGridOptions& o) { o.log_odds_max = 10.0; }));  // > 127 quanta
  EXPECT_TRUE(bad([](AngleGridOptions& o) { o.log_odds_hit = 0.01; }));  // rounds to 0
  EXPECT_TRUE(bad([](AngleGridOptions& o) { o.max_range = 0.0; }));
  EXPECT_TRUE(bad([](AngleGridOptions& o) { o.max_clearing_range = -1.0; }));
  EXPECT_FALSE(AngleGrid::create([] {
                 AngleGridOptions o;
                 o.bins = -3;
                 return o;
               }())
                   .has_value());
}

TEST(AngleGridTest, SingleBeamUpdatesOnlyIncidenceBinOfEndCellAndAllBinsAlongRay) {
  const AngleGridOptions o = test_options();
  AngleGrid grid = make_grid(o);
  // Sensor at (0.55, 0.53), one beam of 1.0 m at 3pi/4 + 0.1 (bin 1 of 4).
  const double direction = 0.75 * kPi + 0.1;
  const Eigen::Vector2d from{0.55, 0.53};
  const Eigen::Vector2d to = from + 1.0 * Eigen::Vector2d(std::cos(direction), std::sin(direction));
  grid.insert_scan(make_scan({1.0f}, 0.1, 0.0), Pose2{from.x(), from.y(), 0.75 * kPi});

  auto expected_free = sampled_cells(from, to, o.resolution);
  const std::pair<int, int> end{static_cast<int>(std::floor(to.x() / 0.1)),
                                static_cast<int>(std::floor(to.y() / 0.1))};
  expected_free.erase(end);
  ASSERT_GT(expected_free.size(), 10u);

  const DenseAngleGrid snap = grid.snapshot();
  int free_seen = 0, hit_seen = 0;
  for (int y = 0; y < snap.geometry.height; ++y) {
    for (int x = 0; x < snap.geometry.width; ++x) {
      const grid::CellIndex local{x, y};
      const grid::CellIndex global = grid.cell_at(snap.geometry.center(local));
      const std::pair<int, int> key{global.x, global.y};
      for (int b = 0; b < 4; ++b) {
        const float v = snap.at(local, b);
        if (key == end) {
          EXPECT_EQ(v, b == 1 ? hit_value(o) : 0.0f) << "end cell bin " << b;
          hit_seen += b == 1;
        } else if (expected_free.contains(key)) {
          EXPECT_EQ(v, miss_value(o)) << "free cell " << key.first << "," << key.second;
          free_seen += b == 0;
        } else {
          EXPECT_EQ(v, 0.0f) << "untouched cell " << key.first << "," << key.second;
        }
      }
    }
  }
  EXPECT_EQ(free_seen, static_cast<int>(expected_free.size()));
  EXPECT_EQ(hit_seen, 1);
  EXPECT_EQ(snap.bin_of(direction), 1);
}

TEST(AngleGridTest, WallSeenFromTwoSidesHasTwoOccupiedBins) {
  const AngleGridOptions o = test_options();
  AngleGrid grid = make_grid(o);
  // A wall cell (20, 5) = [2.0, 2.1) x [0.5, 0.6), seen travelling +x and travelling -x.
  grid.insert_scan(make_scan({1.5f}, 0.0, 0.0), Pose2{0.55, 0.55, 0.0});
  grid.insert_scan(make_scan({1.5f}, 0.0, 0.0), Pose2{3.55, 0.55, kPi});
  const grid::CellIndex wall{20, 5};
  EXPECT_EQ(grid.log_odds(wall, 0), hit_value(o));  // travelling +x
  EXPECT_EQ(grid.log_odds(wall, 1), 0.0f);
  EXPECT_EQ(grid.log_odds(wall, 2), hit_value(o));  // travelling -x
  EXPECT_EQ(grid.log_odds(wall, 3), 0.0f);
  // The cells either side are free in every bin.
  for (int b = 0; b < 4; ++b) {
    EXPECT_EQ(grid.log_odds({19, 5}, b), miss_value(o));
    EXPECT_EQ(grid.log_odds({21, 5}, b), miss_value(o));
  }
}

TEST(AngleGridTest, TraversedCellsAreFreeInAllBins) {
  const AngleGridOptions o = test_options();
  AngleGrid grid = make_grid(o);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<float> range(0.5f, 4.0f);
  std::vector<float> ranges(360);
  for (auto& r : ranges) r = range(rng);
  const PlanarScan scan = make_scan(ranges, -kPi, 2 * kPi / 360);
  const Pose2 pose{0.37, -0.21, 0.3};
  grid.insert_scan(scan, pose);

  std::set<std::pair<int, int>> ends;
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    const double a = pose.yaw + scan.angle(i);
    const grid::CellIndex c =
        grid.cell_at(pose.translation() + ranges[i] * Eigen::Vector2d(std::cos(a), std::sin(a)));
    ends.emplace(c.x, c.y);
  }
  const DenseAngleGrid snap = grid.snapshot();
  int free_cells = 0;
  for (int y = 0; y < snap.geometry.height; ++y) {
    for (int x = 0; x < snap.geometry.width; ++x) {
      const grid::CellIndex g = grid.cell_at(snap.geometry.center({x, y}));
      if (ends.contains({g.x, g.y})) continue;
      const float v0 = snap.at({x, y}, 0);
      for (int b = 1; b < 4; ++b) EXPECT_EQ(snap.at({x, y}, b), v0);
      EXPECT_TRUE(v0 == 0.0f || v0 == miss_value(o));
      free_cells += v0 < 0.0f;
    }
  }
  EXPECT_GT(free_cells, 1000);
}

TEST(AngleGridTest, OccupiedTakesPrecedenceOverFreeWithinOneScanInEveryBin) {
  const AngleGridOptions o = test_options();
  AngleGrid grid = make_grid(o);
  // Beam 0 ends in cell (15, 5); beam 1, almost parallel, passes through it to (25, 5).
  const PlanarScan scan = make_scan({1.0f, 2.0f}, 0.0, 1e-4);
  grid.insert_scan(scan, Pose2{0.55, 0.55, 0.0});
  EXPECT_EQ(grid.log_odds({15, 5}, 0), hit_value(o));
  for (int b = 1; b < 4; ++b) EXPECT_EQ(grid.log_odds({15, 5}, b), 0.0f) << "bin " << b;
  EXPECT_EQ(grid.log_odds({16, 5}, 0), miss_value(o));
  EXPECT_EQ(grid.log_odds({25, 5}, 0), hit_value(o));

  // In a later scan without the short beam the cell is traversed and freed in all bins.
  grid.insert_scan(make_scan({2.0f}, 0.0, 0.0), Pose2{0.55, 0.55, 0.0});
  EXPECT_FLOAT_EQ(grid.log_odds({15, 5}, 0), hit_value(o) + miss_value(o));
  for (int b = 1; b < 4; ++b) EXPECT_EQ(grid.log_odds({15, 5}, b), miss_value(o));
}

TEST(AngleGridTest, CellUpdatedOncePerScanAndHitsOncePerBin) {
  const AngleGridOptions o = test_options();
  AngleGrid grid = make_grid(o);
  // 1081 beams all start in the sensor cell; 50 of them end in the same cell.
  std::vector<float> ranges(1081, 3.0f);
  const PlanarScan scan = make_scan(ranges, -0.75 * kPi, 1.5 * kPi / 1080);
  const ScanInsertStats s = grid.insert_scan(scan, Pose2{0.05, 0.05, 0.0});
  EXPECT_EQ(s.beams_used, 1081u);
  EXPECT_EQ(grid.log_odds({0, 0}, 2), miss_value(o));
  PlanarScan same = make_scan(std::vector<float>(50, 1.0f), 0.0, 0.0);
  AngleGrid other = make_grid(o);
  const ScanInsertStats t = other.insert_scan(same, Pose2{0.55, 0.55, 0.0});
  EXPECT_EQ(t.occupied_bins, 1u);
  EXPECT_EQ(t.occupied_cells, 1u);
  EXPECT_EQ(t.free_cells, 10u);
  EXPECT_EQ(other.log_odds({15, 5}, 0), hit_value(o));
}

TEST(AngleGridTest, LogOddsAreClamped) {
  const AngleGridOptions o = test_options();
  AngleGrid grid = make_grid(o);
  for (int i = 0; i < 50; ++i) grid.insert_scan(make_scan({1.0f}, 0.0, 0.0), Pose2{0.55, 0.55, 0});
  EXPECT_FLOAT_EQ(grid.log_odds({15, 5}, 0), static_cast<float>(o.log_odds_max));
  EXPECT_FLOAT_EQ(grid.log_odds({10, 5}, 3), static_cast<float>(o.log_odds_min));
}

TEST(AngleGridTest, NoReturnBeamsClearToRangeMaxAndInvalidBeamsAreIgnored) {
  AngleGridOptions o = test_options();
  AngleGrid grid = make_grid(o);
  // +inf along +x clears to range_max = 2 m; NaN and too-short readings do nothing.
  PlanarScan scan = make_scan({kInf, kNaN, 0.01f, 40.0f}, 0.0, 0.5 * kPi, 2.0);
  const ScanInsertStats s = grid.insert_scan(scan, Pose2{0.05, 0.05, 0.0});
  EXPECT_EQ(s.beams_used, 1u);
  EXPECT_EQ(s.occupied_bins, 0u);
  for (int x = 0; x <= 20; ++x) EXPECT_EQ(grid.log_odds({x, 0}, 1), miss_value(o)) << x;
  EXPECT_EQ(grid.log_odds({21, 0}, 1), 0.0f);
  EXPECT_EQ(grid.log_odds({0, 5}, 0), 0.0f);  // the NaN beam at +y

  // The clearing range option shortens it; 0 disables clearing.
  o.max_clearing_range = 1.0;
  AngleGrid shorter = make_grid(o);
  shorter.insert_scan(scan, Pose2{0.05, 0.05, 0.0});
  EXPECT_EQ(shorter.log_odds({10, 0}, 0), miss_value(o));
  EXPECT_EQ(shorter.log_odds({11, 0}, 0), 0.0f);
  o.max_clearing_range = 0.0;
  AngleGrid none = make_grid(o);
  EXPECT_EQ(none.insert_scan(scan, Pose2{0.05, 0.05, 0.0}).beams_used, 0u);
}

TEST(AngleGridTest, HitsBeyondMaxRangeAreTruncatedToFreeSpace) {
  AngleGridOptions o = test_options();
  o.max_range = 1.0;
  AngleGrid grid = make_grid(o);
  const ScanInsertStats s = grid.insert_scan(make_scan({2.0f}, 0.0, 0.0), Pose2{0.05, 0.05, 0.0});
  EXPECT_EQ(s.occupied_bins, 0u);
  EXPECT_EQ(grid.log_odds({10, 0}, 0), miss_value(o));
  EXPECT_EQ(grid.log_odds({11, 0}, 0), 0.0f);
  EXPECT_EQ(grid.log_odds({20, 0}, 0), 0.0f);
}

TEST(AngleGridTest, FlatteningFollowsDocumentedRule) {
  const AngleGridOptions o = test_options();
  AngleGrid grid = make_grid(o);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<float> range(0.3f, 3.0f);
  std::uniform_real_distribution<double> where(-1.0, 1.0);
  for (int k = 0; k < 20; ++k) {
    std::vector<float> ranges(90);
    for (auto& r : ranges) r = range(rng);
    grid.insert_scan(make_scan(ranges, -kPi, 2 * kPi / 90),
                     Pose2{where(rng), where(rng), where(rng)});
  }
  const DenseAngleGrid snap = grid.snapshot();
  const grid::OccupancyGrid flat = grid.flatten();
  ASSERT_EQ(flat.geometry, snap.geometry);
  int occupied = 0, free = 0, unknown = 0, mixed = 0;
  for (int y = 0; y < snap.geometry.height; ++y) {
    for (int x = 0; x < snap.geometry.width; ++x) {
      double hi = -1e9, lo = 1e9;
      for (int b = 0; b < 4; ++b) {
        hi = std::max<double>(hi, snap.at({x, y}, b));
        lo = std::min<double>(lo, snap.at({x, y}, b));
      }
      const auto prob = [](double l) { return 100.0 / (1.0 + std::exp(-l)); };
      const int v = flat.at({x, y});
      if (hi > 0) {
        EXPECT_NEAR(v, prob(hi), 0.5 + 1e-9);
        EXPECT_GT(v, 50);
        ++occupied;
        mixed += lo < 0;
      } else if (lo < 0) {
        EXPECT_NEAR(v, prob(lo), 0.5 + 1e-9);
        EXPECT_LT(v, 50);
        ++free;
      } else {
        EXPECT_EQ(v, grid::kUnknown);
        ++unknown;
      }
    }
  }
  EXPECT_GT(occupied, 50);
  EXPECT_GT(mixed, 10);  // occupied from one side, free in other bins: still an obstacle
  EXPECT_GT(free, 500);
  EXPECT_GT(unknown, 10);
}

TEST(AngleGridTest, IncrementalUpdatesReproduceTheGridExactly) {
  const AngleGridOptions o = test_options();
  AngleGrid source = make_grid(o);
  auto receiver = AngleGrid::for_layout(source.layout());
  ASSERT_TRUE(receiver.has_value());
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<float> range(0.2f, 6.0f);
  std::uniform_real_distribution<double> step(-0.8, 0.8);
  std::bernoulli_distribution no_return(0.05);
  Pose2 pose{0, 0, 0};
  std::optional<AngleGrid> late;
  for (int k = 0; k < 60; ++k) {
    std::vector<float> ranges(181);
    for (auto& r : ranges) r = no_return(rng) ? kInf : range(rng);
    pose = pose * Pose2{step(rng), step(rng), step(rng)};
    source.insert_scan(make_scan(ranges, -kPi / 2, kPi / 180, 6.0), pose);
    if (k % 3 == 2) {
      const AngleGridUpdate update = source.export_changes();
      EXPECT_LE(update.tiles.size(), source.tile_count());
      ASSERT_TRUE(receiver->apply(update).has_value());
      if (late) {
        ASSERT_TRUE(late->apply(update).has_value());
      }
      const DenseAngleGrid a = source.snapshot(), b = receiver->snapshot();
      ASSERT_EQ(a.geometry, b.geometry);
      ASSERT_EQ(a.log_odds, b.log_odds) << "after scan " << k;
    }
    if (k == 31) {  // a late joiner starts from a full snapshot between incremental updates
      late = std::move(*AngleGrid::for_layout(source.layout()));
      ASSERT_TRUE(late->apply(source.export_full()).has_value());
    }
  }
  const DenseAngleGrid a = source.snapshot(), c = late->snapshot();
  EXPECT_EQ(a.geometry, c.geometry);
  EXPECT_EQ(a.log_odds, c.log_odds);
  EXPECT_EQ(source.flatten(), receiver->flatten());
}

TEST(AngleGridTest, OnlyChangedTilesAreExported) {
  const AngleGridOptions o = test_options();
  AngleGrid grid = make_grid(o);
  const PlanarScan scan = make_scan(std::vector<float>(90, 1.5f), -kPi, 2 * kPi / 90);
  grid.insert_scan(scan, Pose2{0.03, 0.07, 0.0});
  const AngleGridUpdate first = grid.export_changes();
  EXPECT_EQ(first.sequence, 1u);
  EXPECT_EQ(first.tiles.size(), grid.tile_count());
  EXPECT_EQ(grid.changed_tile_count(), 0u);

  // A far scan touches only its own tiles.
  const DenseAngleGrid before = grid.snapshot();
  grid.insert_scan(make_scan({0.5f}, 0.0, 0.0), Pose2{10.05, 0.05, 0.0});
  const AngleGridUpdate second = grid.export_changes();
  EXPECT_EQ(second.sequence, 2u);
  for (const AngleGridTile& t : second.tiles) {
    EXPECT_GE(t.x * o.tile_size * o.resolution, 9.0) << "tile " << t.x << "," << t.y;
  }
  EXPECT_LE(second.tiles.size(), 2u);

  // Once every touched value sits at its clamping bound, repeating the scan changes nothing.
  for (int i = 0; i < 30; ++i) grid.insert_scan(scan, Pose2{0.03, 0.07, 0.0});
  grid.export_changes();
  grid.insert_scan(scan, Pose2{0.03, 0.07, 0.0});
  EXPECT_TRUE(grid.export_changes().tiles.empty());
  EXPECT_GT(first.payload_bytes(), 0u);
  (void)before;
}

TEST(AngleGridTest, UpdatesOutOfSequenceOrOfAnotherLayoutAreRejected) {
  AngleGrid source = make_grid();
  source.insert_scan(make_scan({1.0f}, 0.0, 0.0), Pose2{0.05, 0.05, 0.0});
  const AngleGridUpdate u1 = source.export_changes();
  source.insert_scan(make_scan({1.0f}, 1.0, 0.0), Pose2{0.05, 0.05, 0.0});
  const AngleGridUpdate u2 = source.export_changes();

  AngleGrid receiver = std::move(*AngleGrid::for_layout(source.layout()));
  auto skipped = receiver.apply(u2);
  ASSERT_FALSE(skipped.has_value());
  EXPECT_EQ(skipped.error().code, AngleGridError::kOutOfSequence);
  EXPECT_EQ(receiver.tile_count(), 0u);
  ASSERT_TRUE(receiver.apply(u1).has_value());
  ASSERT_TRUE(receiver.apply(u2).has_value());
  EXPECT_EQ(receiver.last_sequence(), 2u);

  AngleGridOptions other = test_options();
  other.bins = 8;
  AngleGrid wrong = make_grid(other);
  auto mismatch = wrong.apply(u1);
  ASSERT_FALSE(mismatch.has_value());
  EXPECT_EQ(mismatch.error().code, AngleGridError::kLayoutMismatch);

  AngleGridUpdate broken = u1;
  broken.tiles.front().log_odds.pop_back();
  AngleGrid fresh = std::move(*AngleGrid::for_layout(source.layout()));
  auto bad = fresh.apply(broken);
  ASSERT_FALSE(bad.has_value());
  EXPECT_EQ(bad.error().code, AngleGridError::kBadTile);
}

TEST(AngleGridTest, GrowthKeepsEarlierContent) {
  const AngleGridOptions o = test_options();
  AngleGrid grid = make_grid(o);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> range(0.5f, 3.0f);
  std::vector<float> ranges(120);
  for (auto& r : ranges) r = range(rng);
  const PlanarScan scan = make_scan(ranges, -kPi, 2 * kPi / 120);
  grid.insert_scan(scan, Pose2{0.0, 0.0, 0.0});
  const DenseAngleGrid early = grid.snapshot();
  const std::size_t early_tiles = grid.tile_count();

  // Explore far away in every direction: the table is re-laid several times.
  for (const auto& [x, y] : {std::pair{40.0, 0.0}, std::pair{-35.0, 3.0}, std::pair{0.0, 50.0},
                             std::pair{2.0, -60.0}, std::pair{-80.0, -80.0}}) {
    grid.insert_scan(scan, Pose2{x, y, 1.0});
  }
  EXPECT_GT(grid.tile_count(), early_tiles * 5);
  const grid::GridGeometry now = grid.bounds();
  EXPECT_LE(now.origin.x(), -82.0);
  EXPECT_GE(now.max_corner().y(), 51.0);
  for (int y = 0; y < early.geometry.height; ++y) {
    for (int x = 0; x < early.geometry.width; ++x) {
      const grid::CellIndex g = grid.cell_at(early.geometry.center({x, y}));
      for (int b = 0; b < 4; ++b) ASSERT_EQ(grid.log_odds(g, b), early.at({x, y}, b));
    }
  }
}

TEST(AngleGridTest, SnapshotIndexingMatchesCellQueries) {
  AngleGridOptions o = test_options();
  o.bins = 6;
  o.origin = {-1.23, 4.56};
  AngleGrid grid = make_grid(o);
  std::vector<float> ranges(60, 2.2f);
  grid.insert_scan(make_scan(ranges, -kPi, 2 * kPi / 60), Pose2{-0.5, 5.0, 0.2});
  const DenseAngleGrid snap = grid.snapshot();
  EXPECT_EQ(snap.bins, 6);
  EXPECT_EQ(snap.geometry.width % o.tile_size, 0);
  int nonzero = 0;
  for (int y = 0; y < snap.geometry.height; ++y) {
    for (int x = 0; x < snap.geometry.width; ++x) {
      const grid::CellIndex g = grid.cell_at(snap.geometry.center({x, y}));
      for (int b = 0; b < 6; ++b) {
        ASSERT_EQ(snap.at({x, y}, b), grid.log_odds(g, b));
        nonzero += snap.at({x, y}, b) != 0.0f;
      }
    }
  }
  EXPECT_GT(nonzero, 100);
  // The occupied bins are those of the ray directions.
  const double a = 0.2 - kPi + 2 * kPi / 60 * 10;
  const grid::CellIndex end =
      grid.cell_at(Eigen::Vector2d(-0.5, 5.0) + 2.2 * Eigen::Vector2d(std::cos(a), std::sin(a)));
  EXPECT_GT(grid.log_odds(end, DenseAngleGrid::angle_bin(a, 6)), 0.0f);
}

TEST(AngleGridTest, ForceFreeClearsTheFootprintInAllBins) {
  const AngleGridOptions o = test_options();
  AngleGrid grid = make_grid(o);
  grid.insert_scan(make_scan({0.2f}, 0.0, 0.0), Pose2{0.05, 0.05, 0.0});
  grid.force_free({0.05, 0.05}, 0.25);
  for (int b = 0; b < 4; ++b) {
    EXPECT_FLOAT_EQ(grid.log_odds({2, 0}, b), static_cast<float>(o.log_odds_min));
    EXPECT_FLOAT_EQ(grid.log_odds({0, 2}, b), static_cast<float>(o.log_odds_min));
    EXPECT_EQ(grid.log_odds({3, 0}, b), 0.0f);
  }
}

TEST(AngleGridTest, MemoryGrowsWithTiles) {
  AngleGridOptions o = test_options();
  AngleGrid grid = make_grid(o);
  const std::size_t empty = grid.memory_bytes();
  grid.insert_scan(make_scan(std::vector<float>(360, 5.0f), -kPi, 2 * kPi / 360), Pose2{});
  EXPECT_GE(grid.memory_bytes(), empty + grid.tile_count() * static_cast<std::size_t>(8 * 8 * 4));
}

}  // namespace
}  // namespace vantage::mapping
