#pragma once
// Where a sensor sits on the robot: base_link <- sensor frame, planar offset (metres), height
// above the floor (metres) and yaw (radians). Sensors are mounted level.

#include <vantage/base/pose2.hpp>

namespace vantage::sim {

struct SensorMount {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  double yaw = 0.0;
  Pose2 planar() const { return {x, y, yaw}; }
};

}  // namespace vantage::sim
