#pragma once
// `vantage slam-eval`: runs the SLAM filter offline on a CARMEN log and scores it with the
// relative-relations metric (Kummerle et al. 2009).
//
//   slam-eval --log FILE --relations FILE [--particles N] [--seed S] [--out DIR] [--json FILE]
//             [--config YAML] [--odometry auto|uncorrected|preceding-odom|laser-line]
//             [--time-offset S] [--tolerance S] [--max-scans N]
//
// Writes into DIR (default ./slam_eval): trajectory.txt (timestamp x y yaw of the best
// particle's trajectory at the processed scans), map.pgm + map.yaml (map_server format) and
// map.png; prints the relations error of the filter, of the log's own laser-line poses and of
// the odometry alone on the same relations, the time per processed scan and the peak memory.
// --json FILE writes those figures as JSON. --config reads SLAM options with gmapping's
// parameter names (see slam_options_from_yaml); --particles and --seed override it.
// --odometry auto uses `uncorrected` for logs written by GMapping (NEFF lines) and
// `laser-line` otherwise.
//
// Exit codes: 0 success, 1 a file or run failed, 2 bad arguments.

#include <ostream>
#include <string>
#include <vector>

namespace vantage::slam {

int slam_eval_main(int argc, char** argv);
/// The same, writing its report to `out` and its errors to `err`.
int slam_eval_main(int argc, char** argv, std::ostream& out, std::ostream& err);
/// The arguments after the verb (the `vantage slam-eval ...` entry point).
int slam_eval_main(const std::vector<std::string>& args);

}  // namespace vantage::slam
