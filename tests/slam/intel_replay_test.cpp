// Replays the first 200 scans of the Intel Research Lab log (raw odometry, 30 particles, seed 1;
// the robot closes its first loop at scan 108) and compares the map with the reference stored
// in tests/data/slam/intel_prefix200.{pgm,yaml}, made once by `vantage_slam_eval --max-scans
// 200 --seed 1` and checked by eye.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <vantage/grid/map_io.hpp>
#include <vantage/slam/carmen_log.hpp>
#include <vantage/slam/slam_filter.hpp>

namespace vantage::slam {
namespace {

constexpr std::size_t kPrefixScans = 200;
const std::string kData = std::string(VANTAGE_SOURCE_DIR) + "/tests/data/slam/";

std::vector<CarmenScan> intel_prefix() {
  auto log = read_carmen_log(kData + "intel.gfs.log");
  EXPECT_TRUE(log) << log.error().message;
  auto scans = carmen_scans(*log, OdometrySource::kUncorrected);
  EXPECT_TRUE(scans) << scans.error().message;
  scans->resize(kPrefixScans);
  return *scans;
}

struct Agreement {
  double known_agreement = 0.0;  ///< cells known in both maps with the same class
  double local_f1 = 0.0;  ///< occupied cells matched within a cell, per 3 m window after a shift
  std::size_t compared = 0;
};

// Occupancy of `map` resampled on the cells of `frame` (same resolution).
std::vector<std::uint8_t> occupied_on(const grid::OccupancyGrid& map,
                                      const grid::GridGeometry& frame) {
  std::vector<std::uint8_t> out(frame.cell_count(), 0);
  for (int y = 0; y < frame.height; ++y) {
    for (int x = 0; x < frame.width; ++x) {
      const grid::CellIndex c = map.geometry.cell_at(frame.center({x, y}));
      out[frame.linear({x, y})] = map.value_or(c, grid::kUnknown) == grid::kOccupied;
    }
  }
  return out;
}

std::vector<std::uint8_t> dilate(const std::vector<std::uint8_t>& in, const grid::GridGeometry& g) {
  std::vector<std::uint8_t> out(in.size(), 0);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      if (!in[g.linear({x, y})]) continue;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const grid::CellIndex n{x + dx, y + dy};
          if (g.contains(n)) out[g.linear(n)] = 1;
        }
      }
    }
  }
  return out;
}

// Per window of 60 x 60 cells (3 m), the best F1 over shifts of up to 12 cells of the occupied
// cells matched within one cell both ways, averaged with the reference's occupied cells as
// weights. The global deformation another run of the filter may bend into the map (the Intel
// corridors bow by tens of centimetres between seeds) passes; walls that are doubled, smeared or
// rotated within a window leave cells unmatched at every shift.
double local_f1(const grid::OccupancyGrid& map, const grid::OccupancyGrid& reference) {
  constexpr int kWindow = 60;
  constexpr int kShift = 12;
  const grid::GridGeometry& g = reference.geometry;
  std::vector<std::uint8_t> ref(g.cell_count());
  for (std::size_t i = 0; i < ref.size(); ++i) ref[i] = reference.cells[i] == grid::kOccupied;
  const std::vector<std::uint8_t> test = occupied_on(map, g);
  const std::vector<std::uint8_t> ref_near = dilate(ref, g);
  const std::vector<std::uint8_t> test_near = dilate(test, g);
  const auto at = [&g](const std::vector<std::uint8_t>& v, int x, int y) {
    return g.contains({x, y}) ? v[g.linear({x, y})] : std::uint8_t{0};
  };
  double weighted = 0.0, weights = 0.0;
  for (int wy = 0; wy < g.height; wy += kWindow) {
    for (int wx = 0; wx < g.width; wx += kWindow) {
      int ref_count = 0;
      for (int y = wy; y < std::min(wy + kWindow, g.height); ++y) {
        for (int x = wx; x < std::min(wx + kWindow, g.width); ++x)
          ref_count += ref[g.linear({x, y})];
      }
      if (ref_count < 40) continue;
      double best = 0.0;
      for (int sy = -kShift; sy <= kShift; ++sy) {
        for (int sx = -kShift; sx <= kShift; ++sx) {
          int recalled = 0, test_count = 0, precise = 0;
          for (int y = wy; y < wy + kWindow; ++y) {
            for (int x = wx; x < wx + kWindow; ++x) {
              if (at(ref, x, y)) recalled += at(test_near, x + sx, y + sy);
              if (at(test, x + sx, y + sy)) {
                ++test_count;
                precise += at(ref_near, x, y);
              }
            }
          }
          const double recall = static_cast<double>(recalled) / ref_count;
          const double precision = test_count ? static_cast<double>(precise) / test_count : 0.0;
          if (recall + precision > 0)
            best = std::max(best, 2 * recall * precision / (recall + precision));
        }
      }
      weighted += best * ref_count;
      weights += ref_count;
    }
  }
  return weights > 0 ? weighted / weights : 0.0;
}

Agreement compare(const grid::OccupancyGrid& map, const grid::OccupancyGrid& reference) {
  Agreement a;
  std::size_t same = 0;
  for (int y = 0; y < reference.geometry.height; ++y) {
    for (int x = 0; x < reference.geometry.width; ++x) {
      const std::int8_t r = reference.at({x, y});
      const std::int8_t m =
          map.value_or(map.geometry.cell_at(reference.geometry.center({x, y})), grid::kUnknown);
      if (r != grid::kUnknown && m != grid::kUnknown) {
        ++a.compared;
        same += r == m ? 1 : 0;
      }
    }
  }
  a.known_agreement = a.compared ? static_cast<double>(same) / static_cast<double>(a.compared) : 0;
  a.local_f1 = local_f1(map, reference);
  return a;
}

grid::OccupancyGrid reference_map() {
  auto ref = grid::load_map(kData + "intel_prefix200.yaml");
  EXPECT_TRUE(ref) << ref.error().message;
  return ref ? ref->grid : grid::OccupancyGrid{};
}

TEST(IntelReplayTest, PrefixMapMatchesTheStoredReference) {
  const auto scans = intel_prefix();
  SlamOptions o;
  o.seed = 1;
  auto filter = SlamFilter::create(o);
  ASSERT_TRUE(filter);
  for (const CarmenScan& s : scans) ASSERT_TRUE(filter->process(s.odometry, s.scan, s.laser_mount));
  const grid::OccupancyGrid reference = reference_map();
  ASSERT_GT(reference.geometry.width, 100);
  const Agreement a = compare(filter->occupancy_grid(), reference);
  RecordProperty("known_agreement", std::to_string(a.known_agreement));
  RecordProperty("local_f1", std::to_string(a.local_f1));
  EXPECT_GT(a.compared, 50000u);
  EXPECT_GT(a.known_agreement, 0.93);
  EXPECT_GT(a.local_f1, 0.85) << "other seeds score 0.95-0.98, the odometry alone 0.23";
  // Copy-on-write keeps the 30 maps to a few maps' worth of storage.
  EXPECT_LT(filter->map_storage_bytes(), 12 * filter->best_map().storage_bytes());
}

TEST(IntelReplayTest, OdometryOnlyMapDoesNotMatchTheReference) {
  // The comparison must tell a broken filter from a working one: the same scans placed at the
  // raw odometry poses give a map with doubled walls.
  const auto scans = intel_prefix();
  TileMap map(0.05, {-100.0, -100.0}, {100.0, 100.0});
  PrepareOptions p;
  p.max_range = 79.99;
  p.max_urange = 79.99;
  for (std::size_t i = 0; i < scans.size(); ++i) {
    integrate_scan(map, prepare_scan(scans[i].scan, scans[i].laser_mount, p), scans[i].odometry);
  }
  const Agreement a = compare(map.to_occupancy_grid(0.25), reference_map());
  RecordProperty("known_agreement", std::to_string(a.known_agreement));
  RecordProperty("local_f1", std::to_string(a.local_f1));
  EXPECT_LT(a.local_f1, 0.6);
}

}  // namespace
}  // namespace vantage::slam
