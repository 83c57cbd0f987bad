// SLAM in simulation (issue 4): the simulated robot (vantage::sim, UTM-30LX model, odometry with
// random-walk drift) drives a route of closed loops through a shipped world, steered by the
// planner's Navigator on the ground-truth map; its scans and odometry (interpolated at each
// scan's stamp, as a TF lookup would) feed the SLAM filter with gmapping's defaults. Scored
// against the simulator's ground truth with the relative-relations metric of Kummerle et al.
// 2009 on two kinds of relations:
//   consecutive  every pair of successive processed scans (about linearUpdate apart),
//   loop         pairs of processed scans that are at most 2 m apart in truth but more than
//                20 m apart along the route (the loop closures),
// and with the same relations for the odometry alone. Also reported: the absolute trajectory
// error (the map frame is the odom frame at the first scan, i.e. the start pose in the world),
// the share of the map's occupied cells within 0.1 m of a true surface (a map that failed to
// close a loop has doubled walls off the truth), the time per processed scan and collisions.
// The map (map.pgm + map.yaml, map.png) and both trajectories are written into
// build/slam_sim/<world>_<drift>x_seed<seed>/ for a look.
//
//   vantage_bench_slam_sim                              # intel_lab and aces, about 2 min each
//   vantage_bench_slam_sim --benchmark_filter='SimSlam/world:0'

#include <chrono>
#include <cmath>
#include <ctime>
#include <deque>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <vantage/grid/image_io.hpp>
#include <vantage/grid/map_io.hpp>
#include <vantage/planner/navigator.hpp>
#include <vantage/sim/simulation.hpp>
#include <vantage/sim/world.hpp>
#include <vantage/slam/relations.hpp>
#include <vantage/slam/slam_filter.hpp>

namespace vantage {
namespace {

struct RouteSpec {
  const char* world;
  std::vector<Eigen::Vector2d> waypoints;  ///< world frame, visited in order after the start
};

// Waypoints at corridor centres (at least 0.75 m from any wall); the Navigator plans the way
// between them. intel_lab: twice round the ring corridor anticlockwise, then once clockwise.
// aces: the four blocks of the corridor grid, each loop closing at the central rotunda.
const std::vector<RouteSpec>& routes() {
  static const std::vector<RouteSpec> r = {
      {"intel_lab",
       {{28.88, 29.73}, {23.08, 29.62}, {14.62, 27.58}, {13.58, 21.38}, {16.03, 10.03},
        {23.78, 11.08}, {28.53, 12.03}, {30.83, 20.93}, {28.88, 29.73}, {23.08, 29.62},
        {14.62, 27.58}, {13.58, 21.38}, {16.03, 10.03}, {23.78, 11.08}, {28.53, 12.03},
        {30.83, 20.93}, {28.88, 29.73}, {30.83, 20.93}, {28.53, 12.03}, {23.78, 11.08},
        {16.03, 10.03}, {13.58, 21.38}, {14.62, 27.58}, {23.08, 29.62}, {28.88, 29.73}}},
      {"aces",
       {{47.43, 29.68},
        {48.78, 51.03},
        {29.48, 49.68},
        {29.03, 31.03},
        {9.03, 31.03},
        {9.78, 50.58},
        {29.48, 49.68},
        {29.03, 31.03},
        {28.12, 7.48},
        {9.47, 7.62},
        {9.03, 31.03},
        {29.03, 31.03},
        {28.12, 7.48},
        {47.12, 6.73},
        {47.43, 29.68},
        {29.03, 31.03}}},
  };
  return r;
}

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

Pose2 interpolate(const sim::OdometrySample& a, const sim::OdometrySample& b, Time t) {
  const double span = to_seconds(b.stamp - a.stamp);
  const double f = span > 0.0 ? to_seconds(t - a.stamp) / span : 0.0;
  return {a.pose.x + f * (b.pose.x - a.pose.x), a.pose.y + f * (b.pose.y - a.pose.y),
          normalize_angle(a.pose.yaw + f * angle_diff(b.pose.yaw, a.pose.yaw))};
}

// The world map with the objects' footprints drawn in, for the Navigator (which otherwise
// would plan through objects it cannot see in the map).
grid::OccupancyGrid navigation_map(const sim::World& world, double body_height) {
  grid::OccupancyGrid map = world.map();
  const grid::GridGeometry& g = map.geometry;
  for (const sim::SimObject& o : world.objects()) {
    if (o.z >= body_height) continue;
    const double r = o.bounding_radius();
    const grid::CellIndex lo = g.cell_at(o.pose.translation() - Eigen::Vector2d(r, r));
    const grid::CellIndex hi = g.cell_at(o.pose.translation() + Eigen::Vector2d(r, r));
    for (int y = std::max(lo.y, 0); y <= std::min(hi.y, g.height - 1); ++y) {
      for (int x = std::max(lo.x, 0); x <= std::min(hi.x, g.width - 1); ++x) {
        if (o.footprint_distance(g.center({x, y})) <= 0.5 * g.resolution) {
          map.at({x, y}) = grid::kOccupied;
        }
      }
    }
  }
  return map;
}

struct Processed {
  Time stamp;
  Pose2 truth;             ///< world <- base_link
  Pose2 odom;              ///< odom <- base_link
  double travelled = 0.0;  ///< metres along the true route since the start
};

struct RunResult {
  std::vector<Processed> processed;  ///< per filter input that was processed
  std::vector<slam::TrajectoryPoint> trajectory;
  grid::OccupancyGrid map;
  Pose2 start;
  double route_m = 0.0;
  double sim_s = 0.0;
  double filter_wall_ms = 0.0;
  double filter_cpu_ms = 0.0;
  int collisions = 0;
  int goals_failed = 0;
  std::vector<std::string> goal_log;  ///< per waypoint: reached or why not
  std::size_t resamplings = 0;
};

std::optional<RunResult> run_route(const RouteSpec& route, const slam::SlamOptions& slam_options,
                                   double drift, std::uint64_t seed, std::string& error) {
  auto world =
      sim::World::load(std::filesystem::path(VANTAGE_SOURCE_DIR) / "config/worlds" / route.world);
  if (!world) {
    error = world.error().message;
    return std::nullopt;
  }
  sim::SimulationOptions so;
  so.seed = seed;
  so.odometry.linear_noise *= drift;
  so.odometry.angular_noise *= drift;
  so.odometry.angular_per_linear_noise *= drift;
  const grid::OccupancyGrid nav_map = navigation_map(*world, so.drive.body_height);
  auto sim = sim::Simulation::create(std::move(*world), so);
  if (!sim) {
    error = sim.error().message;
    return std::nullopt;
  }
  auto filter = slam::SlamFilter::create(slam_options);
  planner::NavigatorOptions no;
  no.follower.max_linear = 0.5;
  auto nav = planner::Navigator::create(no);
  if (!filter || !nav) {
    error = "invalid filter or navigator options";
    return std::nullopt;
  }

  RunResult out;
  out.start = sim->start_pose();
  const Pose2 laser_mount = so.laser.mount.planar();
  Time now{0};
  const Duration dt = std::chrono::milliseconds(50);
  nav->update_map(nav_map, now);
  std::size_t next_goal = 0;
  bool goal_set = false;
  std::deque<sim::OdometrySample> odometry;
  std::deque<sim::ScanSample> scans;
  std::optional<PlanarScan> latest_scan;
  Pose2 previous_truth = sim->ground_truth();
  const Time limit = Time::from_seconds(3600.0);
  while (next_goal < route.waypoints.size() && now < limit) {
    now += dt;
    sim::StepOutput step = sim->advance_to(now, {.odometry = true, .laser = true, .camera = false});
    for (auto& o : step.odometry) odometry.push_back(std::move(o));
    for (auto& s : step.scans) scans.push_back(std::move(s));
    out.collisions += static_cast<int>(step.collisions.size());
    // Scans whose stamp the odometry has passed, with the odometry interpolated there.
    while (!scans.empty() && odometry.size() >= 2 &&
           odometry.back().stamp >= scans.front().scan.stamp) {
      sim::ScanSample s = std::move(scans.front());
      scans.pop_front();
      while (odometry.size() > 2 && odometry[1].stamp <= s.scan.stamp) odometry.pop_front();
      const Pose2 odom = s.scan.stamp <= odometry.front().stamp
                             ? odometry.front().pose
                             : interpolate(odometry[0], odometry[1], s.scan.stamp);
      out.route_m += (s.ground_truth.translation() - previous_truth.translation()).norm();
      previous_truth = s.ground_truth;
      const double w0 = thread_cpu_ms();
      const auto t0 = std::chrono::steady_clock::now();
      auto result = filter->process(odom, s.scan, laser_mount);
      const auto t1 = std::chrono::steady_clock::now();
      const double w1 = thread_cpu_ms();
      if (!result) {
        error = result.error().message;
        return std::nullopt;
      }
      out.processed.push_back({s.scan.stamp, s.ground_truth, odom, out.route_m});
      if (result->processed) {
        out.filter_wall_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
        out.filter_cpu_ms += w1 - w0;
      }
      latest_scan = std::move(s.scan);
    }
    if (!latest_scan) continue;
    const Pose2 truth = sim->ground_truth();
    if (!goal_set) {
      if (nav->set_goal(route.waypoints[next_goal], truth, now) ==
          planner::NavigationState::kFailed) {
        out.goal_log.push_back(fmt::format("{:.1f} s: goal {} ({:.2f}, {:.2f}) failed: {}",
                                           now.seconds(), next_goal, route.waypoints[next_goal].x(),
                                           route.waypoints[next_goal].y(), nav->failure()));
        ++out.goals_failed;
        ++next_goal;
        continue;
      }
      goal_set = true;
    }
    const planner::NavigatorOutput cmd = nav->step(now, truth, &*latest_scan, laser_mount);
    if (cmd.state == planner::NavigationState::kSucceeded ||
        cmd.state == planner::NavigationState::kFailed) {
      const bool ok = cmd.state == planner::NavigationState::kSucceeded;
      if (!ok) ++out.goals_failed;
      out.goal_log.push_back(
          fmt::format("{:.1f} s: goal {} ({:.2f}, {:.2f}) {}{} at ({:.2f}, {:.2f})", now.seconds(),
                      next_goal, route.waypoints[next_goal].x(), route.waypoints[next_goal].y(),
                      ok ? "reached" : "failed: ", ok ? "" : nav->failure(), truth.x, truth.y));
      ++next_goal;
      goal_set = false;
    }
    sim->command({cmd.cmd.linear, cmd.cmd.angular});
  }
  out.sim_s = now.seconds();
  out.trajectory = filter->trajectory();
  out.map = filter->occupancy_grid();
  out.resamplings = filter->resamplings();
  return out;
}

struct Scores {
  slam::RelationsReport all, consecutive, loop, odom_all;
  double ate_rmse_m = 0.0;
  double wall_precision = 0.0;
};

slam::RelationsReport score(const std::vector<slam::Relation>& relations,
                            const std::vector<slam::TimedPose>& trajectory) {
  slam::RelationsOptions ro;
  ro.time_offset = 0.0;
  ro.tolerance = 1e-4;
  auto r = slam::evaluate_relations(relations, trajectory, ro);
  return r ? *r : slam::RelationsReport{};
}

Scores evaluate(const RunResult& run, const sim::World& world) {
  std::vector<slam::TimedPose> estimate, odometry;
  std::vector<const Processed*> truth;
  for (const slam::TrajectoryPoint& p : run.trajectory) {
    const Processed& input = run.processed[p.input_index];
    estimate.push_back({input.stamp.seconds(), p.pose});
    odometry.push_back({input.stamp.seconds(), input.odom});
    truth.push_back(&input);
  }
  std::vector<slam::Relation> consecutive, loop;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (i + 1 < truth.size()) {
      consecutive.push_back({truth[i]->stamp.seconds(), truth[i + 1]->stamp.seconds(),
                             relative(truth[i]->truth, truth[i + 1]->truth), 0});
    }
    for (std::size_t j = i + 1; j < truth.size(); ++j) {
      const double apart = (truth[i]->truth.translation() - truth[j]->truth.translation()).norm();
      if (apart <= 2.0 && truth[j]->travelled - truth[i]->travelled > 20.0) {
        loop.push_back({truth[i]->stamp.seconds(), truth[j]->stamp.seconds(),
                        relative(truth[i]->truth, truth[j]->truth), 0});
      }
    }
  }
  std::vector<slam::Relation> all = consecutive;
  all.insert(all.end(), loop.begin(), loop.end());
  Scores s;
  s.all = score(all, estimate);
  s.consecutive = score(consecutive, estimate);
  s.loop = score(loop, estimate);
  s.odom_all = score(all, odometry);

  // The map frame is the odom frame at the first scan: the start pose in the world.
  double sq = 0.0;
  for (std::size_t i = 0; i < estimate.size(); ++i) {
    sq += ((run.start * estimate[i].pose).translation() - truth[i]->truth.translation())
              .squaredNorm();
  }
  s.ate_rmse_m = estimate.empty() ? 0.0 : std::sqrt(sq / static_cast<double>(estimate.size()));

  // Occupied map cells near a true surface: a wall cell of the world map or an object.
  const grid::GridGeometry& g = run.map.geometry;
  const grid::GridGeometry& wg = world.geometry();
  const int reach = static_cast<int>(std::ceil(0.1 / wg.resolution));
  std::size_t occupied = 0, near = 0;
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      if (run.map.at({x, y}) != grid::kOccupied) continue;
      ++occupied;
      const Eigen::Vector2d p = run.start.transform(g.center({x, y}));
      const grid::CellIndex c = wg.cell_at(p);
      bool found = false;
      for (int dy = -reach; dy <= reach && !found; ++dy) {
        for (int dx = -reach; dx <= reach && !found; ++dx) {
          const grid::CellIndex n{c.x + dx, c.y + dy};
          found = wg.contains(n) && world.map().at(n) != grid::kFree;
        }
      }
      for (const sim::SimObject& o : world.objects()) {
        if (found) break;
        found = o.footprint_distance(p) <= 0.1 + 0.5 * wg.resolution;
      }
      if (found) ++near;
    }
  }
  s.wall_precision = occupied ? static_cast<double>(near) / static_cast<double>(occupied) : 0.0;
  return s;
}

void write_outputs(const RunResult& run, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  (void)grid::save_map(run.map, dir / "map");
  const grid::GridGeometry& g = run.map.geometry;
  if (g.width > 0 && g.height > 0) {
    grid::GreyImage img(g.width, g.height);
    for (int y = 0; y < g.height; ++y) {
      for (int x = 0; x < g.width; ++x) {
        const std::int8_t v = run.map.at({x, y});
        img.at(x, g.height - 1 - y) = v < 0 ? 205 : (v >= 50 ? 0 : 254);
      }
    }
    (void)grid::write_png(img, dir / "map.png");
  }
  std::ofstream r(dir / "route.txt");
  for (const std::string& line : run.goal_log) r << line << "\n";
  std::ofstream t(dir / "trajectory.txt");
  t << "# stamp  slam x y yaw (map)  truth x y yaw (world)  odometry x y yaw (odom)\n";
  for (const slam::TrajectoryPoint& p : run.trajectory) {
    const Processed& in = run.processed[p.input_index];
    t << fmt::format("{:.3f} {:.4f} {:.4f} {:.4f} {:.4f} {:.4f} {:.4f} {:.4f} {:.4f} {:.4f}\n",
                     in.stamp.seconds(), p.pose.x, p.pose.y, p.pose.yaw, in.truth.x, in.truth.y,
                     in.truth.yaw, in.odom.x, in.odom.y, in.odom.yaw);
  }
}

// Args: world (0 intel_lab, 1 aces), particles, odometry drift (x the simulator's defaults),
// seed.
void BM_SimSlam(benchmark::State& state) {
  const RouteSpec& route = routes()[static_cast<std::size_t>(state.range(0))];
  slam::SlamOptions options;
  options.particles = static_cast<int>(state.range(1));
  const double drift = static_cast<double>(state.range(2));
  const auto seed = static_cast<std::uint64_t>(state.range(3));
  options.seed = seed;
  std::optional<RunResult> run;
  Scores scores;
  for (auto _ : state) {
    std::string error;
    run = run_route(route, options, drift, seed, error);
    if (!run) {
      state.SkipWithError(error.c_str());
      return;
    }
    auto world =
        sim::World::load(std::filesystem::path(VANTAGE_SOURCE_DIR) / "config/worlds" / route.world);
    scores = evaluate(*run, *world);
  }
  write_outputs(*run, std::filesystem::path(VANTAGE_BINARY_DIR) / "slam_sim" /
                          fmt::format("{}_{}x_seed{}", route.world, state.range(2), seed));
  const double processed = static_cast<double>(run->trajectory.size());
  state.counters["trans_m"] = scores.all.trans_mean;
  state.counters["trans_std_m"] = scores.all.trans_std;
  state.counters["rot_deg"] = scores.all.rot_mean_deg;
  state.counters["relations"] = static_cast<double>(scores.all.relations_used);
  state.counters["consec_trans_m"] = scores.consecutive.trans_mean;
  state.counters["loop_trans_m"] = scores.loop.trans_mean;
  state.counters["loop_trans_max_m"] = scores.loop.trans_max;
  state.counters["loops"] = static_cast<double>(scores.loop.relations_used);
  state.counters["odom_trans_m"] = scores.odom_all.trans_mean;
  state.counters["ate_m"] = scores.ate_rmse_m;
  state.counters["wall_precision"] = scores.wall_precision;
  state.counters["scans"] = processed;
  state.counters["ms_per_scan"] = run->filter_wall_ms / processed;
  state.counters["cpu_ms_per_scan"] = run->filter_cpu_ms / processed;
  state.counters["route_m"] = run->route_m;
  state.counters["sim_s"] = run->sim_s;
  state.counters["collisions"] = run->collisions;
  state.counters["goals_failed"] = run->goals_failed;
  state.counters["resamplings"] = static_cast<double>(run->resamplings);
}
BENCHMARK(BM_SimSlam)
    ->ArgNames({"world", "particles", "drift", "seed"})
    ->ArgsProduct({{0, 1}, {30}, {1, 3}, {1}})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace
}  // namespace vantage

BENCHMARK_MAIN();
