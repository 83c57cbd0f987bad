#pragma once
// The perception module's messages: vision_msgs/Detection2DArray <-> perception::Detection,
// vantage_msgs/ObjectInView (simulator ground truth) -> ObjectInView + world box, and fused
// objects -> vision_msgs/Detection3DArray and vantage_msgs/FusedObjects. Built with the
// perception module and the framework (vantage::perception_convert).
//
// Detection2D: bbox.center = box centre, size_x/size_y = width/height (pixels), theta 0;
// results = one ObjectHypothesisWithPose {class_id = class name, score} (pose unused: identity);
// masks are not carried. Detection3D: bbox centre pose (metres, yaw about z) and full size;
// results = one hypothesis {class name, confidence} with the box centre as its pose; id = the
// object id as a decimal string.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <vantage/base/time.hpp>
#include <vantage/perception/detection.hpp>
#include <vantage/perception/evaluation.hpp>
#include <vantage/perception/objects.hpp>

#include <std_msgs/msg/header.hpp>
#include <vantage_msgs/msg/fused_objects.hpp>
#include <vantage_msgs/msg/object_in_view.hpp>
#include <vision_msgs/msg/detection2_d_array.hpp>
#include <vision_msgs/msg/detection3_d_array.hpp>

namespace vantage::convert {

/// Detections of one image or panorama; every Detection2D gets `header` and the id
/// "<id_prefix><index>" (index 0, 1, ... in the given order).
vision_msgs::msg::Detection2DArray to_message(std::span<const perception::Detection> detections,
                                              const std_msgs::msg::Header& header,
                                              std::string_view id_prefix);
/// The detections of a message, in its order: class and score from the best-scored hypothesis
/// (class "" and score 0 without any), class_id -1, no mask, truth_id -1.
std::vector<perception::Detection> from_message(const vision_msgs::msg::Detection2DArray& msg);

/// The camera-frame figures of one ground-truth object (box = its visible box), with `id`.
/// view_angle is taken as it comes (NaN: no preferred side).
perception::ObjectInView view_from_message(const vantage_msgs::msg::ObjectInView& msg, int id);
/// The object's box in the world (centre, yaw, full size; map frame).
perception::Box3 world_box_from_message(const vantage_msgs::msg::ObjectInView& msg);

/// Fused objects in `frame_id` at `stamp`.
vision_msgs::msg::Detection3DArray to_detection3d_message(
    std::span<const perception::FusedObject> objects, Time stamp, const std::string& frame_id);
vantage_msgs::msg::FusedObjects to_fused_objects_message(
    std::span<const perception::FusedObject> objects, Time stamp, const std::string& frame_id);
/// The fused objects of a message (labels are not carried: `labels` stays empty).
std::vector<perception::FusedObject> fused_objects_from_message(
    const vantage_msgs::msg::FusedObjects& msg);
/// Ground-truth objects from the simulator's /sim/world_objects: id, class of the first
/// hypothesis, box (centre, yaw about z, full size).
std::vector<perception::GroundTruthObject> ground_truth_from_message(
    const vision_msgs::msg::Detection3DArray& msg);

}  // namespace vantage::convert
