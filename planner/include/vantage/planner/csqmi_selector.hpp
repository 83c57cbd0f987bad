#pragma once
// The perspective-aware goal selector of the seed paper: CSQMI on the angle grid, searched over
// the skeleton of free space, one local maximum per skeleton segment between past capture
// points, chosen with the travel cost.
//
// Per segment the search evaluates every `candidate_spacing` metres along the segment, then
// climbs from the best sample: every cell within one spacing of the current best (along the
// segment) is evaluated, and the best moves until no neighbour beats it. The result is a local
// maximum of CSQMI along the segment at a fraction of the cost of evaluating every cell
// (candidate_spacing = 0 evaluates every cell, as the seed does).
//
// Score, by `score`:
//   "rate" (default): bits per second of mission time, gain / (capture_time + travel /
//     travel_speed) * exp(-travel_weight * travel): a goal across the building must promise
//     that much more than one next door, so the robot finishes a region before it leaves it.
//   "information": gain * exp(-travel_weight * travel); travel_weight = 0 (the seed) takes the
//     most informative goal wherever it is.

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <vantage/base/options_fwd.hpp>
#include <vantage/planner/csqmi.hpp>
#include <vantage/planner/goal_selector.hpp>
#include <vantage/planner/partition.hpp>
#include <vantage/planner/skeleton.hpp>

namespace vantage::planner {

struct CsqmiSelectorOptions {
  CsqmiOptions csqmi;
  SkeletonOptions skeleton;
  PartitionOptions partition;
  ExclusionOptions exclusion;
  double candidate_spacing = 0.25;  ///< metres along a segment between first-pass evaluations
  double min_information = 20.0;    ///< bits; below this a goal is not worth a panorama
  double travel_weight = 0.0;       ///< 1/m in the score's exp(-travel_weight * travel)
  std::string score = "rate";       ///< "rate" or "information" (see the header comment)
  double capture_time = 30.0;       ///< seconds a panorama takes (set from the manager's)
  double travel_speed = 0.3;        ///< metres per second of travel, on average

  PlannerResult<void> validate() const;
  /// Names, ranges, units and descriptions of the options above (parameters of a planner).
  static const options::Schema<CsqmiSelectorOptions>& schema();
};

/// The local maximum found on one skeleton segment.
struct SegmentMaximum {
  int segment = -1;
  grid::CellIndex cell;
  double information = 0.0;  ///< bits
  std::size_t evaluations = 0;
};

/// Local CSQMI maxima along each segment (see the header comment), skipping cells for which
/// `excluded(cell)` is true (none when empty); segments without an admissible cell give
/// nothing. Every segment cell must lie in the field's region.
std::vector<SegmentMaximum> segment_maxima(
    const SkeletonPartition& partition, CsqmiField& field, double candidate_spacing,
    const std::function<bool(grid::CellIndex)>& excluded = {});

class CsqmiGoalSelector final : public GoalSelector {
 public:
  static PlannerResult<std::unique_ptr<CsqmiGoalSelector>> create(
      const CsqmiSelectorOptions& options);

  std::string_view name() const override { return "csqmi"; }
  bool needs_angle_grid() const override { return true; }
  PlannerResult<GoalDecision> select(const PlanningRequest& request) override;

  const CsqmiSelectorOptions& options() const { return options_; }
  const CsqmiModel& model() const { return model_; }
  /// The skeleton and partition of the last select() (for display and validation).
  const Skeleton& last_skeleton() const { return skeleton_; }
  const SkeletonPartition& last_partition() const { return partition_; }

 private:
  CsqmiGoalSelector(const CsqmiSelectorOptions& options, CsqmiModel model, SkeletonBuilder builder)
      : options_(options), model_(std::move(model)), builder_(std::move(builder)) {}

  CsqmiSelectorOptions options_;
  CsqmiModel model_;
  SkeletonBuilder builder_;
  Skeleton skeleton_;
  SkeletonPartition partition_;
  std::optional<CsqmiField> field_;  ///< kept between steps for its memory
};

}  // namespace vantage::planner
