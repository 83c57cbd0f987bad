#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/segmentation.hpp>

#include <vantage/base/options.hpp>
#include <vantage/perception/saliency.hpp>

namespace vantage::perception {

const options::Schema<SaliencyOptions>& SaliencyOptions::schema() {
  using O = SaliencyOptions;
  static const options::Schema<O> s = [] {
    options::Schema<O> o;
    o.add("center_sigma", &O::center_sigma, {0.1, 100.0}, "px",
          "VOCUS2 centre smoothing, pixels of the pyramid layer")
        .add("surround_sigma", &O::surround_sigma, {0.1, 200.0}, "px",
             "VOCUS2 surround smoothing, pixels (> center_sigma)")
        .add("start_layer", &O::start_layer, {0, 10}, "",
             "First pyramid layer used (0 = input resolution)")
        .add("stop_layer", &O::stop_layer, {0, 10}, "", "Last pyramid layer used")
        .add("scales_per_layer", &O::scales_per_layer, {1, 8}, "", "Scales per octave")
        .add("fusion", &O::fusion,
             {{"mean", SaliencyFusion::kArithmeticMean}, {"max", SaliencyFusion::kMax}},
             "Fusion of maps across scales and channels: mean | max")
        .add("min_contrast", &O::min_contrast, {0.0, 1.0}, "",
             "Raw saliency range below which the image has no salient region")
        .add("image_scale", &O::image_scale, {0.05, 1.0}, "",
             "The image is processed resized by this factor")
        .add("growth_thresholds", &O::growth_thresholds, "",
             "Region growing thresholds, fractions of the seed's saliency (seed: 0.6 and 0.7)")
        .add("min_mean_saliency", &O::min_mean_saliency, {0.0, 255.0}, "",
             "Blobs of lower mean saliency (0..255) are dropped")
        .add("max_blob_overlap", &O::max_blob_overlap, {0.0, 1.0}, "",
             "Pixel IoU above which the lower-scored blob is dropped")
        .add("max_blobs_per_threshold", &O::max_blobs_per_threshold, {1, 1000}, "",
             "Seeds tried per growth threshold")
        .add("min_blob_area", &O::min_blob_area, {1, 100000000}, "px", "Pixels of a blob")
        .add("segmentation_sigma", &O::segmentation_sigma, {0.0, 10.0}, "",
             "Felzenszwalb-Huttenlocher smoothing")
        .add("segmentation_k", &O::segmentation_k, {0.0, 1e6, true}, "",
             "Felzenszwalb-Huttenlocher scale k")
        .add("segmentation_min_size", &O::segmentation_min_size, {1, 100000000}, "px",
             "Pixels of the smallest segment")
        .add("segment_min_overlap", &O::segment_min_overlap, {0.0, 1.0, true}, "",
             "Fraction of a segment inside a blob to join it")
        .add("segment_fallback_overlap", &O::segment_fallback_overlap, {0.0, 1.0, true}, "",
             "Lowest segment overlap tried when none reaches segment_min_overlap")
        .add("segment_overlap_step", &O::segment_overlap_step, {0.001, 1.0}, "",
             "Step of that fallback")
        .add("max_candidate_iou", &O::max_candidate_iou, {0.0, 1.0}, "",
             "Mask IoU above which a lower-ranked candidate is dropped")
        .add("class_name", &O::class_name, "Class name of every saliency detection");
    return o;
  }();
  return s;
}

DetectorResult<void> SaliencyOptions::validate() const {
  if (auto e = schema().check_fields(*this)) {
    return fail(DetectorError::kInvalidOptions, "saliency.{}", *e);
  }
  if (!(surround_sigma > center_sigma)) {
    return fail(DetectorError::kInvalidOptions,
                "saliency: need 0 < center_sigma ({}) < surround_sigma ({})", center_sigma,
                surround_sigma);
  }
  if (!(stop_layer >= start_layer)) {
    return fail(DetectorError::kInvalidOptions,
                "saliency: need start_layer ({}) <= stop_layer ({})", start_layer, stop_layer);
  }
  if (growth_thresholds.empty())
    return fail(DetectorError::kInvalidOptions, "saliency: growth_thresholds is empty");
  for (const double t : growth_thresholds) {
    if (!(t > 0.0 && t <= 1.0))
      return fail(DetectorError::kInvalidOptions, "saliency: growth threshold {} not in (0, 1]", t);
  }
  if (!(segment_fallback_overlap <= segment_min_overlap)) {
    return fail(DetectorError::kInvalidOptions,
                "saliency: need 0 < segment_fallback_overlap ({}) <= segment_min_overlap ({})",
                segment_fallback_overlap, segment_min_overlap);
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
