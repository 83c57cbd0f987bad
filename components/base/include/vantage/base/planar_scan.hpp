#pragma once
// A planar range scan in its sensor frame (e.g. `laser`): beam i points at
// angle_min + i * angle_increment radians, counter-clockwise from the sensor's x axis.
// The same meaning as sensor_msgs/LaserScan, without the message.

#include <cmath>
#include <cstddef>
#include <vector>

#include <vantage/base/time.hpp>

namespace vantage {

struct PlanarScan {
  Time stamp;                    ///< acquisition time of the first beam
  double angle_min = 0.0;        ///< radians
  double angle_increment = 0.0;  ///< radians between beams
  double time_increment = 0.0;   ///< seconds between beams
  double range_min = 0.0;        ///< metres; shorter readings are invalid
  double range_max = 0.0;        ///< metres; +inf means no return within range_max
  std::vector<float> ranges;     ///< metres; +inf no return, NaN invalid
  std::vector<float> intensities;  ///< optional, empty or one per beam

  double angle(std::size_t i) const { return angle_min + static_cast<double>(i) * angle_increment; }
  /// A finite reading within [range_min, range_max].
  bool is_hit(std::size_t i) const {
    const float r = ranges[i];
    return std::isfinite(r) && r >= range_min && r <= range_max;
  }
  /// No return within range_max (the beam crossed free space up to range_max).
  bool is_no_return(std::size_t i) const { return std::isinf(ranges[i]) && ranges[i] > 0; }
};

}  // namespace vantage
