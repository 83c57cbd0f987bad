#include <algorithm>
#include <cmath>
#include <iterator>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <vantage/convert/geometry.hpp>
#include <vantage/convert/image.hpp>
#include <vantage/mapping/convert/panorama.hpp>

namespace vantage::convert {

namespace {

constexpr const char* kRgbFormat = "rgb8; png compressed bgr8";
constexpr const char* kDepthFormat = "16UC1; png compressed mono16";

// The header fields (stamps, frame, pose, projection) of a Panorama or CompressedPanorama.
template <typename Msg>
Result<mapping::Panorama, PanoramaMessageError> panorama_header(const Msg& msg) {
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
  return p;
}

template <typename Msg>
void set_panorama_header(Msg& m, const mapping::Panorama& p, std::uint64_t capture_id) {
  const mapping::CylindricalProjection& proj = p.projection;
  m.header().stamp(to_time_msg(p.stamp));
  m.header().frame_id(p.frame_id);
  m.capture_id(capture_id);
  m.end_stamp(to_time_msg(p.end_stamp));
  m.pose(to_pose_msg(p.pose));
  m.columns(static_cast<std::uint32_t>(proj.columns));
  m.rows(static_cast<std::uint32_t>(proj.rows));
  m.top(proj.top);
  m.frame_count(static_cast<std::uint32_t>(p.frame_count));
}

Result<void, PanoramaMessageError> check_images(const mapping::Panorama& p,
                                                std::uint64_t capture_id) {
  const mapping::CylindricalProjection& proj = p.projection;
  const cv::Size size(proj.columns, proj.rows);
  if (p.rgb.type() != CV_8UC3 || p.rgb.size() != size || p.depth.type() != CV_16UC1 ||
      p.depth.size() != size) {
    return fail(PanoramaMessageError::kBadImage,
                "panorama {}: images must be CV_8UC3 and CV_16UC1 of {}x{} (its projection)",
                capture_id, proj.columns, proj.rows);
  }
  return {};
}

Result<void, PanoramaMessageError> check_decoded(const mapping::Panorama& p, const cv::Mat& rgb,
                                                 const cv::Mat& depth,
                                                 std::uint64_t capture_id) {
  const cv::Size size(p.projection.columns, p.projection.rows);
  if (rgb.size() != size || depth.size() != size) {
    return fail(PanoramaMessageError::kBadImage,
                "panorama {}: images of {}x{} and {}x{} for a {}x{} projection", capture_id,
                rgb.cols, rgb.rows, depth.cols, depth.rows, size.width, size.height);
  }
  return {};
}

sensor_msgs::msg::CompressedImage compressed(const cv::Mat& image, const char* format,
                                             const mapping::Panorama& p, int png_level) {
  sensor_msgs::msg::CompressedImage m;
  m.header().stamp(to_time_msg(p.stamp));
  m.header().frame_id(p.frame_id);
  m.format(format);
  std::vector<std::uint8_t> bytes;
  cv::imencode(".png", image, bytes, {cv::IMWRITE_PNG_COMPRESSION, png_level});
  m.data(std::move(bytes));
  return m;
}

// The PNG in `m`, of the OpenCV type `type`; an empty matrix when it is not one.
cv::Mat decompressed(const sensor_msgs::msg::CompressedImage& m, int type) {
  static constexpr std::uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  const auto& data = m.data();
  if (data.size() < sizeof(kPngSignature) ||
      !std::equal(std::begin(kPngSignature), std::end(kPngSignature), data.begin())) {
    return {};
  }
  cv::Mat image = cv::imdecode(data, cv::IMREAD_UNCHANGED);
  if (image.empty() || image.type() != type) return {};
  return image;
}

}  // namespace

Result<vantage_msgs::msg::Panorama, PanoramaMessageError> to_message(const mapping::Panorama& p,
                                                                     std::uint64_t capture_id) {
  using E = PanoramaMessageError;
  if (auto ok = check_images(p, capture_id); !ok) return std::unexpected(ok.error());
  auto rgb = to_message(p.rgb, "rgb8", p.stamp, p.frame_id);
  auto depth = to_message(p.depth, "16UC1", p.stamp, p.frame_id);
  if (!rgb || !depth) {
    return fail(E::kBadImage, "panorama {}: {}", capture_id,
                rgb ? depth.error().message : rgb.error().message);
  }
  vantage_msgs::msg::Panorama m;
  set_panorama_header(m, p, capture_id);
  m.rgb(std::move(*rgb));
  m.depth(std::move(*depth));
  return m;
}

Result<mapping::Panorama, PanoramaMessageError> from_message(
    const vantage_msgs::msg::Panorama& msg) {
  using E = PanoramaMessageError;
  auto header = panorama_header(msg);
  if (!header) return std::unexpected(header.error());
  mapping::Panorama p = std::move(*header);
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
  if (auto ok = check_decoded(p, *rgb, *depth, msg.capture_id()); !ok) {
    return std::unexpected(ok.error());
  }
  p.rgb = std::move(*rgb);
  p.depth = std::move(*depth);
  return p;
}

Result<vantage_msgs::msg::CompressedPanorama, PanoramaMessageError> to_compressed_message(
    const mapping::Panorama& p, std::uint64_t capture_id, int png_level) {
  if (auto ok = check_images(p, capture_id); !ok) return std::unexpected(ok.error());
  png_level = std::clamp(png_level, 0, 9);
  cv::Mat bgr;
  cv::cvtColor(p.rgb, bgr, cv::COLOR_RGB2BGR);
  vantage_msgs::msg::CompressedPanorama m;
  set_panorama_header(m, p, capture_id);
  m.rgb(compressed(bgr, kRgbFormat, p, png_level));
  m.depth(compressed(p.depth, kDepthFormat, p, png_level));
  return m;
}

Result<mapping::Panorama, PanoramaMessageError> from_message(
    const vantage_msgs::msg::CompressedPanorama& msg) {
  using E = PanoramaMessageError;
  auto header = panorama_header(msg);
  if (!header) return std::unexpected(header.error());
  mapping::Panorama p = std::move(*header);
  if (msg.rgb().format() != kRgbFormat || msg.depth().format() != kDepthFormat) {
    return fail(E::kBadCompression, "panorama {}: formats must be '{}' and '{}', got '{}' and '{}'",
                msg.capture_id(), kRgbFormat, kDepthFormat, msg.rgb().format(),
                msg.depth().format());
  }
  cv::Mat bgr = decompressed(msg.rgb(), CV_8UC3);
  cv::Mat depth = decompressed(msg.depth(), CV_16UC1);
  if (bgr.empty() || depth.empty()) {
    return fail(E::kBadCompression, "panorama {}: the {} image is not a PNG of {}",
                msg.capture_id(), bgr.empty() ? "colour" : "depth",
                bgr.empty() ? "8-bit BGR" : "16-bit mono");
  }
  if (auto ok = check_decoded(p, bgr, depth, msg.capture_id()); !ok) {
    return std::unexpected(ok.error());
  }
  cv::cvtColor(bgr, p.rgb, cv::COLOR_BGR2RGB);
  p.depth = std::move(depth);
  return p;
}

}  // namespace vantage::convert
