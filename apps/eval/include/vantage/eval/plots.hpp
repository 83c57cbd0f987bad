#pragma once
// Plots of an evaluation, drawn with OpenCV: a small chart model (figures of bar, point and
// line series with axes, ticks, labels and a legend) and the evaluation's figures built on it.

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <vantage/eval/mission.hpp>

namespace vantage::eval {

enum class SeriesKind {
  kBars,     ///< one bar per category (x = category index), whiskers from low/high
  kPoints,   ///< filled circles (scatter)
  kMarkers,  ///< hollow diamonds, e.g. reference values over bars
  kLine,     ///< a polyline through the points in order
  kSteps,    ///< a step function: holds each y until the next x
};

struct Series {
  std::string name;  ///< in the legend unless empty
  SeriesKind kind = SeriesKind::kPoints;
  std::vector<double> x, y;
  std::vector<double> low, high;  ///< whiskers (bars, points), empty for none; NaN skips one
  int colour = 0;                 ///< index into the palette
  bool faint = false;             ///< thin and pale (individual missions under a mean)
  /// Bars and markers over categories: which bar of a category's group this series is, of how
  /// many (bars side by side); -1: the series' order among the bar series.
  int slot = -1;
};

struct Figure {
  std::string title;
  std::string x_label, y_label;
  /// Names of the categories along x (bars); empty for a numeric x axis.
  std::vector<std::string> categories;
  std::vector<Series> series;
  bool y_from_zero = true;  ///< the y axis starts at 0 at the most; whiskers below 0 are cut
  std::string note;         ///< a line under the title, e.g. what the data leave out
};

/// About `target` round tick values (1, 2 or 5 times a power of ten) covering [low, high].
std::vector<double> nice_ticks(double low, double high, int target = 6);

/// The figure drawn on a white BGR image of `width` x `height` pixels.
cv::Mat render(const Figure& figure, int width = 1100, int height = 600);

/// The BGR colour of palette index `i` (10 distinct colours, repeating).
cv::Scalar palette(int i);

/// The evaluation's figures for `world`, from the missions that finished:
///   objects found (lenient) per planner and trial: bars with 95% CI whiskers;
///   panoramas per planner and trial, with the seed paper's Table I as markers (perch_office);
///   objects found against distance travelled: a scatter per planner;
///   objects found, panoramas and explored area against simulated time: each mission faint,
///   the planner's mean over its missions bold. Objects found and explored area come from the
///   summaries' "timeline" (its objects_detected and explored_area_m2) when every mission has
///   one; without it, objects count from the first panorama that saw them (see
///   objects_found_over_time) and the explored area is a point per mission at its end.
/// Each comes with a file name stem: <world>_objects_by_trial, <world>_panoramas_by_trial,
/// <world>_objects_vs_distance, <world>_objects_vs_time, <world>_panoramas_vs_time,
/// <world>_area_vs_time.
struct NamedFigure {
  std::string stem;
  Figure figure;
};
std::vector<NamedFigure> evaluation_figures(std::span<const MissionResult> missions,
                                            const std::string& world);

/// Writes every world's evaluation figures as <folder>/<stem>.png (folder created); returns
/// the files written.
EvalResult<std::vector<std::filesystem::path>> write_plots(std::span<const MissionResult> missions,
                                                           const std::filesystem::path& folder);

}  // namespace vantage::eval
