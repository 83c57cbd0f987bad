#include <cmath>

#include <vantage/convert/geometry.hpp>
#include <vantage/convert/image.hpp>
#include <vantage/mapping/convert/panorama.hpp>

namespace vantage::convert {

Result<vantage_msgs::msg::Panorama, PanoramaMessageError> to_message(const mapping::Panorama& p,
                                                                     std::uint64_t capture_id) {
  using E = PanoramaMessageError;
  const mapping::CylindricalProjection& proj = p.projection;
  const cv::Size size(proj.columns, proj.rows);
  if (p.rgb.type() != CV_8UC3 || p.rgb.size() != size || p.depth.type() != CV_16UC1 ||
      p.depth.size() != size) {
    return fail(E::kBadImage,
                "panorama {}: images must be CV_8UC3 and CV_16UC1 of {}x{} (its projection)",
                capture_id, proj.columns, proj.rows);
  }
  auto rgb = to_message(p.rgb, "rgb8", p.stamp, p.frame_id);
  auto depth = to_message(p.depth, "16UC1", p.stamp, p.frame_id);
  if (!rgb || !depth) {
    return fail(E::kBadImage, "panorama {}: {}", capture_id,
                rgb ? depth.error().message : rgb.error().message);
  }
  vantage_msgs::msg::Panorama m;
  m.header().stamp(to_time_msg(p.stamp));
  m.header().frame_id(p.frame_id);
  m.capture_id(capture_id);
  m.end_stamp(to_time_msg(p.end_stamp));
  m.pose(to_pose_msg(p.pose));
  m.columns(static_cast<std::uint32_t>(proj.columns));
  m.rows(static_cast<std::uint32_t>(proj.rows));
  m.top(proj.top);
  m.frame_count(static_cast<std::uint32_t>(p.frame_count));
  m.rgb(std::move(*rgb));
  m.depth(std::move(*depth));
  return m;
}

Result<mapping::Panorama, PanoramaMessageError> from_message(
    const vantage_msgs::msg::Panorama& msg) {
  using E = PanoramaMessageError;
  if (msg.columns() < 8 || msg.columns() > 65536 || msg.rows() < 1 || msg.rows() > 65536 ||
      !std::isfinite(msg.top())) {
    return fail(E::kBadProjection, "panorama {}: bad projection ({} columns, {} rows, top {})",
                msg.capture_id(), msg.columns(), msg.rows(), msg.top());
  }
  const auto& q = msg.pose().orientation();
  const auto& t = msg.pose().position();
  const double norm = std::sqrt(q.x() * q.x() + q.y() * q.y() + q.z() * q.z() + q.w() * q.w());
  if (!std::isfinite(norm) || norm < 1e-6 || !std::isfinite(t.x()) || !std::isfinite(t.y()) ||
      !std::isfinite(t.z())) {
    return fail(E::kBadProjection, "panorama {}: the pose is not finite or has a zero quaternion",
                msg.capture_id());
  }
  mapping::Panorama p;
  p.stamp = from_msg(msg.header().stamp());
  p.end_stamp = from_msg(msg.end_stamp());
  p.frame_id = msg.header().frame_id();
  p.pose = to_eigen(msg.pose());
  p.projection = {static_cast<int>(msg.columns()), static_cast<int>(msg.rows()), msg.top()};
  p.frame_count = static_cast<int>(msg.frame_count());
  if (msg.rgb().encoding() != "rgb8" || msg.depth().encoding() != "16UC1") {
    return fail(E::kBadImage, "panorama {}: images must be rgb8 and 16UC1, got {} and {}",
                msg.capture_id(), msg.rgb().encoding(), msg.depth().encoding());
  }
  auto rgb = from_message(msg.rgb());
  auto depth = from_message(msg.depth());
  if (!rgb || !depth) {
    return fail(E::kBadImage, "panorama {}: {}", msg.capture_id(),
                rgb ? depth.error().message : rgb.error().message);
  }
  const cv::Size size(p.projection.columns, p.projection.rows);
  if (rgb->size() != size || depth->size() != size) {
    return fail(E::kBadImage, "panorama {}: images of {}x{} and {}x{} for a {}x{} projection",
                msg.capture_id(), rgb->cols, rgb->rows, depth->cols, depth->rows, size.width,
                size.height);
  }
  p.rgb = std::move(*rgb);
  p.depth = std::move(*depth);
  return p;
}

}  // namespace vantage::convert
