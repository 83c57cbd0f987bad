// vantage explore: the simulated exploration mission, as fast as the machine allows.

#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <functional>
#include <optional>
#include <thread>

#include <fmt/format.h>

#include <vantage/container.hpp>
#include <vantage/graph.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/convert/occupancy_grid.hpp>
#include <vantage/grid/map_io.hpp>
#include <vantage/logging.hpp>
#include <vantage/parameter_file.hpp>
#include <vantage/perception/convert/detection.hpp>
#include <vantage/sim/world.hpp>
#include <vantage/sim/world_catalog.hpp>
#include <vantage/tf/transform_buffer.hpp>
#include <vantage/tf/transform_listener.hpp>

#include "cli.hpp"
#include "mission_report.hpp"
#include <nav_msgs/msg/occupancy_grid.hpp>
#include <nav_msgs/msg/odometry.hpp>
#include <unistd.h>
#include <vantage_msgs/msg/collision.hpp>
#include <vantage_msgs/msg/exploration_decision.hpp>
#include <vantage_msgs/msg/exploration_status.hpp>
#include <vantage_msgs/msg/fused_objects.hpp>
#include <vantage_msgs/msg/panorama.hpp>
#include <vision_msgs/msg/detection3_d_array.hpp>

namespace vantage::cli {

namespace {

constexpr const char* kExploreHelp = R"(usage: vantage explore [options]

Runs the exploration mission on a simulated world, in simulated time as fast as the machine
allows: the robot explores, captures RGB-D panoramas where the planner chooses, detects
objects in them and fuses the detections into a 3D object map. At the end it writes the run's
folder (--out): summary.json (panoramas, path length, explored area, stop reason, objects
found against the world's ground truth), map.png (path, captures, objects), angle_grid.pgm/
.yaml (the flattened angle grid), objects.json, and what the components write there (SLAM's
map.pgm/.yaml, the panoramas, the 3D map map.ot).

  --world NAME|PATH     a world of config/worlds or a world folder (perch_office)
  --trial N             the world's object placement (1)
  --planner NAME        csqmi, frontier, teleop (a route over the world's own map),
                        nbv_lines, nbv_labels or nbv_combined (csqmi)
  --bins N              angular bins of the angle grid, 1 = a plain grid (4, as the seed)
  --detector NAME       sim, saliency or dnn (sim)
  --seed N              seed of the simulator, SLAM and the detector (1)
  --budget-s S          mission time budget in simulated seconds (900)
  --out DIR             the run's folder (runs/<world>_<planner>_t<trial>_s<seed>)
  --composition FILE    the composition to run (config/sim_robot.yaml; with --role,
                        config/robot_sim.yaml or config/base_station.yaml)
  --real-time-factor F  0 = as fast as possible (0); 1 = real time, to watch it live
                        (--role robot: 1 by default, and 0 is refused: the base station
                        must keep up)
  --dds                 also publish on DDS (ROS_DOMAIN_ID), to watch with vantage topic or
                        a ROS 2 tool; by default everything stays in the process
  --role ROLE           both (one process, the default), robot or base: one side of the
                        mission split across the robot and a base station over DDS
                        (ROS_DOMAIN_ID). Give both sides the same mission options. The robot
                        runs the simulator, SLAM, the angle grid, the capture and the navigator
                        and publishes /clock; the base runs the planner, the detector and the
                        fusion on that clock and writes the run's folder (--out). Each side
                        exits when the mission ends; the robot learns it from the base.
  --wait-s S            --role robot/base: how long to wait for the other side to appear (60),
                        and (base) how long the robot's clock may stay silent before the base
                        gives up (a cut link that lasts longer: 120)
  -p NODE.KEY:=VALUE    any other parameter of a component, by node name
  --log-level LEVEL     trace, debug, info, warn or error (info)
)";

// How long, in simulated time, the mission may outlast its budget before the tool stops it
// (a capture or a navigation in progress when the budget is spent is allowed to end).
constexpr double kBudgetSlackS = 120.0;

// The period of /clock from the robot's simulation, in simulated time: the base station's
// timers run on it (its planner ticks at 10 Hz), and at --real-time-factor 3 it is 60 messages
// a second on the link.
constexpr auto kLinkClockPeriod = std::chrono::milliseconds(50);

// The DDS participant lease of the two sides of a split mission: a radio link's cuts up to this
// long keep the robot and the base station matched.
constexpr double kLinkLeaseS = 30.0;

enum class Role { kBoth, kRobot, kBase };

Role parse_role(const std::string& text) {
  if (text == "both") return Role::kBoth;
  if (text == "robot") return Role::kRobot;
  if (text == "base") return Role::kBase;
  throw UsageError("--role takes both, robot or base, got '" + text + "'");
}

const char* default_composition(Role role) {
  switch (role) {
    case Role::kRobot: return "robot_sim.yaml";
    case Role::kBase: return "base_station.yaml";
    case Role::kBoth: break;
  }
  return "sim_robot.yaml";
}

std::filesystem::path config_dir() {
#ifdef VANTAGE_CONFIG_DIR
  return VANTAGE_CONFIG_DIR;
#else
  return "config";
#endif
}

// A value the command line gives one component of the composition.
struct Setting {
  std::string component_class;
  std::string parameter;
  ParameterValue value;
  std::string source;
};

bool has_class(const Composition& composition, const std::string& class_name) {
  for (const auto& spec : composition.components) {
    if (spec.class_name == class_name) return true;
  }
  return false;
}

bool has_node(const Composition& composition, const std::string& node) {
  for (const auto& spec : composition.components) {
    if (spec.name == node) return true;
  }
  return false;
}

void apply(Composition& composition, const Setting& s) {
  for (auto& spec : composition.components) {
    if (spec.class_name != s.component_class) continue;
    spec.parameters.push_back({s.parameter, s.value, s.source});
    return;
  }
  throw CommandError(fmt::format("{}: the composition has no {} component to take '{}'", s.source,
                                 s.component_class, s.parameter));
}

// "-p slam.particles:=30": the component whose node name is `slam`. With a split mission the
// same options go to both sides: a node of the other side's composition (`other`) is left to it.
void apply_node_parameter(Composition& composition, const std::string& text,
                          const Composition* other = nullptr) {
  const auto assign = text.find(":=");
  const auto dot = text.find('.');
  if (assign == std::string::npos || dot == std::string::npos || dot > assign) {
    throw UsageError("-p takes NODE.KEY:=VALUE, got '" + text + "'");
  }
  const std::string node = text.substr(0, dot);
  const std::string key = text.substr(dot + 1, assign - dot - 1);
  auto value = parse_parameter_text(text.substr(assign + 2));
  if (!value) throw UsageError("-p " + text + ": " + value.error().message);
  for (auto& spec : composition.components) {
    if (spec.name != node) continue;
    spec.parameters.push_back({key, *value, "command line -p " + text});
    return;
  }
  if (other != nullptr && has_node(*other, node)) return;
  throw UsageError("-p " + text + ": the composition has no component named '" + node + "'");
}

std::int64_t integer_option(const Args& args, const std::string& name, std::int64_t fallback,
                            std::int64_t low, std::int64_t high) {
  const auto text = args.value(name);
  if (!text) return fallback;
  std::size_t used = 0;
  std::int64_t v = 0;
  try {
    v = std::stoll(*text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text->size() || v < low || v > high) {
    throw UsageError(
        fmt::format("{} takes an integer from {} to {}, got '{}'", name, low, high, *text));
  }
  return v;
}

// Records what the mission does, from the same topics a user would watch.
// Progress on the terminal: one line rewritten in place every simulated second, or (not a
// terminal: a log file, a pipe) a plain line at every decision of the planner.
class ProgressLine {
 public:
  ProgressLine() : terminal_(isatty(STDOUT_FILENO) == 1) {}
  ~ProgressLine() { finish(); }

  void decision(const std::string& text) {
    decision_ = text;
    if (!terminal_) print_plain();
  }
  void update(double sim_s, std::size_t panoramas, double area_m2, std::size_t objects) {
    sim_s_ = sim_s;
    panoramas_ = panoramas;
    area_m2_ = area_m2;
    objects_ = objects;
    if (terminal_) print_in_place();
  }
  void finish() {
    if (terminal_ && drawn_) std::fputs("\n", stdout);
    drawn_ = false;
    std::fflush(stdout);
  }

 private:
  std::string figures() const {
    return fmt::format("{:6.0f} s  {:2} panoramas  {:5.0f} m2  {:2} objects found", sim_s_,
                       panoramas_, area_m2_, objects_);
  }
  void print_in_place() {
    std::string line = figures() + "  " + decision_;
    if (line.size() > 118) line.resize(118);
    std::printf("\r%-118s", line.c_str());
    std::fflush(stdout);
    drawn_ = true;
  }
  void print_plain() {
    std::printf("%s  %s\n", figures().c_str(), decision_.c_str());
    std::fflush(stdout);
  }

  bool terminal_;
  bool drawn_ = false;
  double sim_s_ = 0.0, area_m2_ = 0.0;
  std::size_t panoramas_ = 0, objects_ = 0;
  std::string decision_;
};

class MissionRecorder {
 public:
  /// `panorama_topic`: where this process receives the panoramas (`panorama` in one process,
  /// the decoded ones of the link on a base station).
  MissionRecorder(const std::shared_ptr<Context>& context, MissionRecord& record,
                  Executor& executor, double stop_after_s,
                  const std::string& panorama_topic = "panorama")
      : record_(record) {
    NodeOptions options;
    options.context = context;
    options.parameter_overrides = {{"use_sim_time", ParameterValue(true), "vantage explore"}};
    node_ = std::make_unique<Node>("mission_recorder", options);
    listener_ = std::make_unique<tf::TransformListener>(*node_, buffer_);
    odom_ = node_->create_subscription<nav_msgs::msg::Odometry>(
        "ground_truth/odom", QoS::sensor_data(), [this](const nav_msgs::msg::Odometry& m) {
          const Pose2 p = convert::to_pose2(m.pose().pose());
          sample_localization(convert::from_msg(m.header().stamp()), p);
          // Keep the path light: a pose every 5 cm or 0.1 rad of travel.
          if (!record_.path.empty()) {
            const Pose2& last = record_.path.back();
            if ((p.translation() - last.translation()).norm() < 0.05 &&
                std::abs(angle_diff(p.yaw, last.yaw)) < 0.1) {
              return;
            }
          }
          add_path_pose(record_, p);
        });
    status_ = node_->create_subscription<vantage_msgs::msg::ExplorationStatus>(
        "exploration/status", QoS::latched(),
        [this, &executor](const vantage_msgs::msg::ExplorationStatus& m) {
          if (!m.finished() || finished_) return;
          finished_ = true;
          record_.stop_reason = m.stop_reason();
          record_.stop_detail = m.detail();
          panoramas_captured_ = m.panoramas();
          executor.cancel();
        });
    decisions_ = node_->create_subscription<vantage_msgs::msg::ExplorationDecision>(
        "exploration/decisions", QoS{}.reliable().keep_last(10),
        [this](const vantage_msgs::msg::ExplorationDecision& m) {
          progress_.decision(fmt::format("decision {}: {}: {}", m.step(), m.outcome(), m.reason()));
        });
    collisions_ = node_->create_subscription<vantage_msgs::msg::Collision>(
        "sim/collisions", QoS::default_qos(),
        [this](const vantage_msgs::msg::Collision&) { ++record_.collisions; });
    panoramas_ = node_->create_subscription<vantage_msgs::msg::Panorama>(
        panorama_topic, QoS::default_qos(), [this](const vantage_msgs::msg::Panorama& m) {
          record_.captures.push_back({m.capture_id(), convert::to_pose2(m.pose()),
                                      convert::from_msg(m.end_stamp()).seconds()});
          record_.timeline.push_back(sample_now(record_, node_->now().seconds()));
        });
    map_ = node_->create_subscription<nav_msgs::msg::OccupancyGrid>(
        "angle_grid/flat", QoS::latched(), [this](const nav_msgs::msg::OccupancyGrid& m) {
          if (auto grid = convert::from_message(m)) record_.map = std::move(*grid);
        });
    fused_ = node_->create_subscription<vantage_msgs::msg::FusedObjects>(
        "objects/fused", QoS::latched(), [this](const vantage_msgs::msg::FusedObjects& m) {
          record_.fused = convert::fused_objects_from_message(m);
        });
    truth_ = node_->create_subscription<vision_msgs::msg::Detection3DArray>(
        "sim/world_objects", QoS::latched(), [this](const vision_msgs::msg::Detection3DArray& m) {
          record_.truth = convert::ground_truth_from_message(m);
        });
    // The tool's own limit, should the mission not finish by itself.
    limit_ = node_->create_timer(from_seconds(1.0), [this, &executor, stop_after_s] {
      const double now_s = node_->now().seconds();
      if (now_s >= next_sample_s_) {
        record_.timeline.push_back(sample_now(record_, now_s));
        next_sample_s_ += kTimelinePeriodS;
      }
      progress_.update(now_s, record_.captures.size(), record_.timeline.back().explored_area_m2,
                       record_.timeline.back().objects_detected);
      if (finished_ || node_->now().seconds() < stop_after_s) return;
      finished_ = true;
      record_.stop_reason = "tool_time_limit";
      record_.stop_detail =
          fmt::format("the mission did not finish within {} s of simulated time", stop_after_s);
      executor.cancel();
    });
    executor.add_node(*node_);
    executor_ = &executor;
  }

  ~MissionRecorder() { executor_->remove_node(*node_); }

  /// Ends the progress line (before the closing lines are printed).
  void finish_progress() { progress_.finish(); }

  bool finished() const { return finished_; }
  /// Panoramas the manager captured (its final status) that have not arrived here yet: over a
  /// link the last one can come after the status that ends the mission.
  bool panoramas_missing() const { return record_.captures.size() < panoramas_captured_; }

 private:
  static constexpr double kTimelinePeriodS = 10.0;
  static constexpr double kLocalizationPeriodS = 1.0;
  // SLAM's map -> odom reaches /tf a little after the scan it comes from: a truth sample waits
  // this long for the estimate at its time.
  static constexpr double kLocalizationWaitS = 2.0;

  // Compares SLAM's pose of base_link in `map` with the ground truth, once a second. The
  // error includes the drift of SLAM's map against the world: objects are placed in that map.
  void sample_localization(Time stamp, const Pose2& truth) {
    if (!last_truth_stamp_ || to_seconds(stamp - *last_truth_stamp_) >= kLocalizationPeriodS) {
      pending_truth_.emplace_back(stamp, truth);
      last_truth_stamp_ = stamp;
    }
    while (!pending_truth_.empty()) {
      const auto& [t, pose] = pending_truth_.front();
      const auto estimate = buffer_.lookup_pose2("map", "base_link", t);
      if (estimate) {
        record_.localization_errors_m.push_back(
            (estimate->translation() - pose.translation()).norm());
        record_.localization_yaw_errors_rad.push_back(
            std::abs(angle_diff(estimate->yaw, pose.yaw)));
      } else if (to_seconds(stamp - t) < kLocalizationWaitS) {
        break;
      }
      pending_truth_.pop_front();
    }
  }

  MissionRecord& record_;
  ProgressLine progress_;
  double next_sample_s_ = 0.0;
  std::unique_ptr<Node> node_;
  Executor* executor_ = nullptr;
  bool finished_ = false;
  std::size_t panoramas_captured_ = 0;
  tf::TransformBuffer buffer_;
  std::unique_ptr<tf::TransformListener> listener_;
  std::deque<std::pair<Time, Pose2>> pending_truth_;
  std::optional<Time> last_truth_stamp_;
  std::shared_ptr<Subscription<nav_msgs::msg::Odometry>> odom_;
  std::shared_ptr<Subscription<vantage_msgs::msg::ExplorationStatus>> status_;
  std::shared_ptr<Subscription<vantage_msgs::msg::ExplorationDecision>> decisions_;
  std::shared_ptr<Subscription<vantage_msgs::msg::Collision>> collisions_;
  std::shared_ptr<Subscription<vantage_msgs::msg::Panorama>> panoramas_;
  std::shared_ptr<Subscription<nav_msgs::msg::OccupancyGrid>> map_;
  std::shared_ptr<Subscription<vantage_msgs::msg::FusedObjects>> fused_;
  std::shared_ptr<Subscription<vision_msgs::msg::Detection3DArray>> truth_;
  std::shared_ptr<Timer> limit_;
};

// The robot's side of a split mission: it ends when the base station says the mission is
// finished (exploration/status, latched), or at the tool's own limit. It keeps the robot's
// flattened angle grid, which the robot's run folder gets (to compare with the base's).
class RobotMissionWatch {
 public:
  RobotMissionWatch(const std::shared_ptr<Context>& context, Executor& executor,
                    double stop_after_s)
      : executor_(executor) {
    NodeOptions options;
    options.context = context;
    options.parameter_overrides = {{"use_sim_time", ParameterValue(true), "vantage explore"}};
    node_ = std::make_unique<Node>("mission_watch", options);
    status_ = node_->create_subscription<vantage_msgs::msg::ExplorationStatus>(
        "exploration/status", QoS::latched(),
        [this](const vantage_msgs::msg::ExplorationStatus& m) {
          if (!m.finished() || finished_) return;
          finished_ = true;
          stop_reason_ = m.stop_reason();
          executor_.cancel();
        });
    map_ = node_->create_subscription<nav_msgs::msg::OccupancyGrid>(
        "angle_grid/flat", QoS::latched(), [this](const nav_msgs::msg::OccupancyGrid& m) {
          if (auto grid = convert::from_message(m)) map_grid_ = std::move(*grid);
        });
    limit_ = node_->create_timer(from_seconds(1.0), [this, stop_after_s] {
      if (finished_ || node_->now().seconds() < stop_after_s) return;
      finished_ = true;
      stop_reason_ = "tool_time_limit";
      executor_.cancel();
    });
    executor_.add_node(*node_);
  }
  ~RobotMissionWatch() { executor_.remove_node(*node_); }

  /// The last flattened angle grid, nothing before the first.
  const std::optional<grid::OccupancyGrid>& angle_grid() const { return map_grid_; }

  /// The base station's exploration manager is on the domain (its status is published).
  bool base_present() const { return status_->publisher_count() > 0; }
  bool finished() const { return finished_; }
  const std::string& stop_reason() const { return stop_reason_; }

 private:
  Executor& executor_;
  std::unique_ptr<Node> node_;
  std::shared_ptr<Subscription<vantage_msgs::msg::ExplorationStatus>> status_;
  std::shared_ptr<Subscription<nav_msgs::msg::OccupancyGrid>> map_;
  std::shared_ptr<Timer> limit_;
  std::optional<grid::OccupancyGrid> map_grid_;
  bool finished_ = false;
  std::string stop_reason_;
};

// How long (wall time) a simulated clock has stood still, for a side that runs on the other
// side's /clock: a cut link or the other side's end stops it.
class ClockSilence {
 public:
  explicit ClockSilence(const Clock& clock)
      : clock_(clock), last_(clock.now()), last_change_(std::chrono::steady_clock::now()) {}
  /// Looks at the clock. Seconds of wall time it had stood still: until now when it moved
  /// (`moved` true), else so far.
  double poll(bool* moved = nullptr) {
    const Time t = clock_.now();
    const auto now = std::chrono::steady_clock::now();
    const double quiet_s = std::chrono::duration<double>(now - last_change_).count();
    const bool changed = t != last_;
    if (changed) {
      last_ = t;
      last_change_ = now;
    }
    if (moved != nullptr) *moved = changed;
    return quiet_s;
  }

 private:
  const Clock& clock_;
  Time last_;
  std::chrono::steady_clock::time_point last_change_;
};

// What this side wrote to DDS, per topic and per simulated minute: the payload it sent the
// other side (once per sample; the veth's counters give the wire's total).
void print_link_traffic(Context& context, double sim_s, const char* direction) {
  const auto traffic = dds_written(context);
  if (traffic.empty() || !(sim_s > 0.0)) return;
  std::uint64_t total = 0;
  for (const auto& t : traffic) total += t.bytes;
  const double per_minute = 60.0 / sim_s;
  std::printf("written to DDS (%s): %.0f bytes per simulated minute\n", direction,
              static_cast<double>(total) * per_minute);
  for (const auto& t : traffic) {
    std::printf("  %-36s %9.0f bytes/min %8.1f msg/min\n", t.name.c_str(),
                static_cast<double>(t.bytes) * per_minute,
                static_cast<double>(t.messages) * per_minute);
  }
  std::fflush(stdout);
}

// Waits (wall time) until `ready()`, the other side of a split mission being there: false when
// interrupted; throws when `wait_s` pass first. Says what it waits for every 5 s.
bool wait_for_other_side(const std::function<bool()>& ready, double wait_s,
                         const std::string& what, const std::string& other_role,
                         const std::string& domain, const Context& context) {
  const auto start = std::chrono::steady_clock::now();
  auto next_note = start + std::chrono::seconds(5);
  while (!ready()) {
    if (!context.ok()) return false;
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - start).count() >= wait_s) {
      throw CommandError(fmt::format(
          "no {} on {} within {} s (is vantage explore --role {} running, on the same "
          "ROS_DOMAIN_ID, with a route to this machine?)",
          what, domain, wait_s, other_role));
    }
    if (now >= next_note) {
      std::printf("waiting for %s (vantage explore --role %s) on %s\n", what.c_str(),
                  other_role.c_str(), domain.c_str());
      std::fflush(stdout);
      next_note += std::chrono::seconds(5);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

}  // namespace

int explore_command(const std::vector<std::string>& argv) {
  const Args args(
      argv,
      {"--world", "--trial", "--planner", "--bins", "--detector", "--seed", "--budget-s", "--out",
       "--composition", "--real-time-factor", "-p", "--log-level", "--role", "--wait-s"},
      {"--dds"});
  if (args.help()) {
    std::fputs(kExploreHelp, stdout);
    return 0;
  }
  if (!args.positional().empty()) {
    throw UsageError("explore takes no positional arguments, got '" + args.positional().front() +
                     "'");
  }
  if (auto level = args.value("--log-level")) {
    const auto l = spdlog::level::from_str(*level);
    if (l == spdlog::level::off && *level != "off") {
      throw UsageError("--log-level takes trace, debug, info, warn or error");
    }
    set_log_level(l);
  }
  const Role role = parse_role(args.value("--role").value_or("both"));
  const bool split = role != Role::kBoth;

  MissionRecord record;
  MissionSettings& s = record.settings;
  s.world = args.value("--world").value_or("perch_office");
  s.trial = static_cast<int>(integer_option(args, "--trial", 1, 1, 1000));
  s.planner = args.value("--planner").value_or("csqmi");
  s.bins = static_cast<int>(integer_option(args, "--bins", 4, 1, 360));
  s.detector = args.value("--detector").value_or("sim");
  s.seed = static_cast<std::uint64_t>(integer_option(args, "--seed", 1, 0, INT64_MAX));
  const double budget_s = args.number("--budget-s", 900.0);
  if (!(budget_s > 0.0)) throw UsageError("--budget-s takes a positive number of seconds");
  record.budget_s = budget_s;
  const double real_time_factor =
      args.number("--real-time-factor", role == Role::kRobot ? 1.0 : 0.0);
  if (!(real_time_factor >= 0.0)) throw UsageError("--real-time-factor takes a number >= 0");
  if (role == Role::kRobot && !(real_time_factor > 0.0)) {
    throw UsageError(
        "--role robot needs --real-time-factor > 0: the base station cannot keep up with a "
        "simulation that runs as fast as it can");
  }
  if (role == Role::kBase && args.value("--real-time-factor")) {
    throw UsageError("--role base runs on the robot's clock: give --real-time-factor to the robot");
  }
  const double wait_s = args.number("--wait-s", 60.0);
  if (!(wait_s > 0.0)) throw UsageError("--wait-s takes a positive number of seconds");
  const double link_timeout_s = std::max(wait_s, 120.0);
  const std::filesystem::path out = args.value("--out").value_or(
      fmt::format("runs/{}_{}_t{}_s{}{}", std::filesystem::path(s.world).filename().string(),
                  s.planner, s.trial, s.seed, role == Role::kRobot ? "_robot" : ""));

  const std::filesystem::path composition_path = args.value("--composition").value_or(
      (config_dir() / default_composition(role)).string());
  auto composition = load_composition(composition_path);
  if (!composition) throw CommandError(composition.error().message);
  // The other side's composition, to tell its options from mistakes.
  std::optional<Composition> other_side;
  if (split) {
    auto other = load_composition(
        config_dir() / default_composition(role == Role::kRobot ? Role::kBase : Role::kRobot));
    if (!other) throw CommandError(other.error().message);
    other_side = std::move(*other);
  }
  auto given = [](const std::string& flag) { return "command line " + flag; };
  const std::string output_directory = std::filesystem::absolute(out).string();
  const std::vector<Setting> settings = {
      {"vantage::hw::SimWorld", "world", ParameterValue(s.world), given("--world")},
      {"vantage::hw::SimWorld", "trial", ParameterValue(std::int64_t{s.trial}), given("--trial")},
      {"vantage::hw::SimWorld", "seed", ParameterValue(static_cast<std::int64_t>(s.seed)),
       given("--seed")},
      {"vantage::mapping::Slam", "seed", ParameterValue(static_cast<std::int64_t>(s.seed)),
       given("--seed")},
      {"vantage::perception::DetectorNode", "sim.seed",
       ParameterValue(static_cast<std::int64_t>(s.seed)), given("--seed")},
      {"vantage::mapping::AngleGridMapper", "bins", ParameterValue(std::int64_t{s.bins}),
       given("--bins")},
      {"vantage::planner::ExplorationManagerNode", "planner", ParameterValue(s.planner),
       given("--planner")},
      {"vantage::planner::ExplorationManagerNode", "budget.time", ParameterValue(budget_s),
       given("--budget-s")},
      {"vantage::perception::DetectorNode", "backend", ParameterValue(s.detector),
       given("--detector")},
  };
  // One side holds only its own components; the settings of the other's are the other's.
  const auto applies = [&](const std::string& component_class) {
    return !split || has_class(*composition, component_class) ||
           !has_class(*other_side, component_class);
  };
  for (const auto& setting : settings) {
    if (applies(setting.component_class)) apply(*composition, setting);
  }
  // The world (SimWorld reports a bad one itself): its map for map.png, where what was not seen
  // is drawn lightly, and for teleoperation, whose route goes over the building's own map.
  std::optional<sim::World> world;
  if (auto folder = sim::find_world(s.world, config_dir() / "worlds")) {
    if (auto loaded = sim::World::load(*folder, s.trial)) world = std::move(*loaded);
  }
  if (world) record.world_map = world->map();
  if (s.planner == "teleop" && applies("vantage::planner::ExplorationManagerNode")) {
    if (!world) throw UsageError("--planner teleop: the world '" + s.world + "' could not be read");
    apply(*composition, {"vantage::planner::ExplorationManagerNode", "teleop.world_map",
                         ParameterValue(world->map_file().string()), given("--planner teleop")});
  }
  for (const auto& p : args.values("-p")) {
    apply_node_parameter(*composition, p, other_side ? &*other_side : nullptr);
  }
  composition->global_parameters.push_back(
      {"output_directory", ParameterValue(output_directory), given("--out")});

  ContextOptions context_options;
  context_options.enable_dds = split || args.flag("--dds");
  // The two sides stand for two machines: their traffic goes over the network, and they stay
  // matched through a cut of the link of up to kLinkLeaseS (only what was lost is sent again).
  context_options.shared_memory = !split;
  if (split) context_options.participant_lease_s = kLinkLeaseS;
  context_options.participant_name = role == Role::kRobot  ? "vantage_robot"
                                     : role == Role::kBase ? "vantage_base_station"
                                                           : "vantage_explore";
  auto context = Context::create(context_options);
  install_signal_shutdown(context);
  std::unique_ptr<Executor> executor;
  if (role == Role::kBase) {
    executor = std::make_unique<SingleThreadedExecutor>(context);
  } else {
    SimulationOptions sim;
    sim.real_time_factor = real_time_factor;
    if (split) sim.clock_publish_period = kLinkClockPeriod;
    executor = std::make_unique<SimulationExecutor>(sim, context);
  }
  ComponentLoader loader;
  std::optional<ComponentContainer> container;
  container.emplace(composition->container_name, context, *executor, loader,
                    composition->global_parameters);
  for (const auto& spec : composition->components) {
    auto loaded = container->load(spec);
    if (!loaded) throw CommandError(loaded.error().message);
  }
  const std::string domain = fmt::format("DDS domain {}", context->domain_id());

  if (role == Role::kRobot) {
    RobotMissionWatch watch(context, *executor, budget_s + kBudgetSlackS);
    std::printf("robot: %s (trial %d), seed %llu, at %.3g x real time -> %s; %s\n",
                s.world.c_str(), s.trial, static_cast<unsigned long long>(s.seed),
                real_time_factor, output_directory.c_str(), domain.c_str());
    std::fflush(stdout);
    if (!wait_for_other_side([&] { return watch.base_present(); }, wait_s, "base station", "base",
                             domain, *context)) {
      return 1;
    }
    const auto wall_start = std::chrono::steady_clock::now();
    executor->spin();
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    // What the last callbacks published (the last panorama, compressed) goes out before the
    // components unload; their reliable writers then wait for the base station's acknowledgement.
    executor->spin_some();
    const double sim_s = context->sim_clock().now().seconds();
    print_link_traffic(*context, sim_s, "robot -> base station");
    container.reset();
    if (watch.angle_grid()) {
      std::error_code ec;
      std::filesystem::create_directories(out, ec);
      if (auto saved = grid::save_map(*watch.angle_grid(), out / "angle_grid"); !saved) {
        throw CommandError(saved.error().message);
      }
    }
    if (!watch.finished()) {
      std::printf("interrupted after %.0f s simulated (%.1f s wall)\n", sim_s, wall_s);
      return 1;
    }
    std::printf("%s after %.0f s simulated (%.1f s wall): the base station ended the mission\n",
                watch.stop_reason().c_str(), sim_s, wall_s);
    return watch.stop_reason() == "tool_time_limit" ? 1 : 0;
  }

  MissionRecorder recorder(context, record, *executor, budget_s + kBudgetSlackS,
                           role == Role::kBase ? "panorama/received" : "panorama");
  std::printf("exploring %s (trial %d) with %s, %d bins, detector %s, seed %llu -> %s%s\n",
              s.world.c_str(), s.trial, s.planner.c_str(), s.bins, s.detector.c_str(),
              static_cast<unsigned long long>(s.seed), output_directory.c_str(),
              role == Role::kBase ? ("; base station on " + domain).c_str() : "");
  std::fflush(stdout);
  Clock& sim_clock = context->sim_clock();
  std::atomic<bool> link_lost{false};
  std::atomic<bool> mission_over{false};
  std::thread link_watch;
  if (role == Role::kBase) {
    if (!wait_for_other_side([&] { return sim_clock.started(); }, wait_s, "/clock from a robot",
                             "robot", domain, *context)) {
      return 1;
    }
    // A cut link stops the robot's clock here: the mission waits for it, up to link_timeout_s.
    // It says when the clock stops and when it comes back (wall time of the silence).
    link_watch = std::thread([&, log = make_logger("link")] {
      ClockSilence silence(sim_clock);
      bool silent = false;
      while (!mission_over && context->ok()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        bool moved = false;
        const double quiet_s = silence.poll(&moved);
        if (moved) {
          if (silent) log->info("the robot's clock back after {:.2f} s of silence", quiet_s);
          silent = false;
        } else if (quiet_s > link_timeout_s) {
          link_lost = true;
          executor->cancel();
          return;
        } else if (!silent && quiet_s > 1.0) {
          silent = true;
          log->warn("no /clock from the robot for 1 s; the mission waits for it");
        }
      }
    });
  }
  const auto wall_start = std::chrono::steady_clock::now();
  executor->spin();
  record.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  record.sim_time_s = sim_clock.now().seconds();
  recorder.finish_progress();
  mission_over = true;
  if (link_watch.joinable()) link_watch.join();
  if (link_lost) {
    record.stop_reason = "link_lost";
    record.stop_detail = fmt::format("no /clock from the robot for {} s", link_timeout_s);
  } else if (!recorder.finished()) {
    record.stop_reason = "interrupted";
    record.stop_detail = "stopped by a signal before the mission finished";
  }
  if (role == Role::kBase && recorder.finished() && !link_lost) {
    // The last panorama, its detections and its place in the object map may still be on their
    // way: they are part of the mission.
    if (recorder.panoramas_missing() &&
        !executor->spin_until([&] { return !recorder.panoramas_missing(); },
                              std::chrono::seconds(30))) {
      make_logger("link")->warn("a panorama the robot captured did not arrive within 30 s");
    }
    executor->spin_until([] { return false; }, std::chrono::milliseconds(500));
    // The robot ends when it reads the finished status: its clock then stops. Wait for that
    // (at most 10 s) before the status's publisher goes away with this process.
    ClockSilence silence(sim_clock);
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (std::chrono::steady_clock::now() < give_up && context->ok()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (silence.poll() > 1.0) break;
    }
  }
  if (role == Role::kBase) print_link_traffic(*context, record.sim_time_s, "base station -> robot");
  // Components write their files (panoramas, the 3D map, objects) as they unload.
  container.reset();

  auto evaluation = write_mission_report(record, out);
  if (!evaluation) throw CommandError(evaluation.error().message);
  std::printf(
      "%s after %.0f s simulated (%.1f s wall): %zu panoramas, %.1f m driven, %.0f m2 explored, "
      "%zu of %zu objects found, %zu false, %u collisions\n",
      record.stop_reason.c_str(), record.sim_time_s, record.wall_time_s, record.captures.size(),
      record.path_length_m, explored_area_m2(record.map), evaluation->true_positives,
      record.truth.size(), evaluation->false_positives, record.collisions);
  std::printf("wrote %s\n", (out / "summary.json").string().c_str());
  return record.stop_reason == "interrupted" || record.stop_reason == "link_lost" ? 1 : 0;
}

}  // namespace vantage::cli
