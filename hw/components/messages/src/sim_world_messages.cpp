#include <vantage/hw/sim_world_messages.hpp>

#include <array>
#include <cmath>
#include <limits>

#include <vantage/convert/geometry.hpp>

namespace vantage::hw {
namespace {

// Indices of x, y and rotation about z in a row-major 6 x 6 (x, y, z, rx, ry, rz) covariance.
constexpr int kPlanarAxes[3] = {0, 1, 5};

std::array<double, 36> planar_covariance(const Eigen::Matrix3d& c) {
  std::array<double, 36> out{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) out[kPlanarAxes[i] * 6 + kPlanarAxes[j]] = c(i, j);
  }
  return out;
}

nav_msgs::msg::Odometry make_odometry(const Pose2& pose, double linear, double angular, Time stamp,
                                      const std::string& frame, const std::string& child) {
  nav_msgs::msg::Odometry m;
  m.header().stamp(convert::to_time_msg(stamp));
  m.header().frame_id(frame);
  m.child_frame_id(child);
  m.pose().pose(convert::to_pose_msg(pose));
  m.twist().twist().linear().x(linear);
  m.twist().twist().angular().z(angular);
  return m;
}

/// Centre (mid height) and size of an object's box.
Eigen::Vector3d box_centre(const sim::SimObject& o) {
  return {o.pose.x, o.pose.y, o.z + 0.5 * o.height};
}
Eigen::Vector3d box_size(const sim::SimObject& o) {
  if (o.shape == sim::Shape::kCylinder) return {2.0 * o.radius, 2.0 * o.radius, o.height};
  return {o.size_x, o.size_y, o.height};
}

}  // namespace

nav_msgs::msg::Odometry odometry_message(const sim::OdometrySample& sample, Time stamp,
                                         const std::string& odom_frame,
                                         const std::string& base_frame) {
  nav_msgs::msg::Odometry m = make_odometry(sample.pose, sample.linear_velocity,
                                            sample.angular_velocity, stamp, odom_frame, base_frame);
  m.pose().covariance(planar_covariance(sample.pose_covariance));
  Eigen::Matrix3d twist = Eigen::Matrix3d::Zero();
  twist(0, 0) = sample.linear_velocity_variance;
  twist(2, 2) = sample.angular_velocity_variance;
  m.twist().covariance(planar_covariance(twist));
  return m;
}

nav_msgs::msg::Odometry ground_truth_message(const sim::OdometrySample& sample, Time stamp,
                                             const std::string& world_frame,
                                             const std::string& base_frame) {
  return make_odometry(sample.ground_truth, sample.true_linear_velocity,
                       sample.true_angular_velocity, stamp, world_frame, base_frame);
}

vantage_msgs::msg::ObjectsInView objects_in_view_message(const sim::World& world,
                                                         const std::vector<sim::ObjectView>& views,
                                                         Time stamp,
                                                         const std::string& camera_frame) {
  vantage_msgs::msg::ObjectsInView m;
  m.header().stamp(convert::to_time_msg(stamp));
  m.header().frame_id(camera_frame);
  m.objects().reserve(views.size());
  for (const sim::ObjectView& v : views) {
    const sim::SimObject& o = world.objects().at(static_cast<std::size_t>(v.object));
    vantage_msgs::msg::ObjectInView out;
    out.id(v.name);
    out.class_name(v.object_class);
    out.visible_x(v.bbox.x);
    out.visible_y(v.bbox.y);
    out.visible_width(v.bbox.width);
    out.visible_height(v.bbox.height);
    out.full_x(v.full_bbox.x);
    out.full_y(v.full_bbox.y);
    out.full_width(v.full_bbox.width);
    out.full_height(v.full_bbox.height);
    out.pixel_area(v.pixel_area);
    out.unoccluded_fraction(v.visible_fraction);
    out.distance(v.distance);
    out.view_angle(v.viewing_angle ? *v.viewing_angle : std::numeric_limits<double>::quiet_NaN());
    const Eigen::Vector3d c = box_centre(o), s = box_size(o);
    out.center_x(c.x());
    out.center_y(c.y());
    out.center_z(c.z());
    out.yaw(o.pose.yaw);
    out.size_x(s.x());
    out.size_y(s.y());
    out.size_z(s.z());
    m.objects().push_back(std::move(out));
  }
  return m;
}

vision_msgs::msg::Detection3DArray world_objects_message(const sim::World& world, Time stamp,
                                                         const std::string& world_frame) {
  vision_msgs::msg::Detection3DArray m;
  m.header().stamp(convert::to_time_msg(stamp));
  m.header().frame_id(world_frame);
  for (const sim::SimObject& o : world.objects()) {
    if (o.object_class.empty()) continue;
    vision_msgs::msg::Detection3D d;
    d.header(m.header());
    vision_msgs::msg::ObjectHypothesisWithPose h;
    h.hypothesis().class_id(o.object_class);
    h.hypothesis().score(1.0);
    Eigen::Isometry3d centre = o.pose.to_isometry3();
    centre.translation() = box_centre(o);
    h.pose().pose(convert::to_pose_msg(centre));
    d.results().push_back(h);
    d.bbox().center(convert::to_pose_msg(centre));
    d.bbox().size(convert::to_vector3_msg(box_size(o)));
    d.id(o.name);
    m.detections().push_back(std::move(d));
  }
  return m;
}

vantage_msgs::msg::Collision collision_message(const sim::World& world,
                                               const sim::CollisionEvent& event, Time stamp,
                                               std::uint32_t total,
                                               const std::string& world_frame) {
  vantage_msgs::msg::Collision m;
  m.header().stamp(convert::to_time_msg(stamp));
  m.header().frame_id(world_frame);
  m.pose(convert::to_pose_msg(event.pose));
  m.obstacle(event.object < 0 ? std::string("wall")
                              : world.objects().at(static_cast<std::size_t>(event.object)).name);
  m.total(total);
  return m;
}

std::vector<geometry_msgs::msg::TransformStamped> mount_transforms(const sim::SensorMount& laser,
                                                                   const sim::SensorMount& camera,
                                                                   const MountFrames& frames,
                                                                   Time stamp) {
  const auto mount = [](const sim::SensorMount& s) {
    Eigen::Isometry3d t = s.planar().to_isometry3();
    t.translation().z() = s.z;
    return t;
  };
  Eigen::Isometry3d optical = Eigen::Isometry3d::Identity();
  optical.linear().col(0) = Eigen::Vector3d(0.0, -1.0, 0.0);  // x: right
  optical.linear().col(1) = Eigen::Vector3d(0.0, 0.0, -1.0);  // y: down
  optical.linear().col(2) = Eigen::Vector3d(1.0, 0.0, 0.0);   // z: forward
  return {
      convert::make_transform_stamped(frames.base, frames.laser, stamp, mount(laser)),
      convert::make_transform_stamped(frames.base, frames.camera_link, stamp, mount(camera)),
      convert::make_transform_stamped(frames.camera_link, frames.camera_optical, stamp, optical)};
}

}  // namespace vantage::hw
