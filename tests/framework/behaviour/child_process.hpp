#pragma once
// Helpers for behaviour tests that start other processes (the vantage CLI): a child process
// whose stdout and stderr go to files the test can poll, and that is always stopped (SIGTERM,
// then SIGKILL, then waitpid) when the test ends, also when it fails. A child also dies with the
// test process (PR_SET_PDEATHSIG), so a crashed or timed-out test leaves nothing running.

#include <cctype>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace vantage::testing {

/// The vantage CLI of this build tree.
inline std::string vantage_cli() {
  return std::string(VANTAGE_BINARY_DIR) + "/bin/vantage";
}

/// Where the behaviour tests' plugin components are built (also on VANTAGE_COMPONENT_PATH).
inline std::filesystem::path test_plugin_dir() {
  return std::filesystem::path(VANTAGE_BINARY_DIR) / "tests" / "plugins";
}

/// A per-test temporary folder, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "vantage_behaviour_XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  /// Writes `text` to `name` inside the folder and returns its path.
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    const auto p = path_ / name;
    std::ofstream(p) << text;
    return p;
  }

 private:
  std::filesystem::path path_;
};

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class ChildProcess {
 public:
  using Environment = std::map<std::string, std::string>;

  /// Starts `argv` (argv[0] is a path) with the test's environment plus `extra_env`.
  ChildProcess(std::vector<std::string> argv, const Environment& extra_env = {})
      : argv_(std::move(argv)),
        out_path_(dir_.path() / "stdout"),
        err_path_(dir_.path() / "stderr") {
    Environment env;
    for (char** e = environ; *e != nullptr; ++e) {
      const std::string kv(*e);
      const auto eq = kv.find('=');
      if (eq != std::string::npos) env[kv.substr(0, eq)] = kv.substr(eq + 1);
    }
    for (const auto& [k, v] : extra_env) env[k] = v;
    std::vector<std::string> env_strings;
    for (const auto& [k, v] : env) env_strings.push_back(k + "=" + v);
    // Everything the child needs is prepared before fork: after it only async-signal-safe calls.
    std::vector<char*> args;
    for (auto& a : argv_) args.push_back(a.data());
    args.push_back(nullptr);
    std::vector<char*> envp;
    for (auto& e : env_strings) envp.push_back(e.data());
    envp.push_back(nullptr);
    const std::string out = out_path_.string();
    const std::string err = err_path_.string();
    const pid_t parent = ::getpid();
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(127);
      // The test blocks no signals the child should see, but the CLI blocks its own.
      sigset_t none;
      sigemptyset(&none);
      ::sigprocmask(SIG_SETMASK, &none, nullptr);
      const int in_fd = ::open("/dev/null", O_RDONLY);
      const int out_fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int err_fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (in_fd < 0 || out_fd < 0 || err_fd < 0) ::_exit(126);
      ::dup2(in_fd, 0);
      ::dup2(out_fd, 1);
      ::dup2(err_fd, 2);
      ::execve(args[0], args.data(), envp.data());
      ::_exit(127);
    }
  }

  ~ChildProcess() { stop(); }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  std::string out() const { return read_text(out_path_); }
  std::string err() const { return read_text(err_path_); }
  /// stdout and stderr, for failure messages.
  std::string output() const { return "--- stdout:\n" + out() + "--- stderr:\n" + err(); }
  std::string command() const {
    std::string s;
    for (const auto& a : argv_) s += (s.empty() ? "" : " ") + a;
    return s;
  }

  /// True while the process has not exited.
  bool running() {
    if (status_) return false;
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == pid_) status_ = status;
    return !status_;
  }

  /// Waits for the process to exit; false when it still runs after `timeout`.
  bool wait_exit(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (running()) {
      if (std::chrono::steady_clock::now() > end) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
  }

  /// Waits until stdout (or stderr) contains `text`, or the process exits, or the timeout.
  bool wait_for_output(const std::string& text,
                       std::chrono::milliseconds timeout = std::chrono::milliseconds(10000),
                       bool in_stderr = false) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (true) {
      if ((in_stderr ? err() : out()).find(text) != std::string::npos) return true;
      if (!running() || std::chrono::steady_clock::now() > end) {
        return (in_stderr ? err() : out()).find(text) != std::string::npos;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  /// SIGTERM, then SIGKILL after `grace`; always reaps the process.
  void stop(std::chrono::milliseconds grace = std::chrono::milliseconds(5000)) {
    if (pid_ <= 0 || status_) return;
    if (running()) {
      ::kill(pid_, SIGTERM);
      if (!wait_exit(grace)) {
        ::kill(pid_, SIGKILL);
        int status = 0;
        ::waitpid(pid_, &status, 0);
        status_ = status;
        killed_ = true;
      }
    }
  }

  /// Exit status once the process ended (running() false).
  bool exited_normally() const { return status_ && WIFEXITED(*status_); }
  int exit_code() const { return status_ && WIFEXITED(*status_) ? WEXITSTATUS(*status_) : -1; }
  int term_signal() const { return status_ && WIFSIGNALED(*status_) ? WTERMSIG(*status_) : 0; }
  /// True when stop() had to use SIGKILL.
  bool had_to_be_killed() const { return killed_; }

 private:
  std::vector<std::string> argv_;
  TempDir dir_;
  std::filesystem::path out_path_;
  std::filesystem::path err_path_;
  pid_t pid_ = -1;
  std::optional<int> status_;
  bool killed_ = false;
};

/// The result of a command that ran to completion.
struct CommandResult {
  bool finished = false;  ///< false: it did not end within the timeout and was killed
  int exit_code = -1;     ///< -1 when it ended by a signal
  int signal = 0;
  std::string out;
  std::string err;
  std::string command;
};

inline std::ostream& operator<<(std::ostream& os, const CommandResult& r) {
  return os << "`" << r.command << "` finished=" << r.finished << " exit=" << r.exit_code
            << " signal=" << r.signal << "\n--- stdout:\n"
            << r.out << "--- stderr:\n"
            << r.err;
}

/// Runs a command to its end (killed after `timeout`).
inline CommandResult run_command(
    std::vector<std::string> argv, const ChildProcess::Environment& extra_env = {},
    std::chrono::milliseconds timeout = std::chrono::milliseconds(20000)) {
  ChildProcess child(std::move(argv), extra_env);
  CommandResult r;
  r.command = child.command();
  r.finished = child.wait_exit(timeout);
  if (!r.finished) child.stop(std::chrono::milliseconds(500));
  r.exit_code = child.exit_code();
  r.signal = child.term_signal();
  r.out = child.out();
  r.err = child.err();
  return r;
}

/// `vantage <args...>` to its end.
inline CommandResult run_vantage(
    std::vector<std::string> args, const ChildProcess::Environment& extra_env = {},
    std::chrono::milliseconds timeout = std::chrono::milliseconds(20000)) {
  args.insert(args.begin(), vantage_cli());
  return run_command(std::move(args), extra_env, timeout);
}

/// A node or container name unique to this test and process ("<prefix>_<test>_<pid>"): tests
/// running in parallel on one DDS domain must not share names.
inline std::string unique_name(const std::string& prefix) {
  std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  for (char& c : test) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return prefix + "_" + test + "_" + std::to_string(::getpid());
}

}  // namespace vantage::testing
