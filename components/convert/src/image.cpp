#include <vantage/convert/image.hpp>

#include <cstring>

#include <vantage/convert/geometry.hpp>

namespace vantage::convert {

namespace {

int cv_type(const std::string& encoding) {
  if (encoding == "rgb8" || encoding == "bgr8") return CV_8UC3;
  if (encoding == "mono8" || encoding == "8UC1") return CV_8UC1;
  if (encoding == "16UC1" || encoding == "mono16") return CV_16UC1;
  if (encoding == "32FC1") return CV_32FC1;
  return -1;
}

}  // namespace

Result<cv::Mat, ImageError> from_message(const sensor_msgs::msg::Image& msg) {
  const int type = cv_type(msg.encoding());
  if (type < 0) {
    return fail(ImageError::kUnsupportedEncoding, "unsupported image encoding '{}'", msg.encoding());
  }
  const std::size_t row_bytes = msg.width() * CV_ELEM_SIZE(type);
  if (msg.step() < row_bytes || msg.data().size() < static_cast<std::size_t>(msg.step()) * msg.height()) {
    return fail(ImageError::kBadSize, "{}x{} {} image with step {} needs {} bytes, has {}",
                msg.width(), msg.height(), msg.encoding(), msg.step(),
                static_cast<std::size_t>(msg.step()) * msg.height(), msg.data().size());
  }
  cv::Mat out(static_cast<int>(msg.height()), static_cast<int>(msg.width()), type);
  for (std::uint32_t r = 0; r < msg.height(); ++r) {
    std::memcpy(out.ptr(static_cast<int>(r)), msg.data().data() + static_cast<std::size_t>(r) * msg.step(), row_bytes);
  }
  return out;
}

Result<sensor_msgs::msg::Image, ImageError> to_message(const cv::Mat& image,
                                                       const std::string& encoding, Time stamp,
                                                       const std::string& frame_id) {
  if (cv_type(encoding) != image.type()) {
    return fail(ImageError::kUnsupportedEncoding, "a matrix of OpenCV type {} cannot be '{}'",
                image.type(), encoding);
  }
  sensor_msgs::msg::Image m;
  m.header().stamp(to_time_msg(stamp));
  m.header().frame_id(frame_id);
  m.height(static_cast<std::uint32_t>(image.rows));
  m.width(static_cast<std::uint32_t>(image.cols));
  m.encoding(encoding);
  m.is_bigendian(0);
  const std::size_t row_bytes = static_cast<std::size_t>(image.cols) * image.elemSize();
  m.step(static_cast<std::uint32_t>(row_bytes));
  m.data().resize(row_bytes * static_cast<std::size_t>(image.rows));
  for (int r = 0; r < image.rows; ++r) {
    std::memcpy(m.data().data() + row_bytes * static_cast<std::size_t>(r), image.ptr(r), row_bytes);
  }
  return m;
}

sensor_msgs::msg::CameraInfo camera_info(const PinholeCamera& c, Time stamp,
                                         const std::string& frame_id) {
  sensor_msgs::msg::CameraInfo m;
  m.header().stamp(to_time_msg(stamp));
  m.header().frame_id(frame_id);
  m.width(static_cast<std::uint32_t>(c.width));
  m.height(static_cast<std::uint32_t>(c.height));
  m.distortion_model("plumb_bob");
  m.d({0.0, 0.0, 0.0, 0.0, 0.0});
  m.k({c.fx, 0.0, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0});
  m.r({1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0});
  m.p({c.fx, 0.0, c.cx, 0.0, 0.0, c.fy, c.cy, 0.0, 0.0, 0.0, 1.0, 0.0});
  return m;
}

PinholeCamera pinhole(const sensor_msgs::msg::CameraInfo& info) {
  PinholeCamera c;
  c.width = static_cast<int>(info.width());
  c.height = static_cast<int>(info.height());
  c.fx = info.k()[0];
  c.cx = info.k()[2];
  c.fy = info.k()[4];
  c.cy = info.k()[5];
  return c;
}

}  // namespace vantage::convert
