// vantage slam-eval: the SLAM filter offline on a CARMEN log, scored with the relative-relations
// metric. The work is done by the program vantage_slam_eval (mapping/slam/tools, see
// slam_eval.hpp for its arguments), installed next to this tool: the verb replaces this process
// with it, so that the run's time and memory are the filter's, not those of the DDS framework
// this tool loads.

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "cli.hpp"
#include <unistd.h>

namespace vantage::cli {

int slam_eval_command(const std::vector<std::string>& args) {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw CommandError("slam-eval: cannot locate this program: " + ec.message());
  const std::filesystem::path program = self.parent_path() / "vantage_slam_eval";
  if (!std::filesystem::exists(program)) {
    throw CommandError("slam-eval: " + program.string() +
                       " is missing (this build has no mapping module: VANTAGE_MODULES)");
  }
  std::vector<std::string> words = {program.string()};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  ::execv(program.c_str(), argv.data());
  throw CommandError("slam-eval: cannot run " + program.string() + ": " + std::strerror(errno));
}

}  // namespace vantage::cli
