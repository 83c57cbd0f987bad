#pragma once
// Partition of the skeleton at past panorama capture points (Mox et al., Section II-C): CSQMI is
// lowest where a panorama was taken, so the capture points cut the skeleton into segments, and
// each segment holds a local maximum worth visiting.

#include <span>
#include <vector>

#include <Eigen/Core>

#include <vantage/base/options_fwd.hpp>
#include <vantage/grid/grid_geometry.hpp>
#include <vantage/planner/planner_error.hpp>
#include <vantage/planner/skeleton.hpp>

namespace vantage::planner {

struct PartitionOptions {
  double cut_radius = 0.1;         ///< metres; skeleton cells this near a snapped capture go
  double max_snap_distance = 1.0;  ///< metres; captures farther from the skeleton do not cut it

  PlannerResult<void> validate() const;
  /// Names, ranges, units and descriptions of the options above (parameters of a planner).
  static const options::Schema<PartitionOptions>& schema();
};

/// A connected piece of the skeleton. Cells are in breadth-first order from an end of the
/// segment (when it has one), with their hop counts along the segment from cells[0].
struct SkeletonSegment {
  std::vector<grid::CellIndex> cells;
  std::vector<int> hops;
};

struct SkeletonPartition {
  std::vector<SkeletonSegment> segments;
  std::vector<grid::CellIndex> cuts;  ///< the skeleton cell each capture snapped to (if any)
};

/// Snaps each capture position (metres, grid frame) to its nearest skeleton cell, removes the
/// skeleton cells within cut_radius of it and returns the 8-connected pieces that remain.
SkeletonPartition partition_skeleton(const Skeleton& skeleton,
                                     std::span<const Eigen::Vector2d> captures,
                                     const PartitionOptions& options);

}  // namespace vantage::planner
