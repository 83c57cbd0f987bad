#include <algorithm>
#include <fstream>
#include <map>
#include <system_error>

#include <opencv2/dnn.hpp>

#include <vantage/perception/dnn_detector.hpp>

namespace vantage::perception {
namespace {

// A float blob viewed as rows of its last dimension.
struct Rows {
  const float* data = nullptr;
  std::size_t count = 0;
  std::size_t width = 0;
};

Rows rows_of(const cv::Mat& blob) {
  const int last = blob.dims >= 2 ? blob.size[blob.dims - 1] : blob.cols;
  if (last <= 0 || blob.empty()) return {};
  return {blob.ptr<float>(), blob.total() / static_cast<std::size_t>(last),
          static_cast<std::size_t>(last)};
}

PixelBox centre_box(double cx, double cy, double w, double h, double sx, double sy) {
  return {(cx - 0.5 * w) * sx, (cy - 0.5 * h) * sy, w * sx, h * sy};
}

std::pair<int, double> best_class(const float* scores, std::size_t n) {
  const float* best = std::max_element(scores, scores + n);
  return {static_cast<int>(best - scores), static_cast<double>(*best)};
}

}  // namespace

DetectorResult<std::vector<std::string>> load_class_names(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return fail(DetectorError::kClassNamesNotFound, "{}: class names file not found",
                path.string());
  }
  std::ifstream in(path);
  if (!in) {
    return fail(DetectorError::kClassNamesInvalid, "{}: cannot read the class names file",
                path.string());
  }
  std::vector<std::string> names;
  bool any = false;
  for (std::string line; std::getline(in, line);) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) {
      line.pop_back();
    }
    any = any || !line.empty();
    names.push_back(line);
  }
  if (!any) {
    return fail(DetectorError::kClassNamesInvalid, "{}: the class names file has no name",
                path.string());
  }
  return names;
}

DetectorResult<std::vector<RawDetection>> decode_outputs(const std::vector<cv::Mat>& outputs,
                                                         DnnOutputFormat format, cv::Size input,
                                                         cv::Size frame, double min_score) {
  std::vector<RawDetection> out;
  const double fw = frame.width;
  const double fh = frame.height;
  for (const cv::Mat& blob : outputs) {
    if (blob.depth() != CV_32F) {
      return fail(DetectorError::kModelInvalid, "dnn: output of depth {} is not float",
                  blob.depth());
    }
    if (format == DnnOutputFormat::kYoloV8) {
      // [1, 4 + C, N] (or [4 + C, N]): one column per candidate.
      if (blob.dims < 2 || blob.size[blob.dims - 2] < 5) {
        return fail(DetectorError::kModelInvalid,
                    "dnn: YOLOv8 output needs shape [4 + classes, N], got {} dims", blob.dims);
      }
      const auto attrs = static_cast<std::size_t>(blob.size[blob.dims - 2]);
      const auto n = static_cast<std::size_t>(blob.size[blob.dims - 1]);
      const float* d = blob.ptr<float>();
      std::vector<float> scores(attrs - 4);
      for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t c = 0; c + 4 < attrs; ++c) scores[c] = d[(c + 4) * n + i];
        const auto [cls, score] = best_class(scores.data(), scores.size());
        if (score < min_score) continue;
        out.push_back({centre_box(d[i], d[n + i], d[2 * n + i], d[3 * n + i], fw / input.width,
                                  fh / input.height),
                       cls, score});
      }
      continue;
    }
    const Rows rows = rows_of(blob);
    if (format == DnnOutputFormat::kDetectionOutput) {
      if (rows.width != 7) {
        return fail(DetectorError::kModelInvalid,
                    "dnn: detection-output rows must have 7 values, got {}", rows.width);
      }
      for (std::size_t i = 0; i < rows.count; ++i) {
        const float* r = rows.data + i * 7;
        const double score = r[2];
        if (score < min_score) continue;
        const double x1 = std::clamp(static_cast<double>(r[3]), 0.0, 1.0) * fw;
        const double y1 = std::clamp(static_cast<double>(r[4]), 0.0, 1.0) * fh;
        const double x2 = std::clamp(static_cast<double>(r[5]), 0.0, 1.0) * fw;
        const double y2 = std::clamp(static_cast<double>(r[6]), 0.0, 1.0) * fh;
        if (x2 <= x1 || y2 <= y1) continue;
        out.push_back({{x1, y1, x2 - x1, y2 - y1}, static_cast<int>(r[1]), score});
      }
      continue;
    }
    // kYolo / kYoloNormalized: [cx, cy, w, h, objectness, classes...].
    if (rows.width < 6) {
      return fail(DetectorError::kModelInvalid,
                  "dnn: YOLO rows need at least 6 values (box, objectness, a class), got {}",
                  rows.width);
    }
    const bool normalized = format == DnnOutputFormat::kYoloNormalized;
    const double sx = normalized ? fw : fw / input.width;
    const double sy = normalized ? fh : fh / input.height;
    for (std::size_t i = 0; i < rows.count; ++i) {
      const float* r = rows.data + i * rows.width;
      const auto [cls, class_score] = best_class(r + 5, rows.width - 5);
      // Darknet's region layer (as OpenCV runs it) already multiplies the class scores by the
      // objectness; a YOLOv5 export does not.
      const double score = normalized ? class_score : class_score * r[4];
      if (score < min_score) continue;
      out.push_back({centre_box(r[0], r[1], r[2], r[3], sx, sy), cls, score});
    }
  }
  return out;
}

std::vector<Detection> finish_detections(const std::vector<RawDetection>& raw,
                                         const std::vector<std::string>& class_names,
                                         const DnnOptions& options) {
  std::map<int, std::vector<std::size_t>> by_class;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    if (raw[i].score >= options.confidence_threshold) by_class[raw[i].class_id].push_back(i);
  }
  std::vector<Detection> out;
  for (const auto& [cls, indices] : by_class) {
    std::vector<cv::Rect2d> boxes;
    std::vector<float> scores;
    for (const std::size_t i : indices) {
      const PixelBox& b = raw[i].box;
      boxes.emplace_back(b.x_min, b.y_min, b.width, b.height);
      scores.push_back(static_cast<float>(raw[i].score));
    }
    std::vector<int> keep;
    cv::dnn::NMSBoxes(boxes, scores, static_cast<float>(options.confidence_threshold),
                      static_cast<float>(options.nms_threshold), keep);
    for (const int k : keep) {
      const RawDetection& r = raw[indices[static_cast<std::size_t>(k)]];
      Detection d;
      d.box = r.box;
      d.class_id = r.class_id - options.class_id_offset;
      d.score = r.score;
      const bool named = d.class_id >= 0 &&
                         static_cast<std::size_t>(d.class_id) < class_names.size() &&
                         !class_names[static_cast<std::size_t>(d.class_id)].empty();
      d.class_name = named ? class_names[static_cast<std::size_t>(d.class_id)]
                           : fmt::format("class_{}", r.class_id);
      out.push_back(std::move(d));
    }
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Detection& a, const Detection& b) { return a.score > b.score; });
  return out;
}

}  // namespace vantage::perception
