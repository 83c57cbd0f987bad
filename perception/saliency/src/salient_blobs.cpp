#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

#include <vantage/perception/saliency.hpp>

namespace vantage::perception {
namespace {

constexpr int kDx[8] = {-1, 0, 1, -1, 1, -1, 0, 1};
constexpr int kDy[8] = {-1, -1, -1, 0, 0, 1, 1, 1};

// Pixels already reached by the current search carry its stamp: no clearing between searches.
struct Visits {
  cv::Mat stamp;  // CV_32SC1
  int current = 0;
  bool seen(cv::Point p) const { return stamp.at<int>(p) == current; }
  void mark(cv::Point p) { stamp.at<int>(p) = current; }
};

// Pixels 8-connected to the seed whose saliency is >= threshold (the seed included).
std::vector<cv::Point> grow_region(const cv::Mat& sal, cv::Point seed, double threshold,
                                   Visits& visits) {
  ++visits.current;
  std::vector<cv::Point> region{seed};
  visits.mark(seed);
  for (std::size_t i = 0; i < region.size(); ++i) {
    const cv::Point p = region[i];
    for (int k = 0; k < 8; ++k) {
      const cv::Point q(p.x + kDx[k], p.y + kDy[k]);
      if (q.x < 0 || q.y < 0 || q.x >= sal.cols || q.y >= sal.rows || visits.seen(q)) continue;
      if (sal.at<std::uint8_t>(q) >= threshold) {
        visits.mark(q);
        region.push_back(q);
      }
    }
  }
  return region;
}

// Inhibition of return: clears the region and every pixel reachable from it without climbing.
// A pixel cleared by an earlier search had everything downhill of it cleared too, so the search
// does not enter cleared pixels: all searches together visit each pixel about once.
void suppress(const cv::Mat& sal, const std::vector<cv::Point>& region, cv::Mat& ior,
              Visits& visits) {
  ++visits.current;
  std::vector<cv::Point> queue = region;
  for (const cv::Point& p : region) visits.mark(p);
  for (std::size_t i = 0; i < queue.size(); ++i) {
    const cv::Point p = queue[i];
    ior.at<std::uint8_t>(p) = 0;
    const std::uint8_t here = sal.at<std::uint8_t>(p);
    for (int k = 0; k < 8; ++k) {
      const cv::Point q(p.x + kDx[k], p.y + kDy[k]);
      if (q.x < 0 || q.y < 0 || q.x >= sal.cols || q.y >= sal.rows || visits.seen(q)) continue;
      if (ior.at<std::uint8_t>(q) == 0 || sal.at<std::uint8_t>(q) > here) continue;
      visits.mark(q);
      queue.push_back(q);
    }
  }
}

SalientBlob make_blob(const cv::Mat& sal, const std::vector<cv::Point>& region, cv::Point seed,
                      double threshold) {
  SalientBlob blob;
  blob.roi = cv::boundingRect(region);
  blob.mask = cv::Mat::zeros(blob.roi.size(), CV_8UC1);
  double sum = 0.0;
  for (const cv::Point& p : region) {
    sum += sal.at<std::uint8_t>(p);
    blob.mask.at<std::uint8_t>(p - blob.roi.tl()) = 255;
  }
  blob.seed = seed;
  blob.growth_threshold = threshold;
  blob.area = static_cast<int>(region.size());
  blob.mean_saliency = sum / static_cast<double>(region.size());
  blob.score = blob.mean_saliency * std::sqrt(static_cast<double>(blob.area));
  return blob;
}

}  // namespace

double mask_iou(const cv::Rect& roi_a, const cv::Mat& mask_a, const cv::Rect& roi_b,
                const cv::Mat& mask_b) {
  const int area_a = cv::countNonZero(mask_a);
  const int area_b = cv::countNonZero(mask_b);
  const cv::Rect inter_rect = roi_a & roi_b;
  int inter = 0;
  if (inter_rect.area() > 0) {
    cv::Mat both;
    cv::bitwise_and(mask_a(inter_rect - roi_a.tl()), mask_b(inter_rect - roi_b.tl()), both);
    inter = cv::countNonZero(both);
  }
  const int uni = area_a + area_b - inter;
  return uni > 0 ? static_cast<double>(inter) / uni : 0.0;
}

std::vector<SalientBlob> find_salient_blobs(const cv::Mat& sal, const SaliencyOptions& o) {
  CV_Assert(sal.type() == CV_8UC1);
  std::vector<SalientBlob> blobs;
  if (sal.empty()) return blobs;
  Visits visits{cv::Mat(sal.size(), CV_32SC1, cv::Scalar(0)), 0};
  for (const double fraction : o.growth_thresholds) {
    cv::Mat ior = sal.clone();
    for (int k = 0; k < o.max_blobs_per_threshold; ++k) {
      double peak = 0.0;
      cv::Point seed;
      cv::minMaxLoc(ior, nullptr, &peak, nullptr, &seed);
      // A seed below the required mean can only reach it by taking in higher pixels, which
      // belong to blobs already grown.
      if (peak <= 0.0 || peak < o.min_mean_saliency) break;
      const std::vector<cv::Point> region = grow_region(sal, seed, fraction * peak, visits);
      suppress(sal, region, ior, visits);
      SalientBlob blob = make_blob(sal, region, seed, fraction);
      if (blob.mean_saliency >= o.min_mean_saliency && blob.area >= o.min_blob_area) {
        blobs.push_back(std::move(blob));
      }
    }
  }
  std::stable_sort(blobs.begin(), blobs.end(),
                   [](const SalientBlob& a, const SalientBlob& b) { return a.score > b.score; });
  std::vector<SalientBlob> kept;
  for (SalientBlob& blob : blobs) {
    const bool duplicate = std::any_of(kept.begin(), kept.end(), [&](const SalientBlob& k) {
      return mask_iou(k.roi, k.mask, blob.roi, blob.mask) > o.max_blob_overlap;
    });
    if (!duplicate) kept.push_back(std::move(blob));
  }
  return kept;
}

std::vector<ObjectCandidate> object_candidates(const std::vector<SalientBlob>& blobs,
                                               const cv::Mat& segments, const SaliencyOptions& o) {
  CV_Assert(segments.type() == CV_32SC1);
  std::vector<ObjectCandidate> out;
  if (blobs.empty() || segments.empty()) return out;
  double max_label = 0.0;
  cv::minMaxLoc(segments, nullptr, &max_label);
  const std::size_t n = static_cast<std::size_t>(max_label) + 1;

  // Size and bounds of every segment.
  std::vector<int> size(n, 0);
  std::vector<cv::Rect> bounds(n, cv::Rect());
  std::vector<int> x0(n, segments.cols), y0(n, segments.rows), x1(n, -1), y1(n, -1);
  for (int y = 0; y < segments.rows; ++y) {
    const int* row = segments.ptr<int>(y);
    for (int x = 0; x < segments.cols; ++x) {
      const auto s = static_cast<std::size_t>(row[x]);
      ++size[s];
      x0[s] = std::min(x0[s], x);
      x1[s] = std::max(x1[s], x);
      y0[s] = std::min(y0[s], y);
      y1[s] = std::max(y1[s], y);
    }
  }
  for (std::size_t s = 0; s < n; ++s) {
    if (size[s] > 0) bounds[s] = cv::Rect(x0[s], y0[s], x1[s] - x0[s] + 1, y1[s] - y0[s] + 1);
  }

  std::vector<int> inside(n, 0);
  std::vector<std::uint8_t> chosen(n, 0);
  std::vector<std::size_t> touched;
  for (std::size_t b = 0; b < blobs.size(); ++b) {
    const SalientBlob& blob = blobs[b];
    touched.clear();
    for (int y = 0; y < blob.roi.height; ++y) {
      const std::uint8_t* m = blob.mask.ptr<std::uint8_t>(y);
      const int* row = segments.ptr<int>(blob.roi.y + y) + blob.roi.x;
      for (int x = 0; x < blob.roi.width; ++x) {
        if (m[x] == 0) continue;
        const auto s = static_cast<std::size_t>(row[x]);
        if (inside[s]++ == 0) touched.push_back(s);
      }
    }
    std::sort(touched.begin(), touched.end());

    ObjectCandidate candidate;
    candidate.blob = b;
    const bool fallback = o.segment_fallback_overlap < o.segment_min_overlap;
    for (int step = 0;; ++step) {
      const double threshold = o.segment_min_overlap - step * o.segment_overlap_step;
      if (step > 0 && (!fallback || threshold < o.segment_fallback_overlap - 1e-9)) break;
      for (const std::size_t s : touched) {
        if (static_cast<double>(inside[s]) >= threshold * size[s]) {
          candidate.segments.push_back(static_cast<int>(s));
        }
      }
      if (!candidate.segments.empty()) {
        candidate.overlap_threshold = threshold;
        break;
      }
    }
    for (const std::size_t s : touched) inside[s] = 0;
    if (candidate.segments.empty()) continue;

    cv::Rect roi = bounds[static_cast<std::size_t>(candidate.segments.front())];
    for (const int s : candidate.segments) {
      roi |= bounds[static_cast<std::size_t>(s)];
      chosen[static_cast<std::size_t>(s)] = 1;
    }
    candidate.roi = roi;
    candidate.mask = cv::Mat::zeros(roi.size(), CV_8UC1);
    for (int y = 0; y < roi.height; ++y) {
      const int* row = segments.ptr<int>(roi.y + y) + roi.x;
      std::uint8_t* m = candidate.mask.ptr<std::uint8_t>(y);
      for (int x = 0; x < roi.width; ++x) {
        if (chosen[static_cast<std::size_t>(row[x])] != 0) m[x] = 255;
      }
    }
    for (const int s : candidate.segments) chosen[static_cast<std::size_t>(s)] = 0;

    const bool duplicate = std::any_of(out.begin(), out.end(), [&](const ObjectCandidate& c) {
      return mask_iou(c.roi, c.mask, candidate.roi, candidate.mask) > o.max_candidate_iou;
    });
    if (!duplicate) out.push_back(std::move(candidate));
  }
  return out;
}

}  // namespace vantage::perception
