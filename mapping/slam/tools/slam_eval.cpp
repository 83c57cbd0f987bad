#include "slam_eval.hpp"

#include <charconv>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <vantage/base/yaml_reader.hpp>
#include <vantage/grid/image_io.hpp>
#include <vantage/grid/map_io.hpp>
#include <vantage/slam/carmen_log.hpp>
#include <vantage/slam/relations.hpp>
#include <vantage/slam/slam_filter.hpp>

#include <sys/resource.h>
#include <time.h>

namespace vantage::slam {
namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

constexpr std::string_view kUsage =
    "usage: slam-eval --log FILE --relations FILE [--particles N] [--seed S] [--out DIR]\n"
    "                 [--json FILE] [--config YAML]\n"
    "                 [--odometry auto|uncorrected|preceding-odom|laser-line]\n"
    "                 [--time-offset S] [--tolerance S] [--max-scans N]\n";

struct Args {
  std::filesystem::path log;
  std::filesystem::path relations;
  std::optional<long long> particles;
  std::optional<long long> seed;
  std::filesystem::path out_dir = "slam_eval";
  std::optional<std::filesystem::path> json;
  std::optional<std::filesystem::path> config;
  std::string odometry = "auto";
  std::optional<double> time_offset;
  double tolerance = 0.006;
  std::optional<long long> max_scans;
  bool help = false;
};

template <typename T>
std::optional<T> parse_number(std::string_view s) {
  T v{};
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

std::optional<std::string> parse_args(int argc, char** argv, Args& a) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      a.help = true;
      return std::nullopt;
    }
    if (i + 1 >= argc) return fmt::format("{} needs a value", flag);
    const std::string_view value = argv[++i];
    const auto integer = [&](std::optional<long long>& field, long long lo,
                             long long hi) -> std::optional<std::string> {
      const auto v = parse_number<long long>(value);
      if (!v || *v < lo || *v > hi) {
        return fmt::format("{} must be an integer in [{}, {}], got '{}'", flag, lo, hi, value);
      }
      field = *v;
      return std::nullopt;
    };
    const auto real = [&](double& field) -> std::optional<std::string> {
      const auto v = parse_number<double>(value);
      if (!v || !std::isfinite(*v))
        return fmt::format("{} must be a number, got '{}'", flag, value);
      field = *v;
      return std::nullopt;
    };
    std::optional<std::string> problem;
    if (flag == "--log") {
      a.log = value;
    } else if (flag == "--relations") {
      a.relations = value;
    } else if (flag == "--particles") {
      problem = integer(a.particles, 1, 100000);
    } else if (flag == "--seed") {
      problem = integer(a.seed, 0, std::numeric_limits<long long>::max());
    } else if (flag == "--out") {
      a.out_dir = value;
    } else if (flag == "--json") {
      a.json = std::filesystem::path(value);
    } else if (flag == "--config") {
      a.config = std::filesystem::path(value);
    } else if (flag == "--odometry") {
      a.odometry = value;
      if (a.odometry != "auto" && a.odometry != "uncorrected" && a.odometry != "preceding-odom" &&
          a.odometry != "laser-line") {
        problem = fmt::format(
            "--odometry must be auto, uncorrected, preceding-odom or laser-line, got '{}'", value);
      }
    } else if (flag == "--time-offset") {
      double v = 0.0;
      problem = real(v);
      a.time_offset = v;
    } else if (flag == "--tolerance") {
      problem = real(a.tolerance);
      if (!problem && !(a.tolerance > 0.0)) problem = "--tolerance must be positive";
    } else if (flag == "--max-scans") {
      problem = integer(a.max_scans, 1, std::numeric_limits<long long>::max());
    } else {
      return fmt::format("unknown argument '{}'", flag);
    }
    if (problem) return problem;
  }
  if (a.log.empty()) return std::string("--log FILE is required");
  if (a.relations.empty()) return std::string("--relations FILE is required");
  return std::nullopt;
}

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

// A field of /proc/self/status in MB ("VmRSS:", "VmHWM:"), 0 when absent.
double status_mb(std::string_view field) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.starts_with(field)) return std::stod(line.substr(field.size())) / 1024.0;  // kB
  }
  return 0.0;
}

double current_rss_mb() { return status_mb("VmRSS:"); }

// The peak of this program's resident memory. VmHWM starts afresh at exec, where getrusage's
// ru_maxrss would keep the peak of the process that exec'd this one (`vantage slam-eval`).
double peak_rss_mb() {
  if (const double hwm = status_mb("VmHWM:"); hwm > 0.0) return hwm;
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

std::string json_metrics(const RelationsReport& r) {
  return fmt::format(
      "\"relations_used\": {}, \"trans_error_mean_m\": {:.6f}, \"trans_error_std_m\": {:.6f}, "
      "\"rot_error_mean_deg\": {:.6f}, \"rot_error_std_deg\": {:.6f}",
      r.relations_used, r.trans_mean, r.trans_std, r.rot_mean_deg, r.rot_std_deg);
}

std::string line_metrics(std::string_view name, const RelationsReport& r) {
  return fmt::format("{:<28} {:>5} {:>9.4f} {:>9.4f} {:>9.4f} {:>9.3f} {:>9.3f}\n", name,
                     r.relations_used, r.trans_mean, r.trans_std, r.trans_max, r.rot_mean_deg,
                     r.rot_std_deg);
}

// The map for a look: black occupied (>= 50), white free, grey unknown.
Result<void, grid::ImageIoError> write_map_png(const grid::OccupancyGrid& grid,
                                               const std::filesystem::path& path) {
  const grid::GridGeometry& g = grid.geometry;
  grid::GreyImage img(g.width, g.height);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const std::int8_t v = grid.at({x, y});
      img.at(x, g.height - 1 - y) = v < 0 ? 205 : (v >= 50 ? 0 : 254);
    }
  }
  return grid::write_png(img, path);
}

int run(const Args& a, std::ostream& out, std::ostream& err) {
  // Resident memory before anything is read: the process's libraries.
  const double rss_at_start = current_rss_mb();
  SlamOptions options;
  if (a.config) {
    auto doc = load_yaml_file(*a.config);
    if (!doc) {
      fmt::print(err, "slam-eval: {}\n", doc.error().message);
      return kExitFailure;
    }
    auto map = YamlMap::from(*doc, a.config->string());
    if (!map) {
      fmt::print(err, "slam-eval: {}\n", map.error().message);
      return kExitFailure;
    }
    auto read = slam_options_from_yaml(*map);
    if (!read) {
      fmt::print(err, "slam-eval: {}\n", read.error().message);
      return kExitFailure;
    }
    options = *read;
  }
  if (a.particles) options.particles = static_cast<int>(*a.particles);
  if (a.seed) options.seed = static_cast<std::uint64_t>(*a.seed);

  auto log = read_carmen_log(a.log);
  if (!log) {
    fmt::print(err, "slam-eval: {}\n", log.error().message);
    return kExitFailure;
  }
  OdometrySource source = OdometrySource::kLaserLine;
  std::string odometry = a.odometry;
  if (odometry == "auto") odometry = written_by_gmapping(*log) ? "uncorrected" : "laser-line";
  if (odometry == "uncorrected") source = OdometrySource::kUncorrected;
  if (odometry == "preceding-odom") source = OdometrySource::kPrecedingOdom;
  auto scans = carmen_scans(*log, source);
  if (!scans) {
    fmt::print(err, "slam-eval: {}: {}\n", a.log.string(), scans.error().message);
    return kExitFailure;
  }
  if (scans->empty()) {
    fmt::print(err, "slam-eval: {}: the log has no FLASER or ROBOTLASER1 lines\n", a.log.string());
    return kExitFailure;
  }
  auto relations = read_relations(a.relations);
  if (!relations) {
    fmt::print(err, "slam-eval: {}\n", relations.error().message);
    return kExitFailure;
  }

  auto filter = SlamFilter::create(options);
  if (!filter) {
    fmt::print(err, "slam-eval: {}\n", filter.error().message);
    return kExitFailure;
  }
  const std::size_t n_scans =
      a.max_scans ? std::min(scans->size(), static_cast<std::size_t>(*a.max_scans)) : scans->size();
  double processing_ms = 0.0;
  double processing_cpu_ms = 0.0;
  for (std::size_t i = 0; i < n_scans; ++i) {
    const CarmenScan& s = (*scans)[i];
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_ms();
    auto step = filter->process(s.odometry, s.scan, s.laser_mount);
    const double c1 = thread_cpu_ms();
    const auto t1 = std::chrono::steady_clock::now();
    if (!step) {
      fmt::print(err, "slam-eval: {}:{}: {}\n", a.log.string(), s.line, step.error().message);
      return kExitFailure;
    }
    if (step->processed) {
      processing_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
      processing_cpu_ms += c1 - c0;
    }
  }
  const double processed = static_cast<double>(filter->processed_scans());
  const double ms_per_scan = processing_ms / processed;
  const double cpu_ms_per_scan = processing_cpu_ms / processed;

  const std::vector<TrajectoryPoint> trajectory = filter->trajectory();
  std::vector<TimedPose> estimated, log_poses, odometry_poses;
  for (const TrajectoryPoint& p : trajectory) {
    const CarmenScan& s = (*scans)[p.input_index];
    estimated.push_back({s.timestamp, p.pose});
    log_poses.push_back({s.timestamp, s.log_pose});
    odometry_poses.push_back({s.timestamp, s.odometry});
  }
  RelationsOptions ro;
  ro.tolerance = a.tolerance;
  ro.time_offset = a.time_offset;
  if (!ro.time_offset) {
    std::vector<double> times;
    for (const CarmenScan& s : *scans) times.push_back(s.timestamp);
    ro.time_offset = estimate_time_offset(*relations, times, a.tolerance);
    if (!ro.time_offset) {
      fmt::print(err,
                 "slam-eval: no scan of {} lies within {} s of a relation time in {} for any "
                 "offset; pass --time-offset\n",
                 a.log.string(), a.tolerance, a.relations.string());
      return kExitFailure;
    }
  }
  std::error_code ec;
  std::filesystem::create_directories(a.out_dir, ec);
  if (ec) {
    fmt::print(err, "slam-eval: cannot create {}: {}\n", a.out_dir.string(), ec.message());
    return kExitFailure;
  }
  {
    std::ofstream t(a.out_dir / "trajectory.txt");
    t << "# timestamp x y yaw (robot in map, best particle, processed scans)\n";
    for (const TimedPose& p : estimated) {
      t << fmt::format("{:.6f} {:.6f} {:.6f} {:.6f}\n", p.timestamp, p.pose.x, p.pose.y,
                       p.pose.yaw);
    }
    if (!t) {
      fmt::print(err, "slam-eval: cannot write {}\n", (a.out_dir / "trajectory.txt").string());
      return kExitFailure;
    }
  }
  const grid::OccupancyGrid map = filter->occupancy_grid();
  if (auto saved = grid::save_map(map, a.out_dir / "map"); !saved) {
    fmt::print(err, "slam-eval: {}\n", saved.error().message);
    return kExitFailure;
  }
  if (auto png = write_map_png(map, a.out_dir / "map.png"); !png) {
    fmt::print(err, "slam-eval: {}\n", png.error().message);
    return kExitFailure;
  }

  // A run too short to hold a relation is reported with zero relations, not as a failure.
  const auto score = [&](const std::vector<TimedPose>& trajectory) {
    auto r = evaluate_relations(*relations, trajectory, ro);
    if (r) return *r;
    RelationsReport none;
    none.relations_total = relations->size();
    none.time_offset = *ro.time_offset;
    return none;
  };
  const RelationsReport ours = score(estimated);
  const RelationsReport theirs = score(log_poses);
  const RelationsReport odo = score(odometry_poses);
  if (ours.relations_used == 0) {
    fmt::print(err,
               "slam-eval: warning: none of the {} relations has both ends within {} s of a "
               "processed scan (time offset {:.6f} s)\n",
               relations->size(), a.tolerance, *ro.time_offset);
  }

  const double rss = peak_rss_mb();
  fmt::print(out, "log {}: {} scans read, {} processed, odometry '{}'\n", a.log.string(), n_scans,
             filter->processed_scans(), odometry);
  fmt::print(out, "filter: {} particles, seed {}, {} resamplings\n", options.particles,
             options.seed, filter->resamplings());
  fmt::print(out, "relations {}: {} total, time offset {:.6f} s, tolerance {} s\n",
             a.relations.string(), relations->size(), ours.time_offset, a.tolerance);
  fmt::print(out, "{:<28} {:>5} {:>9} {:>9} {:>9} {:>9} {:>9}\n", "trajectory", "used", "trans [m]",
             "std", "max", "rot [deg]", "std");
  out << line_metrics("slam (best particle)", ours);
  out << line_metrics("log laser-line poses", theirs);
  out << line_metrics("odometry", odo);
  fmt::print(out,
             "time per processed scan {:.2f} ms ({:.2f} ms of CPU), peak RSS {:.1f} MB ({:.1f} MB "
             "at start)\n",
             ms_per_scan, cpu_ms_per_scan, rss, rss_at_start);
  fmt::print(out, "wrote {}/trajectory.txt, map.pgm, map.yaml, map.png\n", a.out_dir.string());

  if (a.json) {
    std::ofstream j(*a.json);
    j << fmt::format(
        "{{{}, \"scans_processed\": {}, \"ms_per_scan\": {:.3f}, \"peak_rss_mb\": {:.1f}, "
        "\"cpu_ms_per_scan\": {:.3f}, \"rss_at_start_mb\": {:.1f}, "
        "\"scans_read\": {}, \"relations_total\": {}, \"time_offset_s\": {:.6f}, "
        "\"particles\": {}, \"seed\": {}, \"resamplings\": {}, \"odometry\": \"{}\", "
        "\"log_poses\": {{{}}}, \"odometry_only\": {{{}}}}}\n",
        json_metrics(ours), filter->processed_scans(), ms_per_scan, rss, cpu_ms_per_scan,
        rss_at_start, n_scans, relations->size(), ours.time_offset, options.particles, options.seed,
        filter->resamplings(), odometry, json_metrics(theirs), json_metrics(odo));
    if (!j) {
      fmt::print(err, "slam-eval: cannot write {}\n", a.json->string());
      return kExitFailure;
    }
  }
  return kExitOk;
}

}  // namespace

int slam_eval_main(int argc, char** argv, std::ostream& out, std::ostream& err) {
  Args args;
  if (auto problem = parse_args(argc, argv, args)) {
    fmt::print(err, "slam-eval: {}\n{}", *problem, kUsage);
    return kExitUsage;
  }
  if (args.help) {
    out << kUsage;
    return kExitOk;
  }
  try {
    return run(args, out, err);
  } catch (const std::exception& e) {
    fmt::print(err, "slam-eval: {}\n", e.what());
    return kExitFailure;
  }
}

int slam_eval_main(int argc, char** argv) {
  return slam_eval_main(argc, argv, std::cout, std::cerr);
}

int slam_eval_main(const std::vector<std::string>& args) {
  std::vector<std::string> storage;
  storage.reserve(args.size() + 1);
  storage.emplace_back("slam-eval");
  storage.insert(storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  return slam_eval_main(static_cast<int>(storage.size()), argv.data(), std::cout, std::cerr);
}

}  // namespace vantage::slam
