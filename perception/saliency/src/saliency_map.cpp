#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include <vantage/perception/saliency.hpp>

namespace vantage::perception {
namespace {

using Pyramid = std::vector<std::vector<cv::Mat>>;  // [layer][scale], CV_32F

void blur(const cv::Mat& src, cv::Mat& dst, double sigma) {
  cv::GaussianBlur(src, dst, cv::Size(), sigma, sigma, cv::BORDER_REPLICATE);
}

cv::Mat half(const cv::Mat& src) {
  cv::Mat dst;
  cv::resize(src, dst, cv::Size(std::max(1, src.cols / 2), std::max(1, src.rows / 2)), 0, 0,
             cv::INTER_NEAREST);
  return dst;
}

int layer_count(cv::Size size, const SaliencyOptions& o) {
  const int max_layer = static_cast<int>(std::floor(std::log2(std::min(size.width, size.height))));
  return std::min(max_layer, o.stop_layer) + 1 - o.start_layer;
}

// Lowe-style scale space: within a layer, scale s has total smoothing sigma * 2^(s / n) reached
// incrementally; the next layer starts from the (n+1)-th scale subsampled by two.
Pyramid centre_pyramid(const cv::Mat& plane, int layers, const SaliencyOptions& o) {
  const double sigma = o.center_sigma;
  const int n = o.scales_per_layer;
  cv::Mat base = plane;
  for (int l = 0; l < o.start_layer; ++l) {
    cv::Mat smoothed;
    blur(base, smoothed, 2.0 * sigma);
    base = half(smoothed);
  }
  Pyramid pyr(static_cast<std::size_t>(layers));
  for (int l = 0; l < layers; ++l) {
    auto& scales = pyr[static_cast<std::size_t>(l)];
    scales.resize(static_cast<std::size_t>(n) + 1);
    double previous = 0.0;
    for (int s = 0; s <= n; ++s) {
      const double total = sigma * std::pow(2.0, static_cast<double>(s) / n);
      cv::Mat& dst = scales[static_cast<std::size_t>(s)];
      if (s == 0 && l == 0) {
        blur(base, dst, total);
      } else if (s == 0) {
        dst = half(pyr[static_cast<std::size_t>(l) - 1][static_cast<std::size_t>(n)]);
      } else {
        blur(scales[static_cast<std::size_t>(s) - 1], dst,
             std::sqrt(total * total - previous * previous));
      }
      previous = total;
    }
  }
  for (auto& scales : pyr) scales.pop_back();  // the extra scale only seeds the next layer
  return pyr;
}

cv::Mat fuse(const std::vector<cv::Mat>& maps, cv::Size size, SaliencyFusion op) {
  cv::Mat fused = cv::Mat::zeros(size, CV_32F);
  cv::Mat resized;
  for (const cv::Mat& m : maps) {
    const cv::Mat* src = &m;
    if (m.size() != size) {
      cv::resize(m, resized, size, 0, 0, cv::INTER_CUBIC);
      src = &resized;
    }
    if (op == SaliencyFusion::kMax) {
      cv::max(fused, *src, fused);
    } else {
      fused += *src;
    }
  }
  if (op == SaliencyFusion::kArithmeticMean && !maps.empty()) {
    fused /= static_cast<double>(maps.size());
  }
  return fused;
}

std::array<cv::Mat, 3> opponent_planes(const cv::Mat& rgb) {
  cv::Mat f;
  rgb.convertTo(f, CV_32FC3, 1.0 / 255.0);
  std::array<cv::Mat, 3> c;  // R, G, B in [0, 1]
  cv::split(f, c.data());
  std::array<cv::Mat, 3> planes;
  planes[0] = (c[0] + c[1] + c[2]) / 3.0;  // intensity
  planes[1] = c[0] - c[1];                 // red-green
  planes[2] = c[2] - (c[0] + c[1]) * 0.5;  // blue-yellow
  return planes;
}

}  // namespace

cv::Mat compute_saliency_map(const cv::Mat& rgb, const SaliencyOptions& o) {
  CV_Assert(rgb.type() == CV_8UC3 && !rgb.empty());
  const int layers = layer_count(rgb.size(), o);
  if (layers < 1) return cv::Mat::zeros(rgb.size(), CV_32F);

  const auto planes = opponent_planes(rgb);
  const double surround_extra =
      std::sqrt(o.surround_sigma * o.surround_sigma - o.center_sigma * o.center_sigma);
  const int n = o.scales_per_layer;

  // contrast[channel][polarity] = on-off / off-on maps over all layers and scales.
  std::array<std::array<std::vector<cv::Mat>, 2>, 3> contrast;
  // With mean fusion the saliency map is linear in the contrast maps and on-off + off-on =
  // |centre - surround|, so one sum per layer, resized once, gives the same map.
  std::vector<cv::Mat> layer_sums(static_cast<std::size_t>(layers));
  const bool mean = o.fusion == SaliencyFusion::kArithmeticMean;

  for (std::size_t ch = 0; ch < 3; ++ch) {
    const Pyramid centre = centre_pyramid(planes[ch], layers, o);
    for (int l = 0; l < layers; ++l) {
      for (int s = 0; s < n; ++s) {
        const cv::Mat& c = centre[static_cast<std::size_t>(l)][static_cast<std::size_t>(s)];
        cv::Mat surround;
        blur(c, surround, surround_extra * std::pow(2.0, static_cast<double>(s) / n));
        const cv::Mat diff = c - surround;
        if (mean) {
          cv::Mat& sum = layer_sums[static_cast<std::size_t>(l)];
          if (sum.empty()) sum = cv::Mat::zeros(c.size(), CV_32F);
          sum += cv::abs(diff);
        } else {
          contrast[ch][0].push_back(cv::max(diff, 0.0));
          contrast[ch][1].push_back(cv::max(-diff, 0.0));
        }
      }
    }
  }

  const cv::Size base_size = mean ? layer_sums[0].size() : contrast[0][0][0].size();
  cv::Mat raw;
  if (mean) {
    // saliency = 1/3 sum_ch 1/2 (F_on + F_off), F = mean over the layers * scales maps.
    const double maps_per_feature = static_cast<double>(layers) * n;
    raw = fuse(layer_sums, base_size, SaliencyFusion::kArithmeticMean);
    raw *= static_cast<double>(layers) / (6.0 * maps_per_feature);
  } else {
    std::vector<cv::Mat> conspicuity;
    for (std::size_t ch = 0; ch < 3; ++ch) {
      const std::vector<cv::Mat> features = {fuse(contrast[ch][0], base_size, o.fusion),
                                             fuse(contrast[ch][1], base_size, o.fusion)};
      conspicuity.push_back(fuse(features, base_size, o.fusion));
    }
    raw = fuse(conspicuity, base_size, o.fusion);
  }

  double lo = 0.0, hi = 0.0;
  cv::minMaxLoc(raw, &lo, &hi);
  if (hi - lo < o.min_contrast) return cv::Mat::zeros(rgb.size(), CV_32F);
  raw = (raw - lo) / (hi - lo);
  cv::Mat out;
  cv::resize(raw, out, rgb.size(), 0, 0, cv::INTER_CUBIC);
  cv::min(cv::max(out, 0.0), 1.0, out);
  return out;
}

}  // namespace vantage::perception
