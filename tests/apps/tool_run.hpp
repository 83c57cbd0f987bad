#pragma once
// Running the built vantage tool from a test, and fresh temporary folders for its output.

#include <cstdio>
#include <filesystem>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

namespace vantage::test {

struct ToolRun {
  int exit_code = -1;
  std::string output;
};

/// Runs build/bin/vantage with `arguments` (already quoted for the shell), stdout and stderr
/// together.
inline ToolRun run_vantage(const std::string& arguments) {
  const std::string command =
      std::string(VANTAGE_BINARY_DIR) + "/bin/vantage " + arguments + " 2>&1";
  ToolRun run;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return run;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) run.output += buffer;
  const int status = ::pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

/// An empty path in the temporary folder, unique to this process: <tmp>/<prefix>_<pid>.
inline std::filesystem::path fresh_folder(const std::string& prefix) {
  const auto path =
      std::filesystem::temp_directory_path() / (prefix + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(path);
  return path;
}

}  // namespace vantage::test
