// vantage_bench_planner: a complete CSQMI planning step on the fully mapped intel_lab world
// (0.05 m, 180 beams, 5 m range) against the seed's way of evaluating every skeleton cell on its
// own, plus the parts of the step.
//
// The "fully mapped" angle grid is built from the ground-truth map (config/worlds/intel_lab):
// a 360-beam scan (1 degree apart, 5 m range) is taken from every free cell with 0.2 m clearance
// on a 1 m lattice, and inserted with the angle grid's update rule and default parameters
// (every traversed cell -0.5 log-odds in all bins, the end cell of a beam that hits an occupied
// cell +0.85 in the bin of the beam's direction, occupied taking precedence within a scan, each
// cell updated once per scan, log-odds clamped to [-2, 3.5]; tests/planner/test_worlds.hpp);
// beams stop without a hit at unknown cells of the ground truth. The flattened grid is the
// ground truth itself.
//
// Run: build-planner/bin/vantage_bench_planner --benchmark_min_time=2
// The last lines print the speed-up of the planning step over the seed's way, both measured in
// this run.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <vector>

#include <benchmark/benchmark.h>

#include <vantage/grid/line_iterator.hpp>
#include <vantage/grid/map_io.hpp>
#include <vantage/planner/csqmi_selector.hpp>
#include <vantage/planner/validation.hpp>

#include "../planner/test_worlds.hpp"

namespace {

using namespace vantage;

struct Scene {
  grid::OccupancyGrid map;
  mapping::DenseAngleGrid angle;
  Pose2 robot;
  std::vector<Eigen::Vector2d> captures;
  std::size_t scans = 0;
};

const grid::OccupancyGrid& intel_lab() {
  static const grid::OccupancyGrid map = [] {
    auto file = grid::load_map(VANTAGE_SOURCE_DIR "/config/worlds/intel_lab/map.yaml");
    if (!file) {
      std::fprintf(stderr, "%s\n", file.error().message.c_str());
      std::abort();
    }
    return std::move(file->grid);
  }();
  return map;
}

bool has_clearance(const grid::OccupancyGrid& map, grid::CellIndex c, double clearance) {
  const int r = static_cast<int>(std::lround(clearance / map.geometry.resolution));
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      if (dx * dx + dy * dy > r * r) continue;
      const int v = map.value_or({c.x + dx, c.y + dy}, grid::kUnknown);
      if (v < 0 || v > 25) return false;
    }
  }
  return true;
}

Scene build_scene() {
  Scene scene;
  scene.map = intel_lab();
  const grid::GridGeometry& g = scene.map.geometry;
  planner::testing::AngleMapper mapper(g, 4);
  const int step = static_cast<int>(std::lround(1.0 / g.resolution));
  std::vector<Eigen::Vector2d> positions;
  for (int y = step / 2; y < g.height; y += step) {
    for (int x = step / 2; x < g.width; x += step) {
      if (!has_clearance(scene.map, {x, y}, 0.2)) continue;
      positions.push_back(g.center({x, y}));
      mapper.insert_panorama(scene.map, positions.back(), 5.0, 1);
    }
  }
  scene.angle = std::move(mapper.grid);
  scene.scans = positions.size();
  // The robot at the lattice position nearest the map centre; a dozen past captures spread
  // over the lattice.
  const Eigen::Vector2d centre = g.origin + 0.5 * Eigen::Vector2d(g.width, g.height) * g.resolution;
  Eigen::Vector2d robot = positions.front();
  for (const auto& p : positions) {
    if ((p - centre).norm() < (robot - centre).norm()) robot = p;
  }
  scene.robot = {robot.x(), robot.y(), 0.0};
  for (std::size_t i = 0; i < positions.size(); i += positions.size() / 12) {
    scene.captures.push_back(positions[i]);
  }
  return scene;
}

const Scene& scene() {
  static const Scene s = build_scene();
  return s;
}

planner::PlanningRequest request_of(const Scene& s) {
  planner::PlanningRequest r;
  r.map = &s.map;
  r.angle_grid = &s.angle;
  r.robot = s.robot;
  r.captures = s.captures;
  return r;
}

planner::CsqmiSelectorOptions step_options() {
  planner::CsqmiSelectorOptions o;
  o.csqmi.beams = 180;
  o.csqmi.max_range = 5.0;
  return o;
}

// Seconds per run of the two sides of the comparison, filled in by the benchmarks.
double g_step_seconds = 0.0;
double g_seed_seconds = 0.0;
double g_step_best = 0.0;
double g_seed_best = 0.0;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void BM_PlanningStep(benchmark::State& state) {
  const Scene& s = scene();
  auto selector = planner::CsqmiGoalSelector::create(step_options());
  const auto request = request_of(s);
  double total = 0.0;
  std::size_t runs = 0;
  planner::GoalDecision last;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    auto decision = (*selector)->select(request);
    total += seconds_since(t0);
    ++runs;
    benchmark::DoNotOptimize(decision);
    last = std::move(*decision);
  }
  g_step_seconds = total / static_cast<double>(runs);
  g_step_best = last.goal ? last.goal->gain : 0.0;
  for (const auto& [key, v] : last.metrics) state.counters[key] = v;
  state.counters["best_bits"] = g_step_best;
  state.counters["scans_in_map"] = static_cast<double>(s.scans);
}
BENCHMARK(BM_PlanningStep)->Unit(benchmark::kMillisecond);

// The seed's procedure: the same skeleton and partition, then every skeleton cell evaluated on
// its own (each beam walked through the grid, log-odds converted as read, a hash map for the
// independent beams, full-length beams), the best cell per segment, the best segment.
void BM_SeedEveryCellIndependently(benchmark::State& state) {
  const Scene& s = scene();
  planner::CsqmiSelectorOptions o = step_options();
  o.csqmi.beam_cutoff = 0.0;
  auto model = planner::CsqmiModel::create(o.csqmi);
  auto builder = planner::SkeletonBuilder::create(o.skeleton);
  double total = 0.0;
  std::size_t runs = 0, evaluated = 0;
  double best = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const planner::Skeleton sk = builder->build(s.map, s.robot.translation());
    const auto partition = planner::partition_skeleton(sk, s.captures, o.partition);
    best = 0.0;
    evaluated = 0;
    for (const auto& seg : partition.segments) {
      double seg_best = -1.0;
      for (const auto& c : seg.cells) {
        seg_best = std::max(seg_best, model->panorama(s.angle, s.map.geometry.center(c)));
        ++evaluated;
      }
      best = std::max(best, seg_best);
    }
    total += seconds_since(t0);
    ++runs;
  }
  g_seed_seconds = total / static_cast<double>(runs);
  g_seed_best = best;
  state.counters["cells_evaluated"] = static_cast<double>(evaluated);
  state.counters["ms_per_cell"] = 1e3 * g_seed_seconds / static_cast<double>(evaluated);
  state.counters["best_bits"] = best;
}
BENCHMARK(BM_SeedEveryCellIndependently)->Unit(benchmark::kMillisecond)->Iterations(1);

// Attribution: the fast evaluator on every skeleton cell (no coarse-to-fine search).
void BM_FieldEverySkeletonCell(benchmark::State& state) {
  const Scene& s = scene();
  const planner::CsqmiSelectorOptions o = step_options();
  auto model = planner::CsqmiModel::create(o.csqmi);
  auto builder = planner::SkeletonBuilder::create(o.skeleton);
  const planner::Skeleton sk = builder->build(s.map, s.robot.translation());
  std::size_t evaluated = 0;
  double best = 0.0;
  for (auto _ : state) {
    auto field = planner::CsqmiField::create(*model, s.angle);
    best = 0.0;
    for (const auto& c : sk.cells) best = std::max(best, field->at(c));
    evaluated = sk.cells.size();
  }
  state.counters["cells_evaluated"] = static_cast<double>(evaluated);
  state.counters["best_bits"] = best;
}
BENCHMARK(BM_FieldEverySkeletonCell)->Unit(benchmark::kMillisecond);

void BM_Skeleton(benchmark::State& state) {
  const Scene& s = scene();
  auto builder = planner::SkeletonBuilder::create(step_options().skeleton);
  std::size_t cells = 0;
  for (auto _ : state) {
    const planner::Skeleton sk = builder->build(s.map, s.robot.translation());
    cells = sk.cells.size();
    benchmark::DoNotOptimize(cells);
  }
  state.counters["skeleton_cells"] = static_cast<double>(cells);
}
BENCHMARK(BM_Skeleton)->Unit(benchmark::kMillisecond);

void BM_FieldPrepare(benchmark::State& state) {
  const Scene& s = scene();
  auto model = planner::CsqmiModel::create(step_options().csqmi);
  for (auto _ : state) {
    auto field = planner::CsqmiField::create(*model, s.angle);
    benchmark::DoNotOptimize(field);
  }
}
BENCHMARK(BM_FieldPrepare)->Unit(benchmark::kMillisecond);

// The validation of the skeleton search along an exploration of intel_lab: the CSQMI planner
// explores from the centre (the robot placed at each goal, 5 scans per panorama with the stand-in
// mapper), and at every planning step the chosen goal is compared with CSQMI at every second
// free cell (in x and y) of the robot's region.
void BM_ValidationAlongExploration(benchmark::State& state) {
  const grid::OccupancyGrid& world = intel_lab();
  const Scene& s = scene();
  const int steps = static_cast<int>(state.range(0));
  std::size_t within = 0, compared = 0;
  double fraction_sum = 0.0, fraction_min = 1.0, distance_sum = 0.0;
  for (auto _ : state) {
    planner::testing::AngleMapper mapper(world.geometry, 4);
    Pose2 robot = s.robot;
    std::vector<Eigen::Vector2d> captures;
    auto selector = planner::CsqmiGoalSelector::create(step_options());
    for (int k = 0; k < steps; ++k) {
      mapper.insert_panorama(world, robot.translation(), 5.0, 5);
      captures.push_back(robot.translation());
      const grid::OccupancyGrid map = mapper.flatten();
      planner::PlanningRequest request;
      request.map = &map;
      request.angle_grid = &mapper.grid;
      request.robot = robot;
      request.captures = captures;
      auto v = planner::validate_skeleton_choice(step_options(), request, {.stride = 2});
      if (!v || !v->has_choice) break;
      ++compared;
      within += v->distance <= 0.5 ? 1 : 0;
      fraction_sum += v->value_fraction;
      fraction_min = std::min(fraction_min, v->value_fraction);
      distance_sum += v->distance;
      std::printf(
          "step %2d: chosen %.1f bits at (%.2f, %.2f), free-space max %.1f bits at "
          "(%.2f, %.2f): %.2f m, %.3f of the value (%zu cells)\n",
          k, v->chosen_bits, v->chosen.x(), v->chosen.y(), v->free_space_bits,
          v->free_space_best.x(), v->free_space_best.y(), v->distance, v->value_fraction,
          v->cells_evaluated);
      auto decision = (*selector)->select(request);
      if (!decision || !decision->goal) break;
      robot = {decision->goal->position.x(), decision->goal->position.y(), decision->goal->yaw};
    }
  }
  state.counters["steps"] = static_cast<double>(compared);
  state.counters["within_0.5m"] = compared ? static_cast<double>(within) / compared : 0.0;
  state.counters["mean_fraction"] = compared ? fraction_sum / compared : 0.0;
  state.counters["min_fraction"] = fraction_min;
  state.counters["mean_distance_m"] = compared ? distance_sum / compared : 0.0;
}
BENCHMARK(BM_ValidationAlongExploration)->Arg(15)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (g_step_seconds > 0.0 && g_seed_seconds > 0.0) {
    std::printf(
        "planning step %.1f ms (best %.3f bits); seed's way %.1f ms (best %.3f bits); "
        "speed-up %.1fx\n",
        1e3 * g_step_seconds, g_step_best, 1e3 * g_seed_seconds, g_seed_best,
        g_seed_seconds / g_step_seconds);
  }
  return 0;
}
