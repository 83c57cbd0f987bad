#include <cmath>
#include <cstdlib>

#include <Eigen/Geometry>

#include <vantage/convert/geometry.hpp>
#include <vantage/perception/convert/detection.hpp>

namespace vantage::convert {
namespace {

geometry_msgs::msg::Pose box_pose(const perception::Box3& box) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = box.center;
  t.linear() = Eigen::AngleAxisd(box.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return to_pose_msg(t);
}

vision_msgs::msg::BoundingBox3D box_message(const perception::Box3& box) {
  vision_msgs::msg::BoundingBox3D b;
  b.center(box_pose(box));
  b.size(to_vector3_msg(box.size));
  return b;
}

perception::Box3 box_from_message(const vision_msgs::msg::BoundingBox3D& b) {
  perception::Box3 box;
  const Pose2 pose = to_pose2(b.center());
  box.center = to_eigen(b.center().position());
  box.yaw = pose.yaw;
  box.size = to_eigen(b.size());
  return box;
}

}  // namespace

vision_msgs::msg::Detection2DArray to_message(std::span<const perception::Detection> detections,
                                              const std_msgs::msg::Header& header,
                                              std::string_view id_prefix) {
  vision_msgs::msg::Detection2DArray out;
  out.header(header);
  out.detections().reserve(detections.size());
  for (std::size_t i = 0; i < detections.size(); ++i) {
    const perception::Detection& d = detections[i];
    vision_msgs::msg::Detection2D m;
    m.header(header);
    vision_msgs::msg::ObjectHypothesisWithPose h;
    h.hypothesis().class_id(d.class_name);
    h.hypothesis().score(d.score);
    h.pose().pose().orientation().w(1.0);
    m.results().push_back(std::move(h));
    const cv::Point2d c = d.box.center();
    m.bbox().center().position().x(c.x);
    m.bbox().center().position().y(c.y);
    m.bbox().center().theta(0.0);
    m.bbox().size_x(d.box.width);
    m.bbox().size_y(d.box.height);
    m.id(std::string(id_prefix) + std::to_string(i));
    out.detections().push_back(std::move(m));
  }
  return out;
}

std::vector<perception::Detection> from_message(const vision_msgs::msg::Detection2DArray& msg) {
  std::vector<perception::Detection> out;
  out.reserve(msg.detections().size());
  for (const vision_msgs::msg::Detection2D& m : msg.detections()) {
    perception::Detection d;
    const double w = m.bbox().size_x();
    const double h = m.bbox().size_y();
    d.box = {m.bbox().center().position().x() - 0.5 * w, m.bbox().center().position().y() - 0.5 * h,
             w, h};
    const vision_msgs::msg::ObjectHypothesisWithPose* best = nullptr;
    for (const auto& r : m.results()) {
      if (best == nullptr || r.hypothesis().score() > best->hypothesis().score()) best = &r;
    }
    if (best != nullptr) {
      d.class_name = best->hypothesis().class_id();
      d.score = best->hypothesis().score();
    }
    out.push_back(std::move(d));
  }
  return out;
}

perception::ObjectInView view_from_message(const vantage_msgs::msg::ObjectInView& msg, int id) {
  perception::ObjectInView v;
  v.id = id;
  v.class_name = msg.class_name();
  v.box = {static_cast<double>(msg.visible_x()), static_cast<double>(msg.visible_y()),
           static_cast<double>(msg.visible_width()), static_cast<double>(msg.visible_height())};
  v.visible_fraction = msg.unoccluded_fraction();
  v.distance = msg.distance();
  v.view_angle = msg.view_angle();
  v.pixel_area = msg.pixel_area();
  return v;
}

perception::Box3 world_box_from_message(const vantage_msgs::msg::ObjectInView& msg) {
  perception::Box3 b;
  b.center = {msg.center_x(), msg.center_y(), msg.center_z()};
  b.size = {msg.size_x(), msg.size_y(), msg.size_z()};
  b.yaw = msg.yaw();
  return b;
}

vision_msgs::msg::Detection3DArray to_detection3d_message(
    std::span<const perception::FusedObject> objects, Time stamp, const std::string& frame_id) {
  vision_msgs::msg::Detection3DArray out;
  out.header().stamp(to_time_msg(stamp));
  out.header().frame_id(frame_id);
  out.detections().reserve(objects.size());
  for (const perception::FusedObject& o : objects) {
    vision_msgs::msg::Detection3D m;
    m.header(out.header());
    vision_msgs::msg::ObjectHypothesisWithPose h;
    h.hypothesis().class_id(o.class_name);
    h.hypothesis().score(o.confidence);
    h.pose().pose(box_pose(o.box));
    m.results().push_back(std::move(h));
    m.bbox(box_message(o.box));
    m.id(std::to_string(o.id));
    out.detections().push_back(std::move(m));
  }
  return out;
}

vantage_msgs::msg::FusedObjects to_fused_objects_message(
    std::span<const perception::FusedObject> objects, Time stamp, const std::string& frame_id) {
  vantage_msgs::msg::FusedObjects out;
  out.header().stamp(to_time_msg(stamp));
  out.header().frame_id(frame_id);
  out.objects().reserve(objects.size());
  for (const perception::FusedObject& o : objects) {
    vantage_msgs::msg::FusedObject m;
    m.id(std::to_string(o.id));
    m.class_name(o.class_name);
    m.confidence(o.confidence);
    m.class_fraction(o.class_fraction);
    m.bbox(box_message(o.box));
    for (const std::int64_t v : o.view_ids) m.capture_ids().push_back(static_cast<std::uint64_t>(v));
    m.detections(static_cast<std::uint32_t>(o.detections));
    m.voxels(static_cast<std::uint32_t>(o.voxels));
    out.objects().push_back(std::move(m));
  }
  return out;
}

std::vector<perception::FusedObject> fused_objects_from_message(
    const vantage_msgs::msg::FusedObjects& msg) {
  std::vector<perception::FusedObject> out;
  out.reserve(msg.objects().size());
  for (const vantage_msgs::msg::FusedObject& m : msg.objects()) {
    perception::FusedObject o;
    o.id = static_cast<perception::LabelId>(std::strtoull(m.id().c_str(), nullptr, 10));
    o.class_name = m.class_name();
    o.confidence = m.confidence();
    o.class_fraction = m.class_fraction();
    o.box = box_from_message(m.bbox());
    for (const std::uint64_t v : m.capture_ids()) o.view_ids.push_back(static_cast<std::int64_t>(v));
    o.detections = static_cast<int>(m.detections());
    o.voxels = m.voxels();
    out.push_back(std::move(o));
  }
  return out;
}

std::vector<perception::GroundTruthObject> ground_truth_from_message(
    const vision_msgs::msg::Detection3DArray& msg) {
  std::vector<perception::GroundTruthObject> out;
  out.reserve(msg.detections().size());
  for (const vision_msgs::msg::Detection3D& d : msg.detections()) {
    perception::GroundTruthObject o;
    o.id = d.id();
    if (!d.results().empty()) o.class_name = d.results().front().hypothesis().class_id();
    o.box = box_from_message(d.bbox());
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace vantage::convert
