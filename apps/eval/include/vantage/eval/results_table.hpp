#pragma once
// The tables of an evaluation: results.csv (a row per mission) and table.md (the seed paper's
// figures beside the means and confidence intervals of ours, and paired comparisons of
// planners over the same world, trial, seed and bins).

#include <array>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <vantage/eval/mission.hpp>
#include <vantage/eval/statistics.hpp>

namespace vantage::eval {

/// A CSV field as RFC 4180 has it: quoted (quotes doubled) when it holds a comma, a quote, a
/// line break or leading or trailing blanks.
std::string csv_field(std::string_view text);

/// Derived columns of results.csv, after the summary's scalars.
inline constexpr std::string_view kDetectionsPerMetre = "detections_per_m";

/// results.csv: a header, then a row per mission in the order given. Columns: name, status
/// (ok, failed), then every scalar key of the summaries in order of first appearance (world,
/// trial, planner, bins and seed from the mission's settings when it has no summary), then
/// detections_per_m (objects_detected / path_length_m), failure and log.
std::string results_csv(std::span<const MissionResult> missions);

/// The seed paper's Table I: panoramas captured per trial (Mox et al., PERCH, a real Scarab).
struct PaperTrial {
  int trial;
  int csqmi_panoramas;
  int frontier_panoramas;
};
inline constexpr std::array<PaperTrial, 4> kPaperTableI = {
    {{1, 8, 5}, {2, 9, 6}, {3, 8, 6}, {4, 8, 6}}};
/// The world of vantage modelled on the paper's PERCH space.
inline constexpr std::string_view kPaperWorld = "perch_office";

/// A figure of summary.json that table.md summarises.
struct Metric {
  std::string_view key;
  std::string_view label;
  int decimals;
};
/// panoramas, objects_detected, objects_detected_iou, recall, precision, path_length_m,
/// explored_area_m2, sim_time_s.
std::span<const Metric> table_metrics();

/// The values of `key` over the missions that are ok (and have it).
std::vector<double> values_of(std::span<const MissionResult* const> missions, std::string_view key);

/// The planners of the missions in order of first appearance.
std::vector<std::string> planners_of(std::span<const MissionResult> missions);
/// The pairs of planners to compare, (a, b) with a before b in `planners`; csqmi vs frontier
/// first when both are there.
std::vector<std::pair<std::string, std::string>> planner_pairs(
    std::span<const std::string> planners);

/// A paired comparison of planner a against b on one metric, over the missions of one world
/// and bins that both ran with the same trial and seed and that both finished.
struct Comparison {
  std::string world;
  int bins = 0;
  std::optional<int> trial;  ///< every trial when empty
  std::string a, b;
  std::string metric;
  std::vector<double> a_values, b_values;  ///< paired by index
  PairedTTest t;
  WilcoxonTest wilcoxon;
};
/// Comparisons of a against b on `metric`: per world and bins, per trial and over all trials.
std::vector<Comparison> compare_planners(std::span<const MissionResult> missions,
                                         const std::string& a, const std::string& b,
                                         std::string_view metric);

/// What table.md says besides the numbers.
struct TableContext {
  std::string command;             ///< the command line that ran the evaluation
  std::vector<std::string> plots;  ///< plot files, relative to the table
  /// When set, the figures at this simulated time (add_figures_at: panoramas and objects
  /// found) are tabled and compared beside the final ones.
  std::optional<double> compare_at_s;
};
/// table.md.
std::string table_markdown(std::span<const MissionResult> missions, const TableContext& context);

/// "8.2 [7.1, 9.3]" (the interval when n >= 2), "n/a" for no value.
std::string format_mean_interval(const MeanInterval& m, int decimals);
/// A p-value with three significant digits ("0.00283"; "< 1e-6" below that).
std::string format_p(double p);

}  // namespace vantage::eval
