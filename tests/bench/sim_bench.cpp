// Simulated robot costs in perch_office: a 10-minute mission with every sensor at its rate
// (laser 40 Hz, camera 30 Hz, odometry 50 Hz), and the cost of single samples.
//
//   build-sim/bin/vantage_bench_sim --benchmark_counters_tabular=true

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <benchmark/benchmark.h>

#include <vantage/sim/simulation.hpp>

namespace {

using vantage::Pose2;
using vantage::Time;
using namespace vantage::sim;

World load_world() {
  auto world = World::load(VANTAGE_SOURCE_DIR "/config/worlds/perch_office");
  if (!world) {
    std::fprintf(stderr, "%s\n", world.error().message.c_str());
    std::abort();
  }
  return std::move(*world);
}

Simulation make_simulation() {
  auto sim = Simulation::create(load_world(), SimulationOptions{});
  if (!sim) {
    std::fprintf(stderr, "%s\n", sim.error().message.c_str());
    std::abort();
  }
  return std::move(*sim);
}

// The command pattern: drive and weave; after touching something, back off for 1 s and turn on
// the spot for 1.5 s.
VelocityCommand pattern(double t, double last_contact) {
  if (t - last_contact < 1.0) return {-0.2, 0.0};
  if (t - last_contact < 2.5) return {0.0, 1.0};
  return {0.4, 0.5 * std::sin(0.25 * t)};
}

void BM_Mission10Minutes(benchmark::State& state) {
  const bool camera = state.range(0) != 0;
  for (auto _ : state) {
    Simulation sim = make_simulation();
    std::size_t scans = 0, frames = 0, odometry = 0;
    double last_contact = -10.0, path = 0.0;
    vantage::Pose2 previous = sim.ground_truth();
    const auto wall_start = std::chrono::steady_clock::now();
    for (int tick = 1; tick <= 6000; ++tick) {  // commands at 10 Hz for 600 s
      const double t = tick * 0.1;
      if (sim.in_contact()) last_contact = t;
      sim.command(pattern(t, last_contact));
      StepOutput out = sim.advance_to(Time::from_seconds(t), {.camera = camera});
      scans += out.scans.size();
      frames += out.frames.size();
      odometry += out.odometry.size();
      path += (sim.ground_truth().translation() - previous.translation()).norm();
      previous = sim.ground_truth();
      benchmark::DoNotOptimize(out);
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    state.counters["wall_s"] = wall;
    state.counters["realtime_factor"] = 600.0 / wall;
    state.counters["scans"] = static_cast<double>(scans);
    state.counters["frames"] = static_cast<double>(frames);
    state.counters["odometry"] = static_cast<double>(odometry);
    state.counters["collisions"] = sim.collision_count();
    state.counters["path_m"] = path;
  }
}
BENCHMARK(BM_Mission10Minutes)->Arg(1)->Arg(0)->Iterations(1)->Unit(benchmark::kSecond);

void BM_LaserScan(benchmark::State& state) {
  const World world = load_world();
  auto laser = Laser::create(LaserOptions{});
  std::mt19937_64 rng(7);
  const Pose2 pose{3.0, 0.0, -0.6};  // open lab
  for (auto _ : state) benchmark::DoNotOptimize(laser->scan(world, pose, Time(0), rng));
}
BENCHMARK(BM_LaserScan)->Unit(benchmark::kMicrosecond);

void BM_RgbdFrame(benchmark::State& state) {
  const World world = load_world();
  auto camera = Camera::create(CameraOptions{});
  RgbdImage image;
  const Pose2 pose{3.0, 0.0, -0.6};
  std::uint64_t key = 0;
  for (auto _ : state) {
    camera->render(world, pose, ++key, image);
    benchmark::DoNotOptimize(image.rgb.data);
  }
}
BENCHMARK(BM_RgbdFrame)->Unit(benchmark::kMicrosecond);

void BM_PhysicsOnly(benchmark::State& state) {
  Simulation sim = make_simulation();
  double t = 0.0;
  sim.command({0.0, 0.5});
  for (auto _ : state) {
    t += 0.1;
    sim.command({0.0, 0.5});
    benchmark::DoNotOptimize(sim.advance_to(Time::from_seconds(t), {false, false, false}));
  }
  state.SetLabel("per 0.1 s of sim time (20 physics steps)");
}
BENCHMARK(BM_PhysicsOnly)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
