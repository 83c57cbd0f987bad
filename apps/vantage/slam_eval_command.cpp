// vantage slam-eval: the SLAM filter offline on a CARMEN log, scored with the relative-relations
// metric (the tool of mapping/slam/tools; see slam_eval.hpp for its arguments).

#include <cstdio>
#include <string>
#include <vector>

#include "cli.hpp"

#ifdef VANTAGE_WITH_SLAM
#include "slam_eval.hpp"
#endif

namespace vantage::cli {

int slam_eval_command(const std::vector<std::string>& args) {
#ifdef VANTAGE_WITH_SLAM
  return vantage::slam::slam_eval_main(args);
#else
  (void)args;
  std::fputs("vantage slam-eval: this build has no mapping module (VANTAGE_MODULES)\n", stderr);
  return 1;
#endif
}

}  // namespace vantage::cli
