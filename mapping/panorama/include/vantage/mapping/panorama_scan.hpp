#pragma once
// A planar scan from a panorama's depth, for insertion into the angle grid: the rows around the
// horizon, one beam per group of columns, in the panorama frame (sensor pose:
// panorama_scan_pose()).

#include <limits>

#include <vantage/base/options_fwd.hpp>
#include <vantage/base/planar_scan.hpp>
#include <vantage/base/pose2.hpp>
#include <vantage/base/result.hpp>
#include <vantage/mapping/panorama.hpp>

namespace vantage::mapping {

struct PanoramaScanOptions {
  /// Rows whose centre elevation lies in [elevation_min, elevation_max] radians contribute.
  double elevation_min = -0.035;
  double elevation_max = 0.035;
  /// Columns per beam; must divide the panorama's columns (1 = one beam per column).
  int columns_per_beam = 4;
  double range_min = 0.45;  ///< metres (the seed's depth-scan limits)
  double range_max = 5.0;
  /// Radians. A depth camera measures nothing beyond its range (depth 0, as too near or a
  /// surface that returns no depth): a run of beams without reading at least this wide looked
  /// into open space and clears to range_max (+inf) when its neighbouring readings lie in the
  /// last tenth of [range_min, range_max] or beyond (the seed's rule asks only that they be
  /// nearer range_max than range_min; its 6 Xtion columns: 0.54 degree), or, beam by beam,
  /// where the rows below the horizon saw the floor that far (an opening between near walls).
  /// Other runs stay unknown (NaN): a screen on a wall 3 m away bounds the floor and its
  /// neighbours at 3 m, so it does not clear through the wall. 0 = never.
  double no_return_min_width = 0.0095;

  /// Each option with its range, unit and description; to_planar_scan() checks the rest
  /// (range_min < range_max, elevation_min <= elevation_max, columns_per_beam dividing the
  /// panorama's columns).
  static const options::Schema<PanoramaScanOptions>& schema();
};

/// Beam i points at -pi + (i + 0.5) * columns_per_beam * step (counter-clockwise, panorama
/// frame) and reads the nearest cylinder distance within [range_min, range_max] over its rows
/// and columns (as depthimage_to_laserscan takes the nearest); +inf when all its samples lie
/// beyond range_max (free to range_max) or it belongs to a wide run without readings that
/// faces open space (no_return_min_width), NaN when it has none in range (ignored by the
/// grid).
Result<PlanarScan, PanoramaError> to_planar_scan(const Panorama& panorama,
                                                 const PanoramaScanOptions& options = {});

/// The planar pose of the panorama frame in frame_id (x, y, yaw).
inline Pose2 panorama_scan_pose(const Panorama& panorama) {
  return Pose2::from_isometry3(panorama.pose);
}

}  // namespace vantage::mapping
