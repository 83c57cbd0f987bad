#pragma once
// The skeleton of free space the CSQMI planner searches (Mox et al., Section II-C): threshold the
// flattened occupancy grid, dilate everything that is not free by the clearance (the robot
// radius), keep the free region the robot stands in, thin it to a one-cell-wide 8-connected
// skeleton (Zhang-Suen) and prune short spurs. Cells are those of the input grid (frame `map`).

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include <vantage/base/options_fwd.hpp>
#include <vantage/grid/grid_geometry.hpp>
#include <vantage/grid/occupancy_grid.hpp>
#include <vantage/planner/planner_error.hpp>

namespace vantage::planner {

struct SkeletonOptions {
  /// Cells with 0 <= value <= this are free (percent). The seed thresholds at 10 on unclamped
  /// log-odds; the angle grid clamps at -2 (p = 0.12), so free cells flatten to 12.
  int free_threshold = 25;
  double clearance = 0.2;  ///< metres; free cells nearer than this to non-free are dropped
  /// metres; end branches reaching less than this beyond the largest free disc at their
  /// junction are pruned (a spur from a bump in a wall starts at the corridor's centre line).
  double min_branch_length = 0.5;
  double max_attach_distance = 1.0;  ///< metres the robot may be from the cleared free region

  PlannerResult<void> validate() const;
  /// Names, ranges, units and descriptions of the options above (parameters of a planner).
  static const options::Schema<SkeletonOptions>& schema();
};

struct Skeleton {
  grid::GridGeometry geometry;
  /// The region the skeleton is made of: free cells with clearance, connected to the robot
  /// (1) or not (0); one value per grid cell.
  std::vector<std::uint8_t> region;
  /// 1 on skeleton cells, one value per grid cell.
  std::vector<std::uint8_t> mask;
  /// Skeleton cells in raster order.
  std::vector<grid::CellIndex> cells;
  /// The region cell the robot was attached to; empty when no cleared free space lies within
  /// max_attach_distance of the robot (then region, mask and cells are empty too).
  std::optional<grid::CellIndex> start;

  bool on_skeleton(grid::CellIndex c) const {
    return geometry.contains(c) && mask[geometry.linear(c)] != 0;
  }
  bool in_region(grid::CellIndex c) const {
    return geometry.contains(c) && !region.empty() && region[geometry.linear(c)] != 0;
  }
};

class SkeletonBuilder {
 public:
  static PlannerResult<SkeletonBuilder> create(const SkeletonOptions& options);
  const SkeletonOptions& options() const { return options_; }

  /// The skeleton of the free region containing `robot` (metres, grid frame).
  Skeleton build(const grid::OccupancyGrid& map, const Eigen::Vector2d& robot) const;

 private:
  explicit SkeletonBuilder(const SkeletonOptions& options) : options_(options) {}
  SkeletonOptions options_;
};

/// Zhang-Suen thinning of a row-major binary image (non-zero = foreground) in place; the result
/// holds 1 on the skeleton and 0 elsewhere. Pixels on the image border are never removed. The
/// output equals cv::ximgproc::thinning(..., THINNING_ZHANGSUEN) on the same image; the work is
/// proportional to the foreground area (only pixels whose neighbourhood changed are re-examined)
/// rather than to area times the number of passes.
void thin_zhang_suen(std::span<std::uint8_t> image, int width, int height);

/// Removes end branches (from a skeleton end to the first junction) from a one-cell-wide
/// 8-connected skeleton mask (row-major, 1 = skeleton), repeating while branches are removed:
/// a branch goes when its length minus `clearance` at its junction (metres from that pixel to
/// the edge of the free region; empty = 0 everywhere) is below `min_length` metres. Staircase
/// corners are reduced first so that every line cell has two neighbours. A skeleton that is a
/// single path is left whole.
void prune_spurs(std::span<std::uint8_t> mask, int width, int height, double resolution,
                 double min_length, std::span<const float> clearance = {});

}  // namespace vantage::planner
