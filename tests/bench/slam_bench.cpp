// SLAM benchmarks on the Intel Research Lab log (tests/data/slam): the whole log with raw
// odometry (time per processed scan, relations error next to the log's own GMapping poses,
// peak memory), and the kernels the filter spends its time in.
//
//   vantage_bench_slam --benchmark_filter=IntelLog      # full runs, several seconds each
//   vantage_bench_slam --benchmark_filter='ScanMatch|Copy|Integrate|DepthToScan'

#include <chrono>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include <vantage/slam/carmen_log.hpp>
#include <vantage/slam/depth_to_scan.hpp>
#include <vantage/slam/relations.hpp>
#include <vantage/slam/slam_filter.hpp>

#include <sys/resource.h>

namespace vantage::slam {
namespace {

const std::string kData = std::string(VANTAGE_SOURCE_DIR) + "/tests/data/slam/";

const std::vector<CarmenScan>& intel_scans() {
  static const std::vector<CarmenScan> scans = [] {
    auto log = read_carmen_log(kData + "intel.gfs.log");
    if (!log) return std::vector<CarmenScan>{};
    auto s = carmen_scans(*log, OdometrySource::kUncorrected);
    return s ? *s : std::vector<CarmenScan>{};
  }();
  return scans;
}

const std::vector<Relation>& intel_relations() {
  static const std::vector<Relation> relations = [] {
    auto r = read_relations(kData + "intel.relations");
    return r ? *r : std::vector<Relation>{};
  }();
  return relations;
}

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

double peak_rss_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

// The whole Intel log, raw odometry, gmapping's defaults; args: particles, proposal (0
// Gaussian, 1 scan matching), seed.
void BM_IntelLog(benchmark::State& state) {
  const auto& scans = intel_scans();
  const auto& relations = intel_relations();
  if (scans.empty() || relations.empty()) {
    state.SkipWithError("tests/data/slam/intel.gfs.log or intel.relations missing");
    return;
  }
  SlamOptions options;
  options.particles = static_cast<int>(state.range(0));
  options.proposal = state.range(1) == 0 ? Proposal::kGaussian : Proposal::kScanMatch;
  options.seed = static_cast<std::uint64_t>(state.range(2));
  double wall_ms = 0.0, cpu_ms = 0.0;
  std::size_t processed = 0;
  RelationsReport ours, theirs;
  for (auto _ : state) {
    auto filter = SlamFilter::create(options);
    for (const CarmenScan& s : scans) {
      const auto w0 = std::chrono::steady_clock::now();
      const double c0 = thread_cpu_ms();
      auto step = filter->process(s.odometry, s.scan, s.laser_mount);
      const double c1 = thread_cpu_ms();
      const auto w1 = std::chrono::steady_clock::now();
      if (step && step->processed) {
        wall_ms += std::chrono::duration<double, std::milli>(w1 - w0).count();
        cpu_ms += c1 - c0;
      }
    }
    processed = filter->processed_scans();
    std::vector<TimedPose> estimated, reference;
    for (const TrajectoryPoint& p : filter->trajectory()) {
      estimated.push_back({scans[p.input_index].timestamp, p.pose});
      reference.push_back({scans[p.input_index].timestamp, scans[p.input_index].log_pose});
    }
    std::vector<double> times;
    for (const CarmenScan& s : scans) times.push_back(s.timestamp);
    RelationsOptions ro;
    ro.time_offset = estimate_time_offset(relations, times, ro.tolerance);
    auto a = evaluate_relations(relations, estimated, ro);
    auto b = evaluate_relations(relations, reference, ro);
    if (!a || !b) {
      state.SkipWithError("relations evaluation failed");
      return;
    }
    ours = *a;
    theirs = *b;
  }
  const double n = static_cast<double>(processed) * static_cast<double>(state.iterations());
  state.counters["ms_per_scan"] = wall_ms / n;
  state.counters["cpu_ms_per_scan"] = cpu_ms / n;
  state.counters["scans"] = static_cast<double>(processed);
  state.counters["relations"] = static_cast<double>(ours.relations_used);
  state.counters["trans_m"] = ours.trans_mean;
  state.counters["trans_std_m"] = ours.trans_std;
  state.counters["rot_deg"] = ours.rot_mean_deg;
  state.counters["gmapping_trans_m"] = theirs.trans_mean;
  state.counters["gmapping_trans_std_m"] = theirs.trans_std;
  state.counters["gmapping_rot_deg"] = theirs.rot_mean_deg;
  state.counters["trans_ratio"] = ours.trans_mean / theirs.trans_mean;
  state.counters["peak_rss_mb"] = peak_rss_mb();
}
BENCHMARK(BM_IntelLog)
    ->ArgNames({"particles", "scan_match", "seed"})
    ->ArgsProduct({{30}, {0, 1}, {0, 1, 2, 3, 4}})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

// A filter that has mapped the first `scans` Intel scans (for the kernel benchmarks).
struct IntelState {
  std::unique_ptr<SlamFilter> filter;
  PreparedScan next;
  Pose2 next_guess;
};

const IntelState& intel_state() {
  static const IntelState state = [] {
    IntelState s;
    const auto& scans = intel_scans();
    SlamOptions o;
    o.seed = 1;
    auto f = SlamFilter::create(o);
    constexpr std::size_t kPrefix = 300;
    for (std::size_t i = 0; i < kPrefix && i < scans.size(); ++i) {
      (void)f->process(scans[i].odometry, scans[i].scan, scans[i].laser_mount);
    }
    const CarmenScan& next = scans[kPrefix];
    PrepareOptions p;
    p.max_range = next.scan.range_max - 0.01;
    p.max_urange = p.max_range;
    s.next = prepare_scan(next.scan, next.laser_mount, p);
    s.next_guess = f->map_to_odom() * next.odometry;
    s.filter = std::make_unique<SlamFilter>(std::move(*f));
    return s;
  }();
  return state;
}

void BM_ScanMatchOptimize(benchmark::State& state) {
  const IntelState& s = intel_state();
  MatcherOptions m;
  const ScanMatcher matcher(m);
  const TileMap& map = s.filter->best_map();
  long evaluations = 0;
  for (auto _ : state) {
    auto match = matcher.optimize(map, s.next, s.next_guess);
    evaluations += match.evaluations;
    benchmark::DoNotOptimize(match);
  }
  state.counters["evaluations"] =
      static_cast<double>(evaluations) / static_cast<double>(state.iterations());
  state.counters["beams"] = static_cast<double>(s.next.match.size());
}
BENCHMARK(BM_ScanMatchOptimize)->Unit(benchmark::kMicrosecond);

void BM_ScanEvaluate(benchmark::State& state) {
  const IntelState& s = intel_state();
  const ScanMatcher matcher(MatcherOptions{});
  const TileMap& map = s.filter->best_map();
  for (auto _ : state) benchmark::DoNotOptimize(matcher.evaluate(map, s.next, s.next_guess));
  state.SetItemsProcessed(state.iterations() * static_cast<long>(s.next.match.size()));
}
BENCHMARK(BM_ScanEvaluate)->Unit(benchmark::kMicrosecond);

// Copying a particle's map copies only the block directory.
void BM_CopyParticleMap(benchmark::State& state) {
  const TileMap& map = intel_state().filter->best_map();
  for (auto _ : state) {
    TileMap copy = map;
    benchmark::DoNotOptimize(copy);
  }
  state.counters["map_kb"] = static_cast<double>(map.storage_bytes()) / 1024.0;
}
BENCHMARK(BM_CopyParticleMap)->Unit(benchmark::kMicrosecond);

// Integrating a scan into a fresh copy: every touched tile is unshared first.
void BM_IntegrateScanIntoCopy(benchmark::State& state) {
  const IntelState& s = intel_state();
  const TileMap& map = s.filter->best_map();
  for (auto _ : state) {
    TileMap copy = map;
    integrate_scan(copy, s.next, s.next_guess);
    benchmark::DoNotOptimize(copy);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(s.next.rays.size()));
}
BENCHMARK(BM_IntegrateScanIntoCopy)->Unit(benchmark::kMicrosecond);

void BM_DepthToScan(benchmark::State& state) {
  PinholeCamera cam = PinholeCamera::from_fov(640, 480, 1.0122, 0.7854);
  const cv::Mat depth(cam.height, cam.width, CV_16UC1, cv::Scalar(2500));
  DepthToScanOptions o;
  o.scan_height = static_cast<int>(state.range(0));
  auto converter = DepthToScan::create(o);
  for (auto _ : state) benchmark::DoNotOptimize(converter->convert(depth, cam, {}));
}
BENCHMARK(BM_DepthToScan)->Arg(1)->Arg(10)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace vantage::slam

BENCHMARK_MAIN();
