#include <vantage/convert/geometry.hpp>

#include <string>

namespace vantage::convert {

Time from_msg(const builtin_interfaces::msg::Time& stamp) {
  return Time::from_sec_nanosec(stamp.sec(), stamp.nanosec());
}

builtin_interfaces::msg::Time to_time_msg(Time t) {
  builtin_interfaces::msg::Time m;
  m.sec(t.sec());
  m.nanosec(t.nanosec());
  return m;
}

Eigen::Quaterniond to_eigen(const geometry_msgs::msg::Quaternion& q) {
  return Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z());
}

Eigen::Vector3d to_eigen(const geometry_msgs::msg::Vector3& v) {
  return {v.x(), v.y(), v.z()};
}

Eigen::Vector3d to_eigen(const geometry_msgs::msg::Point& p) {
  return {p.x(), p.y(), p.z()};
}

namespace {

Eigen::Isometry3d isometry(const Eigen::Quaterniond& q, const Eigen::Vector3d& translation) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = q.normalized().toRotationMatrix();
  t.translation() = translation;
  return t;
}

}  // namespace

Eigen::Isometry3d to_eigen(const geometry_msgs::msg::Transform& t) {
  return isometry(to_eigen(t.rotation()), to_eigen(t.translation()));
}

Eigen::Isometry3d to_eigen(const geometry_msgs::msg::Pose& p) {
  return isometry(to_eigen(p.orientation()), to_eigen(p.position()));
}

geometry_msgs::msg::Quaternion to_quaternion_msg(const Eigen::Quaterniond& q) {
  geometry_msgs::msg::Quaternion m;
  m.x(q.x());
  m.y(q.y());
  m.z(q.z());
  m.w(q.w());
  return m;
}

geometry_msgs::msg::Vector3 to_vector3_msg(const Eigen::Vector3d& v) {
  geometry_msgs::msg::Vector3 m;
  m.x(v.x());
  m.y(v.y());
  m.z(v.z());
  return m;
}

geometry_msgs::msg::Point to_point_msg(const Eigen::Vector3d& p) {
  geometry_msgs::msg::Point m;
  m.x(p.x());
  m.y(p.y());
  m.z(p.z());
  return m;
}

geometry_msgs::msg::Transform to_transform_msg(const Eigen::Isometry3d& t) {
  geometry_msgs::msg::Transform m;
  m.translation(to_vector3_msg(t.translation()));
  m.rotation(to_quaternion_msg(Eigen::Quaterniond(t.linear()).normalized()));
  return m;
}

geometry_msgs::msg::Pose to_pose_msg(const Eigen::Isometry3d& t) {
  geometry_msgs::msg::Pose m;
  m.position(to_point_msg(t.translation()));
  m.orientation(to_quaternion_msg(Eigen::Quaterniond(t.linear()).normalized()));
  return m;
}

geometry_msgs::msg::Quaternion yaw_to_quaternion_msg(double yaw) {
  return to_quaternion_msg(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())));
}

geometry_msgs::msg::Pose to_pose_msg(const Pose2& pose) {
  geometry_msgs::msg::Pose m;
  m.position(to_point_msg({pose.x, pose.y, 0.0}));
  m.orientation(yaw_to_quaternion_msg(pose.yaw));
  return m;
}

geometry_msgs::msg::Transform to_transform_msg(const Pose2& pose) {
  geometry_msgs::msg::Transform m;
  m.translation(to_vector3_msg({pose.x, pose.y, 0.0}));
  m.rotation(yaw_to_quaternion_msg(pose.yaw));
  return m;
}

Pose2 to_pose2(const geometry_msgs::msg::Pose& pose) {
  return Pose2::from_isometry3(to_eigen(pose));
}

Pose2 to_pose2(const geometry_msgs::msg::Transform& transform) {
  return Pose2::from_isometry3(to_eigen(transform));
}

geometry_msgs::msg::TransformStamped make_transform_stamped(
    std::string_view parent, std::string_view child, Time stamp,
    const Eigen::Isometry3d& parent_T_child) {
  geometry_msgs::msg::TransformStamped m;
  m.header().stamp(to_time_msg(stamp));
  m.header().frame_id(std::string(parent));
  m.child_frame_id(std::string(child));
  m.transform(to_transform_msg(parent_T_child));
  return m;
}

}  // namespace vantage::convert
