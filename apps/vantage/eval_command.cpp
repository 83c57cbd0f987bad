// vantage eval: a grid of exploration missions (world x trial x planner x bins x seed), each a
// `vantage explore` child process of this same program, run a few at a time; then results.csv,
// table.md (the seed paper beside ours, paired tests of the planners) and plots, written by
// the vantage_eval library.

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include <vantage/eval/mission.hpp>
#include <vantage/eval/plots.hpp>
#include <vantage/eval/results_table.hpp>
#include <vantage/planner/planners.hpp>
#include <vantage/plugin_index.hpp>
#include <vantage/sim/world.hpp>
#include <vantage/sim/world_catalog.hpp>

#include "cli.hpp"
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace vantage::cli {

namespace {

constexpr const char* kEvalHelp = R"(usage: vantage eval [options]

Runs a grid of exploration missions, world x trial x planner x bins x seed, each as a
`vantage explore` process (--jobs at a time), then compares the planners. Into --out it writes:
  runs/<name>/     each mission's run folder (summary.json, map.png, ...) and its log.txt
  results.csv      a row per mission: every scalar of its summary.json, detections_per_m
  table.md         the seed paper's Table I and Fig. 3 beside ours (mean and 95% CI per
                   world, trial and planner) and paired tests of the planners (csqmi vs
                   frontier first): mean difference, t-test and Wilcoxon signed-rank p
  plots/*.png      objects found per trial, against distance and against time; panoramas per
                   trial and against time; explored area against time
A mission whose summary.json is there from an earlier eval with the same settings is not run
again (unless --force); a mission that fails is reported with its log and the eval goes on.
Ctrl-C stops the running missions and writes the results of those that finished.

  --worlds W1,W2        shipped worlds or world folders (perch_office)
  --planners P1,P2      csqmi, frontier, nbv_lines, nbv_labels, nbv_combined (csqmi,frontier)
  --trials T1,T2        the worlds' object placements (every placement of each world)
  --seeds N             seeds 1..N of each mission (2)
  --bins B1,B2          angular bins of the angle grid (4)
  --budget-s S          mission time budget in simulated seconds, a safety net: missions
                        end by themselves when the planner is done (2400)
  --compare-at S        also table and compare the figures every mission had at this
                        simulated time, a comparison at equal mission time (900; 0 = none)
  --detector NAME       sim, saliency or dnn (explore's default: sim)
  -p NODE.KEY:=VALUE    a parameter for every mission (see vantage explore --help)
  --jobs J              missions at a time (the number of cores)
  --out DIR             the evaluation's folder (runs/eval)
  --force               run every mission again, whatever is there
)";

// How long stopped missions get to write their summary before they are killed.
constexpr auto kStopGrace = std::chrono::seconds(10);
constexpr auto kPollPeriod = std::chrono::milliseconds(200);
constexpr const char* kSettingsFile = "eval_settings.txt";

using Clock = std::chrono::steady_clock;

std::filesystem::path worlds_folder() {
  const char* env = std::getenv("VANTAGE_CONFIG_DIR");
  const std::filesystem::path config = env != nullptr && *env != '\0' ? env : VANTAGE_CONFIG_DIR;
  return config / "worlds";
}

// "a,b,c" -> {"a", "b", "c"}, without repeats; an empty item is a usage error.
std::vector<std::string> split_list(const std::string& flag, const std::string& text) {
  std::vector<std::string> items;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? comma : comma - start);
    if (item.empty() || item.find_first_of(" \t") != std::string::npos) {
      throw UsageError(fmt::format(
          "{} takes a comma-separated list without blanks or empty items, got '{}'", flag, text));
    }
    if (std::find(items.begin(), items.end(), item) == items.end()) items.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return items;
}

// `item` of the value `whole` of `flag` (a list's item, or the whole value).
std::int64_t parse_integer(const std::string& flag, const std::string& item,
                           const std::string& whole, std::int64_t low, std::int64_t high) {
  std::size_t used = 0;
  std::int64_t v = 0;
  try {
    v = std::stoll(item, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != item.size() || v < low || v > high) {
    throw UsageError(fmt::format("{} takes {} from {} to {}, got '{}'", flag,
                                 item == whole ? "an integer" : "integers", low, high, whole));
  }
  return v;
}

std::vector<int> integer_list(const Args& args, const std::string& flag, std::int64_t low,
                              std::int64_t high) {
  std::vector<int> out;
  const std::string text = *args.value(flag);
  for (const auto& item : split_list(flag, text)) {
    out.push_back(static_cast<int>(parse_integer(flag, item, text, low, high)));
  }
  return out;
}

std::vector<std::string> known_planners() {
  std::vector<std::string> known = planner::GoalSelectorRegistry::instance().names();
  for (const auto& [name, library] : PluginIndex("planners").entries()) {
    if (std::find(known.begin(), known.end(), name) == known.end()) known.push_back(name);
  }
  return known;
}

std::string shell_quote(const std::string& word) {
  if (!word.empty() && word.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                              "0123456789-_./:=,+") == std::string::npos) {
    return word;
  }
  std::string out = "'";
  for (const char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string clock_text(double seconds) {
  const auto s = static_cast<long>(std::max(0.0, seconds) + 0.5);
  if (s >= 3600) return fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60);
  return fmt::format("{}:{:02}", s / 60, s % 60);
}

bool write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  return static_cast<bool>(out);
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The last non-empty line of a log, to say why a mission failed.
std::string last_line(const std::filesystem::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
  }
  if (last.size() > 200) last = last.substr(0, 200) + "...";
  return last;
}

struct Plan {
  std::vector<eval::MissionKey> keys;  // in the order of results.csv
  double budget_s = 2400.0;
  std::optional<double> compare_at_s;
  std::optional<std::string> detector;
  std::vector<std::string> parameters;  // -p
  std::filesystem::path out;
  int jobs = 1;
  bool force = false;
};

// The explore arguments of a mission, without --out (they are what resuming compares).
std::vector<std::string> mission_arguments(const Plan& plan, const eval::MissionKey& k) {
  std::vector<std::string> a = {"explore",
                                "--world",
                                k.world,
                                "--trial",
                                std::to_string(k.trial),
                                "--planner",
                                k.planner,
                                "--bins",
                                std::to_string(k.bins),
                                "--seed",
                                std::to_string(k.seed),
                                "--budget-s",
                                fmt::format("{}", plan.budget_s)};
  if (plan.detector) a.insert(a.end(), {"--detector", *plan.detector});
  for (const auto& p : plan.parameters) a.insert(a.end(), {"-p", p});
  return a;
}

std::string settings_text(const std::vector<std::string>& arguments) {
  std::string text;
  for (const auto& a : arguments) text += a + "\n";
  return text;
}

// An earlier run of the same mission with the same settings that finished.
std::optional<eval::Summary> earlier_run(const std::filesystem::path& folder,
                                         const std::string& settings, const eval::MissionKey& k) {
  std::error_code ec;
  if (!std::filesystem::exists(folder / "summary.json", ec)) return std::nullopt;
  if (read_text(folder / kSettingsFile) != settings) return std::nullopt;
  auto s = eval::read_summary(folder / "summary.json");
  if (!s) return std::nullopt;
  const std::string stop = s->text("stop_reason");
  if (stop.empty() || stop == "interrupted") return std::nullopt;
  if (s->text("planner") != k.planner || s->number("trial") != k.trial ||
      s->number("bins") != k.bins || s->number("seed") != static_cast<double>(k.seed)) {
    return std::nullopt;
  }
  return std::move(*s);
}

Plan make_plan(const Args& args) {
  Plan plan;
  // Worlds: each must be found, and its placements bound the trials.
  const auto worlds = split_list("--worlds", args.value("--worlds").value_or("perch_office"));
  std::map<std::string, int> placements;
  for (const auto& w : worlds) {
    auto folder = sim::find_world(w, worlds_folder());
    if (!folder) throw UsageError(fmt::format("--worlds: {}", folder.error().message));
    auto world = sim::World::load(*folder);
    if (!world) {
      throw UsageError(fmt::format("--worlds: world '{}': {}", w, world.error().message));
    }
    placements[w] = world->placement_count();
  }
  const auto planners =
      split_list("--planners", args.value("--planners").value_or("csqmi,frontier"));
  const auto known = known_planners();
  for (const auto& p : planners) {
    if (std::find(known.begin(), known.end(), p) == known.end()) {
      throw UsageError(
          fmt::format("--planners: unknown planner '{}' (known: {})", p, fmt::join(known, ", ")));
    }
  }
  std::optional<std::vector<int>> trials;
  if (args.value("--trials")) trials = integer_list(args, "--trials", 1, 1000);
  const std::vector<int> bins =
      args.value("--bins") ? integer_list(args, "--bins", 1, 360) : std::vector<int>{4};
  const std::int64_t seeds =
      args.value("--seeds")
          ? parse_integer("--seeds", *args.value("--seeds"), *args.value("--seeds"), 1, 100000)
          : 2;
  plan.budget_s = args.number("--budget-s", 2400.0);
  if (!(plan.budget_s > 0.0)) {
    throw UsageError(fmt::format("--budget-s takes a positive number of seconds, got '{}'",
                                 args.value("--budget-s").value_or("")));
  }
  const double compare_at = args.number("--compare-at", 900.0);
  if (!(compare_at >= 0.0)) {
    throw UsageError(fmt::format("--compare-at takes a time in seconds (0 = none), got '{}'",
                                 args.value("--compare-at").value_or("")));
  }
  if (compare_at > 0.0) plan.compare_at_s = compare_at;
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  plan.jobs = static_cast<int>(args.value("--jobs") ? parse_integer("--jobs", *args.value("--jobs"),
                                                                    *args.value("--jobs"), 1, 1024)
                                                    : cores);
  plan.detector = args.value("--detector");
  for (const auto& p : args.values("-p")) {
    const auto assign = p.find(":=");
    const auto dot = p.find('.');
    if (assign == std::string::npos || dot == std::string::npos || dot > assign || dot == 0) {
      throw UsageError("-p takes NODE.KEY:=VALUE, got '" + p + "'");
    }
    plan.parameters.push_back(p);
  }
  plan.out = args.value("--out").value_or("runs/eval");
  plan.force = args.flag("--force");

  for (const auto& w : worlds) {
    std::vector<int> world_trials;
    if (trials) {
      for (const int t : *trials) {
        if (t > placements[w]) {
          throw UsageError(fmt::format("--trials {}: world '{}' has {} placement(s)",
                                       *args.value("--trials"), w, placements[w]));
        }
      }
      world_trials = *trials;
    } else {
      for (int t = 1; t <= placements[w]; ++t) world_trials.push_back(t);
    }
    for (const int t : world_trials) {
      for (const auto& p : planners) {
        for (const int b : bins) {
          for (std::int64_t s = 1; s <= seeds; ++s) {
            plan.keys.push_back({w, t, p, b, static_cast<std::uint64_t>(s)});
          }
        }
      }
    }
  }
  return plan;
}

// The order missions start in: seed by seed, so that an evaluation stopped early holds
// complete grids of the first seeds (and pairs of planners finish together).
std::vector<std::size_t> start_order(const std::vector<eval::MissionKey>& keys) {
  std::vector<std::size_t> order(keys.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return keys[a].seed < keys[b].seed; });
  return order;
}

class Progress {
 public:
  Progress(std::size_t total, bool terminal) : total_(total), terminal_(terminal) {}

  void counted(bool ok, bool resumed) {
    ++done_;
    if (!ok) ++failed_;
    if (resumed) ++resumed_;
  }
  void finished_run() { ++runs_; }
  void set_running(std::size_t n) { running_ = n; }

  /// A line of its own (above the bar on a terminal).
  void line(const std::string& text) {
    if (terminal_) std::fputs("\r\x1b[K", stdout);
    std::fputs((text + "\n").c_str(), stdout);
    if (terminal_) draw();
    std::fflush(stdout);
  }

  void draw() {
    if (!terminal_) return;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    constexpr int kWidth = 24;
    const int filled = total_ == 0 ? kWidth : static_cast<int>(kWidth * done_ / total_);
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(kWidth, '.');
    std::string eta = "--";
    const std::size_t left = total_ - done_;
    if (runs_ > 0 && left > 0) eta = clock_text(elapsed / static_cast<double>(runs_) * left);
    if (left == 0) eta = "0:00";
    std::string extra;
    if (failed_ > 0) extra += fmt::format(", {} failed", failed_);
    if (resumed_ > 0) extra += fmt::format(", {} from earlier", resumed_);
    std::printf("\r\x1b[K[%s] %zu/%zu done%s, %zu running, elapsed %s, ETA %s", bar.c_str(), done_,
                total_, extra.c_str(), running_, clock_text(elapsed).c_str(), eta.c_str());
    std::fflush(stdout);
  }

  void end() {
    if (terminal_) {
      draw();
      std::fputs("\n", stdout);
    }
    std::fflush(stdout);
  }

  std::string counter() const { return fmt::format("[{}/{}]", done_, total_); }

 private:
  std::size_t total_;
  bool terminal_;
  std::size_t done_ = 0, failed_ = 0, resumed_ = 0, runs_ = 0, running_ = 0;
  Clock::time_point start_ = Clock::now();
};

// The missions running as child processes; whatever is left running when it goes is stopped.
class Children {
 public:
  struct Child {
    pid_t pid = 0;
    std::size_t mission = 0;
    Clock::time_point started;
  };

  explicit Children(const sigset_t& child_mask) : mask_(child_mask) {}
  ~Children() { stop(nullptr); }
  Children(const Children&) = delete;
  Children& operator=(const Children&) = delete;

  /// Starts `argv` with stdout and stderr into `log`, stdin from /dev/null, in a process group
  /// of its own (a terminal's Ctrl-C reaches this process only, which stops the children), and
  /// told to stop (SIGTERM) should this process die without stopping it.
  void start(const std::vector<std::string>& argv, const std::filesystem::path& log,
             std::size_t mission) {
    std::vector<std::string> words = argv;
    std::vector<char*> pointers;
    for (auto& w : words) pointers.push_back(w.data());
    pointers.push_back(nullptr);
    const std::string log_path = log.string();
    const std::string exec_failed = "vantage eval: cannot run " + words.front() + "\n";
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0)
      throw CommandError(fmt::format("cannot start a mission: {}", std::strerror(errno)));
    if (pid == 0) {
      // The child: async-signal-safe calls only, up to the exec.
      ::setpgid(0, 0);
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) ::_exit(127);
      const int in = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
      const int out = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      if (in < 0 || out < 0) ::_exit(127);
      ::dup2(in, STDIN_FILENO);
      ::dup2(out, STDOUT_FILENO);
      ::dup2(out, STDERR_FILENO);
      ::sigprocmask(SIG_SETMASK, &mask_, nullptr);
      ::execv(pointers.front(), pointers.data());
      [[maybe_unused]] const auto written =
          ::write(STDERR_FILENO, exec_failed.data(), exec_failed.size());
      ::_exit(127);
    }
    ::setpgid(pid, pid);  // from this side too, so that the group exists before any kill
    running_.push_back({pid, mission, Clock::now()});
  }

  /// The children that ended since the last call, with their wait status.
  std::vector<std::pair<Child, int>> reap() {
    std::vector<std::pair<Child, int>> ended;
    for (auto it = running_.begin(); it != running_.end();) {
      int status = 0;
      const pid_t r = ::waitpid(it->pid, &status, WNOHANG);
      if (r == it->pid) {
        ended.emplace_back(*it, status);
        it = running_.erase(it);
      } else {
        ++it;
      }
    }
    return ended;
  }

  /// SIGTERM to every child, SIGKILL to those still there after the grace period or when
  /// one of `signals` comes again; waits for them all and returns how each ended.
  std::vector<std::pair<Child, int>> stop(const sigset_t* signals) {
    std::vector<std::pair<Child, int>> ended;
    for (const auto& c : running_) ::kill(-c.pid, signals != nullptr ? SIGTERM : SIGKILL);
    const auto deadline = Clock::now() + kStopGrace;
    while (signals != nullptr && !running_.empty() && Clock::now() < deadline) {
      for (auto& e : reap()) ended.push_back(e);
      timespec wait{0, 50'000'000};
      siginfo_t info;
      if (::sigtimedwait(signals, &info, &wait) > 0) break;
    }
    for (const auto& c : running_) ::kill(-c.pid, SIGKILL);
    for (const auto& c : running_) {
      int status = 0;
      ::waitpid(c.pid, &status, 0);
      ended.emplace_back(c, status);
    }
    running_.clear();
    return ended;
  }

  std::size_t size() const { return running_.size(); }

 private:
  sigset_t mask_;
  std::vector<Child> running_;
};

std::string exit_text(int status) {
  if (WIFEXITED(status)) return fmt::format("exit code {}", WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return fmt::format("killed by signal {}", WTERMSIG(status));
  return "ended abnormally";
}

std::string outcome_text(const eval::Summary& s) {
  return fmt::format("{} panoramas, {} of {} objects found, {} ({} s simulated)",
                     s.text("panoramas"), s.text("objects_detected"), s.text("objects_in_world"),
                     s.text("stop_reason"), s.text("sim_time_s"));
}

}  // namespace

int eval_command(const std::vector<std::string>& argv) {
  const Args args(argv,
                  {"--worlds", "--planners", "--trials", "--seeds", "--bins", "--jobs", "--out",
                   "--budget-s", "--compare-at", "--detector", "-p"},
                  {"--force"});
  if (args.help()) {
    std::fputs(kEvalHelp, stdout);
    return 0;
  }
  if (!args.positional().empty()) {
    throw UsageError("eval takes no positional arguments, got '" + args.positional().front() + "'");
  }
  const Plan plan = make_plan(args);

  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw CommandError("cannot locate this program: " + ec.message());
  std::filesystem::create_directories(plan.out / "runs", ec);
  if (ec) throw CommandError(fmt::format("cannot create {}: {}", plan.out.string(), ec.message()));
  const std::filesystem::path out = std::filesystem::absolute(plan.out);

  // main() blocks SIGINT and SIGTERM in every thread; they and SIGHUP (the terminal gone) are
  // taken here with sigtimedwait. The children get main's mask (vantage explore waits for
  // SIGINT and SIGTERM the same way).
  sigset_t stop_signals, child_mask;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &stop_signals, &child_mask);
  sigaddset(&child_mask, SIGINT);
  sigaddset(&child_mask, SIGTERM);

  std::vector<eval::MissionResult> results(plan.keys.size());
  std::vector<std::vector<std::string>> arguments(plan.keys.size());
  std::vector<std::size_t> pending;
  const bool terminal = ::isatty(STDOUT_FILENO) == 1;
  Progress progress(plan.keys.size(), terminal);
  for (const std::size_t i : start_order(plan.keys)) {
    eval::MissionResult& r = results[i];
    r.key = plan.keys[i];
    r.name = eval::run_name(r.key);
    r.log = out / "runs" / r.name / "log.txt";
    arguments[i] = mission_arguments(plan, r.key);
    if (!plan.force) {
      if (auto s = earlier_run(out / "runs" / r.name, settings_text(arguments[i]), r.key)) {
        r.ok = r.resumed = true;
        r.summary = std::move(*s);
        if (plan.compare_at_s) eval::add_figures_at(r.summary, *plan.compare_at_s);
        progress.counted(true, true);
        continue;
      }
    }
    pending.push_back(i);
  }
  std::printf(
      "vantage eval: %zu missions, %zu to run (%zu from an earlier eval), %d at a time -> %s\n",
      plan.keys.size(), pending.size(), plan.keys.size() - pending.size(), plan.jobs,
      out.string().c_str());
  std::fflush(stdout);

  bool interrupted = false;
  {
    Children children(child_mask);
    std::size_t next = 0;
    auto last_draw = Clock::now() - std::chrono::seconds(1);
    while (next < pending.size() || children.size() > 0) {
      while (!interrupted && next < pending.size() &&
             children.size() < static_cast<std::size_t>(plan.jobs)) {
        const std::size_t i = pending[next++];
        const std::filesystem::path folder = out / "runs" / results[i].name;
        std::filesystem::remove_all(folder, ec);
        std::filesystem::create_directories(folder, ec);
        if (ec || !write_text(folder / kSettingsFile, settings_text(arguments[i]))) {
          throw CommandError(fmt::format("cannot prepare {}", folder.string()));
        }
        std::vector<std::string> words = {self.string()};
        words.insert(words.end(), arguments[i].begin(), arguments[i].end());
        words.insert(words.end(), {"--out", folder.string()});
        children.start(words, results[i].log, i);
        if (!terminal) {
          progress.line(fmt::format("{} started {}", progress.counter(), results[i].name));
        }
      }
      progress.set_running(children.size());
      if (interrupted && children.size() == 0) break;

      std::vector<std::pair<Children::Child, int>> ended = children.reap();
      timespec wait{0, std::chrono::duration_cast<std::chrono::nanoseconds>(kPollPeriod).count()};
      siginfo_t info;
      if (ended.empty() && ::sigtimedwait(&stop_signals, &info, &wait) > 0) {
        interrupted = true;
        progress.line(
            fmt::format("interrupted: stopping {} running mission(s) (Ctrl-C again to kill them)",
                        children.size()));
        ended = children.stop(&stop_signals);
      }
      for (const auto& [child, status] : ended) {
        eval::MissionResult& r = results[child.mission];
        const double wall = std::chrono::duration<double>(Clock::now() - child.started).count();
        const std::filesystem::path summary = r.log.parent_path() / "summary.json";
        if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0) && interrupted) {
          r.failure = "stopped: the evaluation was interrupted";
        } else if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
          r.failure = exit_text(status);
          const std::string hint = last_line(r.log);
          if (!hint.empty()) r.failure += ": " + hint;
        } else if (!std::filesystem::exists(summary, ec)) {
          r.failure = "no summary.json";
        } else if (auto s = eval::read_summary(summary); !s) {
          r.failure = s.error().message;
        } else {
          r.ok = true;
          r.summary = std::move(*s);
          if (plan.compare_at_s) eval::add_figures_at(r.summary, *plan.compare_at_s);
        }
        progress.counted(r.ok, false);
        progress.finished_run();
        progress.set_running(children.size());
        if (r.ok) {
          if (!terminal) {
            progress.line(fmt::format("{} ok {} in {}: {}", progress.counter(), r.name,
                                      clock_text(wall), outcome_text(r.summary)));
          }
        } else {
          progress.line(fmt::format("{} FAILED {} ({}); log: {}", progress.counter(), r.name,
                                    r.failure, r.log.string()));
        }
      }
      if (Clock::now() - last_draw > std::chrono::milliseconds(500)) {
        progress.draw();
        last_draw = Clock::now();
      }
    }
    progress.end();
  }

  for (auto& r : results) {
    if (!r.ok && r.failure.empty()) {
      r.failure = "not run: the evaluation was interrupted";
      r.log.clear();
    }
  }

  if (!write_text(out / "results.csv", eval::results_csv(results))) {
    throw CommandError("cannot write " + (out / "results.csv").string());
  }
  auto plots = eval::write_plots(results, out / "plots");
  if (!plots) throw CommandError(plots.error().message);
  eval::TableContext context;
  context.compare_at_s = plan.compare_at_s;
  context.command = "vantage eval";
  for (const auto& a : argv) context.command += " " + shell_quote(a);
  for (const auto& p : *plots) {
    context.plots.push_back(std::filesystem::relative(p, out).generic_string());
  }
  if (!write_text(out / "table.md", eval::table_markdown(results, context))) {
    throw CommandError("cannot write " + (out / "table.md").string());
  }

  // The headline: each pair of planners on the objects found, per world and bins over all
  // trials (the last comparison of each world and bins).
  for (const auto& [a, b] : eval::planner_pairs(eval::planners_of(results))) {
    const auto comparisons = eval::compare_planners(results, a, b, "objects_detected");
    for (std::size_t i = 0; i < comparisons.size(); ++i) {
      const eval::Comparison& c = comparisons[i];
      const bool last = i + 1 == comparisons.size() || comparisons[i + 1].world != c.world ||
                        comparisons[i + 1].bins != c.bins;
      if (!last || c.t.n == 0) continue;
      std::printf(
          "%s, %d bins: %s - %s objects found %+.2f over %zu pairs (t-test p %s, "
          "Wilcoxon p %s)\n",
          c.world.c_str(), c.bins, a.c_str(), b.c_str(), c.t.mean_difference, c.t.n,
          eval::format_p(c.t.p).c_str(), eval::format_p(c.wilcoxon.p).c_str());
    }
  }
  std::size_t failed = 0;
  for (const auto& r : results) failed += r.ok ? 0 : 1;
  std::printf("wrote %s, %s and %zu plots in %s\n", (out / "results.csv").string().c_str(),
              (out / "table.md").string().c_str(), plots->size(), (out / "plots").string().c_str());
  if (interrupted) return 130;
  if (failed > 0) {
    std::fprintf(stderr, "vantage eval: %zu of %zu missions failed (see %s)\n", failed,
                 results.size(), (out / "table.md").string().c_str());
    return 1;
  }
  return 0;
}

}  // namespace vantage::cli
