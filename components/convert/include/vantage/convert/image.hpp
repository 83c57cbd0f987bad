#pragma once
// sensor_msgs/Image <-> cv::Mat, and sensor_msgs/CameraInfo <-> PinholeCamera.
// Encodings: rgb8 (CV_8UC3, R G B), bgr8, mono8 (CV_8UC1), 16UC1 (depth in mm), 32FC1.

#include <optional>
#include <string>

#include <opencv2/core/mat.hpp>
#include <sensor_msgs/msg/camera_info.hpp>
#include <sensor_msgs/msg/image.hpp>

#include <vantage/base/camera_model.hpp>
#include <vantage/base/result.hpp>
#include <vantage/base/time.hpp>

namespace vantage::convert {

enum class ImageError { kUnsupportedEncoding, kBadSize };

/// A copy of the image's pixels (row padding in `step` is honoured).
Result<cv::Mat, ImageError> from_message(const sensor_msgs::msg::Image& msg);
/// `encoding` must match the matrix type (rgb8/bgr8: CV_8UC3, mono8: CV_8UC1, 16UC1, 32FC1).
Result<sensor_msgs::msg::Image, ImageError> to_message(const cv::Mat& image,
                                                       const std::string& encoding, Time stamp,
                                                       const std::string& frame_id);

/// Pinhole intrinsics of an undistorted camera (plumb_bob with zero distortion).
sensor_msgs::msg::CameraInfo camera_info(const PinholeCamera& camera, Time stamp,
                                         const std::string& frame_id);
PinholeCamera pinhole(const sensor_msgs::msg::CameraInfo& info);

}  // namespace vantage::convert
