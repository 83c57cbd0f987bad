#pragma once
// Sampled next-best-view planning (Surmann, Nuechter, Hertzberg 2003, as described in the
// object-discovery seed): candidate viewpoints p are sampled in the reachable free space and
// scored S(p) = V(p) * exp(-c1 ||r - p||) * exp(-c2 |theta_r - theta_p|), r / theta_r the robot's
// position and heading, theta_p the viewpoint's heading. V comes from one or more ViewGains:
//  - nbv_lines: lines are extracted from the surface cells of the flattened grid (probabilistic
//    Hough transform), their end points sorted by polar angle about the robot, and neighbouring
//    end points of different lines joined by "assumed lines" (the gaps in the outline of what
//    has been seen); V(p) is the length of assumed line visible from p within sensor range and
//    field of view, by ray casting on the grid.
//  - gains of other modules (e.g. on an object map) implement ViewGain the same way.
// On an occupancy grid a gap that opens onto mapped space shows nothing new: with
// only_open_gaps (default) a gap point counts for a viewpoint only when the ray from the
// viewpoint through it goes on into unknown space within sensor range (before an obstacle), as
// through a doorway into an unseen room.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <vantage/base/options_fwd.hpp>
#include <vantage/grid/occupancy_grid.hpp>
#include <vantage/planner/goal_selector.hpp>

namespace vantage::planner {

/// S(p) = gain * exp(-c1 * distance) * exp(-c2 * |turn|): distance metres, turn radians.
double nbv_score(double gain, double distance, double turn, double c1, double c2);

/// What a view from a candidate would reveal. prepare() is called once per planning step with
/// the request, then gain() for every candidate and heading.
class ViewGain {
 public:
  virtual ~ViewGain() = default;
  virtual std::string_view name() const = 0;
  virtual PlannerResult<void> prepare(const PlanningRequest& request) = 0;
  /// Gain of a view from `position` (metres) looking along `yaw` (radians).
  virtual double gain(const Eigen::Vector2d& position, double yaw) const = 0;
  /// Figures of the last prepare() for the decision record.
  virtual std::vector<std::pair<std::string, double>> metrics() const { return {}; }
};

struct WeightedGain {
  std::unique_ptr<ViewGain> gain;
  double weight = 1.0;
};

struct SampledViewOptions {
  int free_threshold = 25;      ///< cells with 0 <= value <= this are free
  int occupied_threshold = 65;  ///< cells with value >= this are occupied
  double clearance = 0.2;       ///< metres; candidates keep this far from non-free cells
  int samples = 200;            ///< candidate viewpoints per planning step
  std::uint64_t seed = 1;  ///< of the sampler (seeded anew at every step: same map, same samples)
  /// Headings tried per candidate: 1 = the heading of the straight line from the robot (for a
  /// 360-degree panorama the view does not depend on it), n > 1 = n headings evenly spread.
  int headings = 1;
  double c1 = 0.2;        ///< 1/m, weight of the distance to the candidate
  double c2 = 0.1;        ///< 1/rad, weight of the turn to the candidate's heading
  double min_gain = 0.5;  ///< below this (gain units) a view is not worth taking
  ExclusionOptions exclusion;

  PlannerResult<void> validate() const;
  /// Names, ranges, units and descriptions of the options above (parameters of a planner).
  static const options::Schema<SampledViewOptions>& schema();
};

/// Samples candidates and scores them with the weighted sum of its gains.
class SampledViewSelector final : public GoalSelector {
 public:
  static PlannerResult<std::unique_ptr<SampledViewSelector>> create(
      std::string name, const SampledViewOptions& options, std::vector<WeightedGain> gains);

  std::string_view name() const override { return name_; }
  PlannerResult<GoalDecision> select(const PlanningRequest& request) override;

 private:
  SampledViewSelector(std::string name, const SampledViewOptions& options,
                      std::vector<WeightedGain> gains)
      : name_(std::move(name)), options_(options), gains_(std::move(gains)) {}
  std::string name_;
  SampledViewOptions options_;
  std::vector<WeightedGain> gains_;
};

struct LineSegment {
  Eigen::Vector2d a{0.0, 0.0};  ///< metres
  Eigen::Vector2d b{0.0, 0.0};
  double length() const { return (b - a).norm(); }
};

struct AssumedLinesOptions {
  int occupied_threshold = 65;
  int free_threshold = 25;
  int hough_votes = 10;          ///< accumulator threshold of the Hough transform
  double min_line_length = 0.3;  ///< metres
  double max_line_gap = 0.1;     ///< metres of missing cells bridged inside one line
  double min_gap = 0.2;          ///< metres; assumed lines shorter than this are not gaps
  bool only_open_gaps = true;
  double sensor_range = 5.0;       ///< metres
  double fov = 6.283185307179586;  ///< radians; 2 pi = a panorama

  PlannerResult<void> validate() const;
  /// Names, ranges, units and descriptions of the options above (parameters of a planner).
  static const options::Schema<AssumedLinesOptions>& schema();
};

/// Line segments through the surface cells (occupied with a free 4-neighbour), by the
/// probabilistic Hough transform (deterministic).
std::vector<LineSegment> extract_lines(const grid::OccupancyGrid& map,
                                       const AssumedLinesOptions& options);

/// Assumed lines: the end points of `lines` sorted by polar angle about `viewpoint`
/// (counter-clockwise), and each pair of neighbours in that order that belong to different
/// lines joined, when at least `min_gap` apart.
std::vector<LineSegment> assumed_lines(std::span<const LineSegment> lines,
                                       const Eigen::Vector2d& viewpoint, double min_gap);

/// V(p) of Surmann et al.: metres of assumed line visible from p.
class AssumedLinesGain final : public ViewGain {
 public:
  static PlannerResult<std::unique_ptr<AssumedLinesGain>> create(
      const AssumedLinesOptions& options);
  std::string_view name() const override { return "assumed_lines"; }
  PlannerResult<void> prepare(const PlanningRequest& request) override;
  double gain(const Eigen::Vector2d& position, double yaw) const override;
  std::vector<std::pair<std::string, double>> metrics() const override;

  const std::vector<LineSegment>& lines() const { return lines_; }
  const std::vector<LineSegment>& assumed() const { return assumed_; }
  /// Points sampled along the assumed lines (one per grid cell of length) that count.
  const std::vector<Eigen::Vector2d>& gap_points() const { return points_; }

 private:
  explicit AssumedLinesGain(const AssumedLinesOptions& options) : options_(options) {}
  AssumedLinesOptions options_;
  const grid::OccupancyGrid* map_ = nullptr;
  std::vector<LineSegment> lines_, assumed_;
  std::vector<Eigen::Vector2d> points_;
  double point_length_ = 0.0;
};

}  // namespace vantage::planner
