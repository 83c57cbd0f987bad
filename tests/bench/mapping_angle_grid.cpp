// Angle-grid insertion of Hokuyo UTM-30LX scans (1081 beams over 270 degrees, 30 m) against
// OctoMap's OcTree::insertPointCloud for the same rays in one height level (z = const).
// Scans are ray cast in the Intel Research Lab map from seeded random free poses.
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <numbers>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <vantage/grid/line_iterator.hpp>
#include <vantage/grid/map_io.hpp>
#include <vantage/mapping/angle_grid.hpp>

namespace {

using namespace vantage;

constexpr int kBeams = 1081;
constexpr double kRangeMax = 30.0;
constexpr double kPlaneZ = 0.3;  // metres; every OctoMap ray stays in this voxel layer

struct ScanSet {
  std::vector<PlanarScan> scans;
  std::vector<Pose2> poses;
};

const ScanSet& utm30_scans() {
  static const ScanSet set = [] {
    ScanSet out;
    auto map = grid::load_map(VANTAGE_SOURCE_DIR "/config/worlds/intel_lab/map.yaml");
    if (!map) {
      std::fprintf(stderr, "%s\n", map.error().message.c_str());
      std::abort();
    }
    const grid::OccupancyGrid& g = map->grid;
    std::mt19937_64 rng(42);
    std::uniform_int_distribution<std::size_t> cell(0, g.cells.size() - 1);
    std::uniform_real_distribution<double> yaw(-std::numbers::pi, std::numbers::pi);
    const auto blocked = [&](grid::CellIndex c) { return g.value_or(c, grid::kFree) > 50; };
    while (out.scans.size() < 200) {
      const std::size_t i = cell(rng);
      if (g.cells[i] != grid::kFree) continue;
      const Pose2 pose{g.geometry.center(g.geometry.from_linear(i)).x(),
                       g.geometry.center(g.geometry.from_linear(i)).y(), yaw(rng)};
      PlanarScan scan;
      scan.angle_min = -0.75 * std::numbers::pi;
      scan.angle_increment = 1.5 * std::numbers::pi / (kBeams - 1);
      scan.range_min = 0.1;
      scan.range_max = kRangeMax;
      scan.ranges.resize(kBeams);
      for (int b = 0; b < kBeams; ++b) {
        const double a = pose.yaw + scan.angle(static_cast<std::size_t>(b));
        const auto r =
            grid::cast_ray(g.geometry, pose.translation(),
                           Eigen::Vector2d(std::cos(a), std::sin(a)), kRangeMax, blocked);
        scan.ranges[static_cast<std::size_t>(b)] =
            r ? static_cast<float>(*r) : std::numeric_limits<float>::infinity();
      }
      out.scans.push_back(std::move(scan));
      out.poses.push_back(pose);
    }
    return out;
  }();
  return set;
}

// The same rays as OctoMap input: hits as points, no-return beams as points just beyond the
// max range (OctoMap then clears up to max range without marking an end voxel).
std::vector<octomap::Pointcloud> utm30_clouds() {
  const ScanSet& set = utm30_scans();
  std::vector<octomap::Pointcloud> clouds(set.scans.size());
  for (std::size_t k = 0; k < set.scans.size(); ++k) {
    const PlanarScan& s = set.scans[k];
    for (std::size_t b = 0; b < s.ranges.size(); ++b) {
      const double r = std::isfinite(s.ranges[b]) ? s.ranges[b] : kRangeMax + 0.5;
      const double a = set.poses[k].yaw + s.angle(b);
      clouds[k].push_back(static_cast<float>(set.poses[k].x + r * std::cos(a)),
                          static_cast<float>(set.poses[k].y + r * std::sin(a)),
                          static_cast<float>(kPlaneZ));
    }
  }
  return clouds;
}

void BM_AngleGridInsertUtm30(benchmark::State& state) {
  const ScanSet& set = utm30_scans();
  mapping::AngleGridOptions options;
  options.bins = static_cast<int>(state.range(0));
  options.resolution = static_cast<double>(state.range(1)) / 100.0;
  auto grid = mapping::AngleGrid::create(options);
  if (!grid) {
    state.SkipWithError(grid.error().message.c_str());
    return;
  }
  std::size_t k = 0, updates = 0, scans = 0;
  for (auto _ : state) {
    const auto stats = grid->insert_scan(set.scans[k], set.poses[k]);
    updates += stats.cell_updates();
    ++scans;
    k = (k + 1) % set.scans.size();
  }
  state.counters["cell_updates_per_s"] =
      benchmark::Counter(static_cast<double>(updates), benchmark::Counter::kIsRate);
  state.counters["cells_per_scan"] = static_cast<double>(updates) / static_cast<double>(scans);
  state.counters["grid_MB"] = static_cast<double>(grid->memory_bytes()) / 1e6;
}
BENCHMARK(BM_AngleGridInsertUtm30)
    ->ArgNames({"bins", "res_cm"})
    ->Args({4, 5})
    ->Args({1, 5})
    ->Args({8, 5})
    ->Args({4, 10})
    ->Unit(benchmark::kMicrosecond);

void BM_OctomapInsertUtm30(benchmark::State& state) {
  const ScanSet& set = utm30_scans();
  const std::vector<octomap::Pointcloud> clouds = utm30_clouds();
  const double resolution = static_cast<double>(state.range(0)) / 100.0;
  octomap::OcTree tree(resolution);
  // Cell updates per scan, counted outside the timed loop with OctoMap's own key sets.
  std::vector<std::size_t> cells(clouds.size());
  for (std::size_t k = 0; k < clouds.size(); ++k) {
    octomap::KeySet free_cells, occupied_cells;
    const octomap::point3d origin(static_cast<float>(set.poses[k].x),
                                  static_cast<float>(set.poses[k].y), static_cast<float>(kPlaneZ));
    tree.computeUpdate(clouds[k], origin, free_cells, occupied_cells, kRangeMax);
    cells[k] = free_cells.size() + occupied_cells.size();
  }
  std::size_t k = 0, updates = 0, scans = 0;
  for (auto _ : state) {
    const octomap::point3d origin(static_cast<float>(set.poses[k].x),
                                  static_cast<float>(set.poses[k].y), static_cast<float>(kPlaneZ));
    tree.insertPointCloud(clouds[k], origin, kRangeMax, /*lazy_eval=*/false, /*discretize=*/false);
    updates += cells[k];
    ++scans;
    k = (k + 1) % clouds.size();
  }
  state.counters["cell_updates_per_s"] =
      benchmark::Counter(static_cast<double>(updates), benchmark::Counter::kIsRate);
  state.counters["cells_per_scan"] = static_cast<double>(updates) / static_cast<double>(scans);
  state.counters["tree_MB"] = static_cast<double>(tree.memoryUsage()) / 1e6;
}
BENCHMARK(BM_OctomapInsertUtm30)
    ->ArgNames({"res_cm"})
    ->Arg(5)
    ->Arg(10)
    ->Unit(benchmark::kMicrosecond);

// This thread's CPU time (seconds): unlike a wall clock it does not count time the thread spent
// preempted, which on a shared machine would land on whichever inserter was running.
double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Both inserters in one loop, scan by scan, so that machine load affects them alike: the
// speed-up counter is the ratio of their accumulated thread CPU times.
void BM_AngleGridVsOctomapUtm30(benchmark::State& state) {
  const ScanSet& set = utm30_scans();
  const std::vector<octomap::Pointcloud> clouds = utm30_clouds();
  const double resolution = static_cast<double>(state.range(0)) / 100.0;
  mapping::AngleGridOptions options;
  options.bins = 4;
  options.resolution = resolution;
  auto grid = mapping::AngleGrid::create(options);
  if (!grid) {
    state.SkipWithError(grid.error().message.c_str());
    return;
  }
  octomap::OcTree tree(resolution);
  double grid_time = 0.0, tree_time = 0.0;
  std::size_t k = 0, scans = 0, grid_updates = 0;
  for (auto _ : state) {
    const double t0 = thread_cpu_seconds();
    grid_updates += grid->insert_scan(set.scans[k], set.poses[k]).cell_updates();
    const double t1 = thread_cpu_seconds();
    const octomap::point3d origin(static_cast<float>(set.poses[k].x),
                                  static_cast<float>(set.poses[k].y), static_cast<float>(kPlaneZ));
    tree.insertPointCloud(clouds[k], origin, kRangeMax, false, false);
    const double t2 = thread_cpu_seconds();
    grid_time += t1 - t0;
    tree_time += t2 - t1;
    ++scans;
    k = (k + 1) % clouds.size();
  }
  const double g = grid_time * 1e6, t = tree_time * 1e6;  // microseconds
  state.counters["angle_grid_us_per_scan"] = g / static_cast<double>(scans);
  state.counters["octomap_us_per_scan"] = t / static_cast<double>(scans);
  state.counters["speedup"] = t / g;
  state.counters["angle_grid_cell_updates_per_s"] = static_cast<double>(grid_updates) / (g * 1e-6);
}
BENCHMARK(BM_AngleGridVsOctomapUtm30)
    ->ArgNames({"res_cm"})
    ->Arg(5)
    ->Arg(10)
    ->Unit(benchmark::kMillisecond);

}  // namespace
