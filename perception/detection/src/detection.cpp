#include <algorithm>
#include <cmath>

#include <vantage/perception/detection.hpp>

namespace vantage::perception {

cv::Rect PixelBox::pixel_rect(cv::Size image) const {
  const int x0 = std::clamp(static_cast<int>(std::floor(x_min)), 0, image.width);
  const int y0 = std::clamp(static_cast<int>(std::floor(y_min)), 0, image.height);
  const int x1 = std::clamp(static_cast<int>(std::ceil(x_max())), 0, image.width);
  const int y1 = std::clamp(static_cast<int>(std::ceil(y_max())), 0, image.height);
  return {x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0)};
}

double box_iou(const PixelBox& a, const PixelBox& b) {
  const double w = std::min(a.x_max(), b.x_max()) - std::max(a.x_min, b.x_min);
  const double h = std::min(a.y_max(), b.y_max()) - std::max(a.y_min, b.y_min);
  if (w <= 0.0 || h <= 0.0) return 0.0;
  const double inter = w * h;
  const double uni = a.area() + b.area() - inter;
  return uni > 0.0 ? inter / uni : 0.0;
}

std::string_view to_string(DetectorError code) {
  switch (code) {
    case DetectorError::kInvalidOptions:
      return "invalid options";
    case DetectorError::kInvalidInput:
      return "invalid input";
    case DetectorError::kModelNotFound:
      return "model not found";
    case DetectorError::kConfigNotFound:
      return "model config not found";
    case DetectorError::kClassNamesNotFound:
      return "class names not found";
    case DetectorError::kClassNamesInvalid:
      return "class names invalid";
    case DetectorError::kModelInvalid:
      return "model invalid";
    case DetectorError::kInference:
      return "inference failed";
    case DetectorError::kUnknownBackend:
      return "unknown detector back-end";
  }
  return "unknown";
}

}  // namespace vantage::perception
