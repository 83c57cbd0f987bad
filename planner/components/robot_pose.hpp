#pragma once
// The robot's pose in the map frame from TF, as fresh as the transforms allow: with an odometry
// frame, map <- odom at its latest stamp composed with odom <- base_link at its latest stamp
// (SLAM corrects slowly, odometry is fast), else map <- base_link at the latest common time.

#include <expected>
#include <string>

#include <fmt/format.h>

#include <vantage/base/options.hpp>
#include <vantage/base/pose2.hpp>
#include <vantage/base/time.hpp>
#include <vantage/tf/transform_buffer.hpp>

namespace vantage::planner::components {

struct RobotFrames {
  std::string map = "map";
  std::string odom = "odom";  ///< "" = look map <- base directly up
  std::string base = "base_link";
  double timeout = 1.0;  ///< seconds; older transforms do not give a pose

  /// map_frame, odom_frame, base_frame, pose_timeout.
  static const options::Schema<RobotFrames>& schema() {
    static const options::Schema<RobotFrames> s = [] {
      options::Schema<RobotFrames> o;
      o.add("map_frame", &RobotFrames::map, "Frame of the maps, goals and plans")
          .add("odom_frame", &RobotFrames::odom,
               "Odometry frame between map and base (\"\" = none)")
          .add("base_frame", &RobotFrames::base, "Frame of the robot")
          .add("pose_timeout", &RobotFrames::timeout, {0.01, 60.0}, "s",
               "Age after which a transform is too old to use");
      return o;
    }();
    return s;
  }
};

inline std::expected<Pose2, std::string> lookup_robot_pose(const tf::TransformBuffer& buffer,
                                                           const RobotFrames& frames, Time now) {
  // A path of static transforms only (stamp 0) does not age.
  const auto fresh = [&](const tf::StampedTransform& t) -> std::expected<void, std::string> {
    if (!t.stamp.is_zero() && to_seconds(now - t.stamp) > frames.timeout) {
      return std::unexpected(fmt::format("transform {} <- {} is {:.2f} s old (limit {:.2f} s)",
                                         t.target_frame, t.source_frame, to_seconds(now - t.stamp),
                                         frames.timeout));
    }
    return {};
  };
  if (frames.odom.empty()) {
    auto t = buffer.lookup_stamped(frames.map, frames.base, Time());
    if (!t) return std::unexpected(t.error().message);
    if (auto ok = fresh(*t); !ok) return std::unexpected(ok.error());
    return Pose2::from_isometry3(t->transform);
  }
  auto map_odom = buffer.lookup_stamped(frames.map, frames.odom, Time());
  if (!map_odom) return std::unexpected(map_odom.error().message);
  auto odom_base = buffer.lookup_stamped(frames.odom, frames.base, Time());
  if (!odom_base) return std::unexpected(odom_base.error().message);
  if (auto ok = fresh(*odom_base); !ok) return std::unexpected(ok.error());
  if (auto ok = fresh(*map_odom); !ok) return std::unexpected(ok.error());
  return Pose2::from_isometry3(map_odom->transform * odom_base->transform);
}

}  // namespace vantage::planner::components
