#pragma once
// Conversions between geometry_msgs / builtin_interfaces messages and Eigen / vantage types.
// Units are those of the messages: metres, radians, quaternions (x, y, z, w) in Hamilton
// convention as Eigen uses them.

#include <string_view>

#include <Eigen/Geometry>

#include <vantage/base/pose2.hpp>
#include <vantage/base/time.hpp>

#include <builtin_interfaces/msg/time.hpp>
#include <geometry_msgs/msg/point.hpp>
#include <geometry_msgs/msg/pose.hpp>
#include <geometry_msgs/msg/quaternion.hpp>
#include <geometry_msgs/msg/transform.hpp>
#include <geometry_msgs/msg/transform_stamped.hpp>
#include <geometry_msgs/msg/vector3.hpp>

namespace vantage::convert {

/// builtin_interfaces/Time <-> vantage::Time (nanoseconds).
Time from_msg(const builtin_interfaces::msg::Time& stamp);
builtin_interfaces::msg::Time to_time_msg(Time t);

/// The quaternion as it is in the message (not normalised).
Eigen::Quaterniond to_eigen(const geometry_msgs::msg::Quaternion& q);
Eigen::Vector3d to_eigen(const geometry_msgs::msg::Vector3& v);
Eigen::Vector3d to_eigen(const geometry_msgs::msg::Point& p);
/// The rigid transform of the message; its quaternion is normalised first (a non-unit
/// quaternion would otherwise scale). Callers reject zero or non-finite quaternions before.
Eigen::Isometry3d to_eigen(const geometry_msgs::msg::Transform& t);
Eigen::Isometry3d to_eigen(const geometry_msgs::msg::Pose& p);

geometry_msgs::msg::Quaternion to_quaternion_msg(const Eigen::Quaterniond& q);
geometry_msgs::msg::Vector3 to_vector3_msg(const Eigen::Vector3d& v);
geometry_msgs::msg::Point to_point_msg(const Eigen::Vector3d& p);
/// The rotation part of `t` must be orthonormal (an Isometry3d).
geometry_msgs::msg::Transform to_transform_msg(const Eigen::Isometry3d& t);
geometry_msgs::msg::Pose to_pose_msg(const Eigen::Isometry3d& t);

/// Planar poses: z = 0, rotation about z by yaw.
geometry_msgs::msg::Quaternion yaw_to_quaternion_msg(double yaw);
geometry_msgs::msg::Pose to_pose_msg(const Pose2& pose);
geometry_msgs::msg::Transform to_transform_msg(const Pose2& pose);
/// x, y and the yaw of the rotated x axis (height and tilt are dropped).
Pose2 to_pose2(const geometry_msgs::msg::Pose& pose);
Pose2 to_pose2(const geometry_msgs::msg::Transform& transform);

/// A TransformStamped: header.frame_id = parent, child_frame_id = child, transform =
/// parent_T_child.
geometry_msgs::msg::TransformStamped make_transform_stamped(
    std::string_view parent, std::string_view child, Time stamp,
    const Eigen::Isometry3d& parent_T_child);

}  // namespace vantage::convert
