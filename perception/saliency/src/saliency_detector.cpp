#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/segmentation.hpp>

#include <vantage/perception/saliency.hpp>

namespace vantage::perception {

DetectorResult<void> SaliencyOptions::validate() const {
  if (!(center_sigma > 0.0 && surround_sigma > center_sigma)) {
    return fail(DetectorError::kInvalidOptions,
                "saliency: need 0 < center_sigma ({}) < surround_sigma ({})", center_sigma,
                surround_sigma);
  }
  if (!(start_layer >= 0 && stop_layer >= start_layer && stop_layer <= 16)) {
    return fail(DetectorError::kInvalidOptions,
                "saliency: need 0 <= start_layer ({}) <= stop_layer ({}) <= 16", start_layer,
                stop_layer);
  }
  if (!(scales_per_layer >= 1 && scales_per_layer <= 8)) {
    return fail(DetectorError::kInvalidOptions, "saliency: scales_per_layer {} not in [1, 8]",
                scales_per_layer);
  }
  if (!(min_contrast >= 0.0))
    return fail(DetectorError::kInvalidOptions, "saliency: min_contrast {} is negative",
                min_contrast);
  if (!(image_scale > 0.0 && image_scale <= 1.0)) {
    return fail(DetectorError::kInvalidOptions, "saliency: image_scale {} not in (0, 1]",
                image_scale);
  }
  if (growth_thresholds.empty())
    return fail(DetectorError::kInvalidOptions, "saliency: growth_thresholds is empty");
  for (const double t : growth_thresholds) {
    if (!(t > 0.0 && t <= 1.0))
      return fail(DetectorError::kInvalidOptions, "saliency: growth threshold {} not in (0, 1]", t);
  }
  if (!(min_mean_saliency >= 0.0 && min_mean_saliency <= 255.0)) {
    return fail(DetectorError::kInvalidOptions, "saliency: min_mean_saliency {} not in [0, 255]",
                min_mean_saliency);
  }
  if (!(max_blob_overlap >= 0.0 && max_blob_overlap <= 1.0)) {
    return fail(DetectorError::kInvalidOptions, "saliency: max_blob_overlap {} not in [0, 1]",
                max_blob_overlap);
  }
  if (max_blobs_per_threshold < 1) {
    return fail(DetectorError::kInvalidOptions, "saliency: max_blobs_per_threshold {} < 1",
                max_blobs_per_threshold);
  }
  if (min_blob_area < 1)
    return fail(DetectorError::kInvalidOptions, "saliency: min_blob_area {} < 1", min_blob_area);
  if (!(segmentation_sigma >= 0.0 && segmentation_k > 0.0 && segmentation_min_size >= 1)) {
    return fail(DetectorError::kInvalidOptions,
                "saliency: segmentation needs sigma >= 0 ({}), k > 0 ({}), min_size >= 1 ({})",
                segmentation_sigma, segmentation_k, segmentation_min_size);
  }
  if (!(segment_min_overlap > 0.0 && segment_min_overlap <= 1.0)) {
    return fail(DetectorError::kInvalidOptions, "saliency: segment_min_overlap {} not in (0, 1]",
                segment_min_overlap);
  }
  if (!(segment_fallback_overlap > 0.0 && segment_fallback_overlap <= segment_min_overlap)) {
    return fail(DetectorError::kInvalidOptions,
                "saliency: need 0 < segment_fallback_overlap ({}) <= segment_min_overlap ({})",
                segment_fallback_overlap, segment_min_overlap);
  }
  if (segment_fallback_overlap < segment_min_overlap && !(segment_overlap_step > 0.0)) {
    return fail(DetectorError::kInvalidOptions,
                "saliency: segment_overlap_step {} must be > 0 with a fallback overlap",
                segment_overlap_step);
  }
  if (!(max_candidate_iou >= 0.0 && max_candidate_iou <= 1.0)) {
    return fail(DetectorError::kInvalidOptions, "saliency: max_candidate_iou {} not in [0, 1]",
                max_candidate_iou);
  }
  return {};
}

cv::Mat segment_image(const cv::Mat& rgb, const SaliencyOptions& o) {
  CV_Assert(rgb.type() == CV_8UC3);
  auto segmenter = cv::ximgproc::segmentation::createGraphSegmentation(
      o.segmentation_sigma, static_cast<float>(o.segmentation_k), o.segmentation_min_size);
  cv::Mat labels;
  segmenter->processImage(rgb, labels);
  return labels;
}

DetectorResult<SaliencyDetector> SaliencyDetector::create(const SaliencyOptions& options) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  return SaliencyDetector(options);
}

SaliencyDetector::Stages SaliencyDetector::run(const cv::Mat& rgb) const {
  Stages stages;
  stages.saliency = compute_saliency_map(rgb, options_);
  cv::Mat sal8;
  stages.saliency.convertTo(sal8, CV_8UC1, 255.0);
  stages.blobs = find_salient_blobs(sal8, options_);
  // Segmentation is the most expensive stage; without a blob there is nothing to segment for.
  if (stages.blobs.empty()) return stages;
  stages.segments = segment_image(rgb, options_);
  stages.candidates = object_candidates(stages.blobs, stages.segments, options_);
  return stages;
}

DetectorResult<std::vector<Detection>> SaliencyDetector::detect(const DetectorFrame& frame) {
  const cv::Mat& rgb = frame.rgb;
  if (rgb.empty() || rgb.type() != CV_8UC3) {
    return fail(DetectorError::kInvalidInput,
                "saliency: needs an rgb8 image (CV_8UC3), got {}x{} of type {}", rgb.cols, rgb.rows,
                rgb.type());
  }
  const double scale = options_.image_scale;
  cv::Mat work = rgb;
  if (scale < 1.0) {
    const cv::Size size(std::max(1, static_cast<int>(std::lround(rgb.cols * scale))),
                        std::max(1, static_cast<int>(std::lround(rgb.rows * scale))));
    cv::resize(rgb, work, size, 0, 0, cv::INTER_AREA);
  }
  const double sx = static_cast<double>(rgb.cols) / work.cols;
  const double sy = static_cast<double>(rgb.rows) / work.rows;
  const Stages stages = run(work);

  std::vector<Detection> out;
  out.reserve(stages.candidates.size());
  for (const ObjectCandidate& c : stages.candidates) {
    Detection d;
    d.class_name = options_.class_name;
    d.score = stages.blobs[c.blob].mean_saliency / 255.0;
    if (work.size() == rgb.size()) {
      d.mask_roi = c.roi;
      d.mask = c.mask;
    } else {
      const int x0 = std::clamp(static_cast<int>(std::floor(c.roi.x * sx)), 0, rgb.cols - 1);
      const int y0 = std::clamp(static_cast<int>(std::floor(c.roi.y * sy)), 0, rgb.rows - 1);
      const int x1 = std::clamp(static_cast<int>(std::ceil(c.roi.br().x * sx)), x0 + 1, rgb.cols);
      const int y1 = std::clamp(static_cast<int>(std::ceil(c.roi.br().y * sy)), y0 + 1, rgb.rows);
      d.mask_roi = cv::Rect(x0, y0, x1 - x0, y1 - y0);
      cv::resize(c.mask, d.mask, d.mask_roi.size(), 0, 0, cv::INTER_NEAREST);
    }
    d.box = PixelBox::from_rect(d.mask_roi);
    out.push_back(std::move(d));
  }
  return out;
}

}  // namespace vantage::perception
