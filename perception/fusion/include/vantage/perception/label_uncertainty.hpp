#pragma once
// Label uncertainty and the information gain of a candidate view, for the object-discovery
// seed's next-best-view planners `nbv_labels` and `nbv_combined` (Section 3.4.2).
//
// Voxel uncertainty: with label confidences c_i, Z = max(1, sum c_i), p_i = c_i / Z and
// p_0 = 1 - sum p_i (no label), u = min(1, H(p) / ln 2) with H the Shannon entropy. A single
// label of confidence 1 gives 0; 0.5 gives 1; two labels of equal confidence give 1.
//
// Label-uncertainty map (on the planner's 2D grid): a cell whose voxel columns the camera never
// saw has uncertainty 1 (unseen space is maximally uncertain); a seen cell has the largest
// uncertainty of the labelled voxels above it, 0 without any.
//
// Gain of a candidate view (planar pose in the grid frame, camera looking along its yaw): rays
// spread evenly over `hfov` walk the occupancy grid with GridLine from min_range to max_range;
// every cell a ray crosses adds (uncertainty of the cell) * (area of the ray's sector within the
// cell, dtheta * (b^2 - a^2) / 2 for the stretch [a, b] of the ray in it); a ray stops after the
// first occupied cell (the surface the camera would see). Unknown cells are crossed (they may be
// free) and cells outside the grid count as unseen. The gain is thus the uncertain area (m^2)
// the view would see; an unobstructed, all-unseen view has gain hfov * (max^2 - min^2) / 2.

#include <span>
#include <vector>

#include <vantage/base/options_fwd.hpp>
#include <vantage/base/pose2.hpp>
#include <vantage/grid/grid_geometry.hpp>
#include <vantage/grid/occupancy_grid.hpp>
#include <vantage/perception/label_map.hpp>

namespace vantage::perception {

/// Uncertainty of one voxel's labels in [0, 1] (formula above); 0 for no label.
double voxel_uncertainty(const VoxelLabels& labels);

struct LabelUncertaintyMap {
  grid::GridGeometry geometry;
  std::vector<float> values;  ///< row-major like the grid, in [0, 1]; 1 = unseen

  float at(grid::CellIndex c) const { return values[geometry.linear(c)]; }
  /// Uncertainty of a cell, 1 outside the map.
  float value_or_unseen(grid::CellIndex c) const { return geometry.contains(c) ? at(c) : 1.0f; }
};

/// The label-uncertainty map of `map` on a grid of the given geometry (frame `map` = grid frame).
LabelUncertaintyMap label_uncertainty_map(const LabelMap& map, const grid::GridGeometry& geometry);

/// The uncertainty map as an occupancy grid of percentages (0..100, rounded), the form it takes
/// on the wire (nav_msgs/OccupancyGrid on /label_uncertainty): 100 = unseen or contradictory.
grid::OccupancyGrid uncertainty_to_grid(const LabelUncertaintyMap& uncertainty);

/// An uncertainty map on `geometry` sampled from such a grid at the cell centres (nearest
/// cell): value / 100; cells outside the grid or with a negative value (unknown) are unseen (1).
LabelUncertaintyMap uncertainty_from_grid(const grid::OccupancyGrid& percent,
                                          const grid::GridGeometry& geometry);

/// The smallest grid of cells of `resolution` (metres, cells aligned to multiples of it) that
/// holds every seen column and labelled voxel of `map`, grown by `margin` metres on each side;
/// width 0 for an empty map.
grid::GridGeometry label_map_bounds(const LabelMap& map, double resolution, double margin);

struct ViewGainOptions {
  double hfov = 6.283185307179586;   ///< radians; 2 pi = a panorama
  double min_range = 0.8;            ///< metres (Xtion depth range)
  double max_range = 3.5;            ///< metres
  double angular_step = 0.00872665;  ///< radians between rays (0.5 deg)
  int occupied_threshold = 65;       ///< grid values >= this are occupied (map_server's 0.65)

  /// The ranges of schema(), then min_range < max_range and angular_step <= hfov.
  FusionResult<void> validate() const;
  /// Names, ranges, units and descriptions of the options.
  static const options::Schema<ViewGainOptions>& schema();
};

/// The label information gain of viewing from `candidate` (m^2, see above). The uncertainty map
/// must have the grid's geometry (checked).
double label_information_gain(const Pose2& candidate, const LabelUncertaintyMap& uncertainty,
                              const grid::OccupancyGrid& grid, const ViewGainOptions& options);

/// The same, building the uncertainty map from the label map (one map per call: to score many
/// candidates build the map once and use the overload above).
double label_information_gain(const Pose2& candidate, const LabelMap& map,
                              const grid::OccupancyGrid& grid, const ViewGainOptions& options);

/// `nbv_combined`: per candidate, label_weight * L_i / max L + (1 - label_weight) * N_i / max N
/// for label gains L and nbv_lines gains N over the same candidates (a term whose maximum is 0
/// contributes 0). Both spans must have the same length (checked); label_weight in [0, 1].
std::vector<double> combined_gains(std::span<const double> label_gains,
                                   std::span<const double> line_gains, double label_weight);

}  // namespace vantage::perception
