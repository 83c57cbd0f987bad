#pragma once
// Saliency-based object discovery (object-discovery seed, Section 3.1, after Garcia et al.):
//
//  1. a VOCUS2 saliency map (Frintrop et al., CVPR 2015): opponent colour channels intensity,
//     red-green and blue-yellow; twin pyramids (a Lowe-style centre pyramid, the surround pyramid
//     derived from it by further smoothing); centre-surround contrast on-off and off-on per
//     channel, layer and scale; fused by arithmetic mean (or max) over scales, into conspicuity
//     maps and into the saliency map, normalised to [0, 1];
//  2. salient blobs: seeded region growing from the local maxima of the map (8-bit, 0..255),
//     once keeping neighbours with at least 60% and once 70% of the seed's saliency; a blob is
//     kept when its mean saliency is >= 120; of two blobs overlapping by more than 50% (pixel
//     IoU) the one with the higher score = mean saliency * sqrt(area) is kept;
//  3. Felzenszwalb-Huttenlocher graph segmentation of the colour image;
//  4. an object candidate per blob = the union of the segments of which at least 30% lies in
//     the blob (|segment & blob| / |segment|).
//
// Local maxima are visited as in inhibition of return: the next seed is the maximum of the map
// with the blobs already grown and the hills around their seeds (the pixels reachable from the
// seed without climbing) suppressed, so each seed is a different local maximum.

#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include <vantage/base/options_fwd.hpp>
#include <vantage/perception/detection.hpp>

namespace vantage::perception {

enum class SaliencyFusion {
  kArithmeticMean,  ///< VOCUS2 default
  kMax,
};

struct SaliencyOptions {
  // Saliency map (VOCUS2's default configuration).
  double center_sigma = 3.0;     ///< pixels of the layer, centre smoothing
  double surround_sigma = 13.0;  ///< pixels of the layer, surround smoothing (> center_sigma)
  int start_layer = 0;           ///< first pyramid layer used (0 = input resolution)
  int stop_layer = 4;            ///< last pyramid layer used
  int scales_per_layer = 2;      ///< scales per layer (octave)
  SaliencyFusion fusion = SaliencyFusion::kArithmeticMean;
  /// Range of the raw saliency (mean centre-surround contrast, channel units of [0, 1]) below
  /// which the map is all zero instead of being stretched to [0, 1]: a blank or merely noisy
  /// image has no salient region. For scale: sensor noise of 8 grey levels gives ~0.0017, a
  /// smooth full-width brightness ramp ~0.005, a 40-pixel grey square 22 levels off its
  /// background ~0.006, a saturated red one ~0.09.
  double min_contrast = 0.005;
  /// The detector processes the image resized by this factor (<= 1 speeds up panoramas);
  /// boxes and masks are returned at the input resolution.
  double image_scale = 1.0;

  // Salient blobs (seed: 60% and 70%, mean >= 120/255, overlap > 50% resolved by score).
  std::vector<double> growth_thresholds = {0.6, 0.7};
  double min_mean_saliency = 120.0;  ///< 0..255
  double max_blob_overlap = 0.5;     ///< pixel IoU above which the lower-scored blob is dropped
  int max_blobs_per_threshold = 20;  ///< seeds tried per growth threshold
  int min_blob_area = 1;             ///< pixels

  // Felzenszwalb-Huttenlocher segmentation (the values of the seed's implementation).
  double segmentation_sigma = 1.0;
  double segmentation_k = 200.0;
  int segmentation_min_size = 100;  ///< pixels

  // Candidates.
  double segment_min_overlap = 0.3;  ///< fraction of a segment inside the blob
  /// When no segment reaches segment_min_overlap, the threshold is lowered in steps of
  /// segment_overlap_step down to segment_fallback_overlap; below it the blob gives no candidate.
  double segment_fallback_overlap = 0.25;
  double segment_overlap_step = 0.025;
  /// A candidate whose mask has an IoU above this with a better-ranked candidate is dropped.
  double max_candidate_iou = 0.9;
  std::string class_name = "object";  ///< class of every saliency detection

  /// The ranges of the options (schema()), then 0 < center_sigma < surround_sigma,
  /// start_layer <= stop_layer, growth thresholds in (0, 1] (at least one) and
  /// segment_fallback_overlap <= segment_min_overlap.
  DetectorResult<void> validate() const;
  /// Names, ranges, units and descriptions of the options (parameters "saliency.*").
  static const options::Schema<SaliencyOptions>& schema();
};

/// The VOCUS2 saliency map of an rgb8 image (CV_8UC3, RGB order): CV_32F in [0, 1], same size.
cv::Mat compute_saliency_map(const cv::Mat& rgb, const SaliencyOptions& options);

/// A region of the 8-bit saliency map: `mask` (CV_8UC1, 255 = in the blob) covers `roi`.
struct SalientBlob {
  cv::Rect roi;
  cv::Mat mask;
  cv::Point seed;               ///< the local maximum it grew from
  double growth_threshold = 0;  ///< fraction of the seed's saliency a member must reach
  int area = 0;                 ///< pixels
  double mean_saliency = 0.0;   ///< 0..255
  double score = 0.0;           ///< mean_saliency * sqrt(area)
};

/// Pixel intersection over union of two masks given with their image rectangles.
double mask_iou(const cv::Rect& roi_a, const cv::Mat& mask_a, const cv::Rect& roi_b,
                const cv::Mat& mask_b);

/// Salient blobs of an 8-bit saliency map (CV_8UC1, 0..255), duplicates resolved, best score
/// first.
std::vector<SalientBlob> find_salient_blobs(const cv::Mat& saliency8,
                                            const SaliencyOptions& options);

/// Felzenszwalb-Huttenlocher segments of an rgb8 image: CV_32S labels 0..n-1.
cv::Mat segment_image(const cv::Mat& rgb, const SaliencyOptions& options);

struct ObjectCandidate {
  cv::Rect roi;
  cv::Mat mask;                    ///< CV_8UC1 over roi, 255 = in the candidate
  std::size_t blob = 0;            ///< index of its blob
  double overlap_threshold = 0.0;  ///< the segment overlap threshold that was used
  std::vector<int> segments;       ///< the segment labels it is made of
};

/// Candidates (one per blob at most, same order) from blobs and a segment label image.
std::vector<ObjectCandidate> object_candidates(const std::vector<SalientBlob>& blobs,
                                               const cv::Mat& segments,
                                               const SaliencyOptions& options);

/// The whole pipeline as a Detector. Detections come in the blobs' score order; a detection's
/// score is its blob's mean saliency / 255 (>= min_mean_saliency / 255), its box and mask are
/// those of the candidate, its class is options.class_name.
class SaliencyDetector final : public Detector {
 public:
  static DetectorResult<SaliencyDetector> create(const SaliencyOptions& options);

  /// Every stage of one run, at the processing resolution (input * image_scale).
  struct Stages {
    cv::Mat saliency;  ///< CV_32F [0, 1]
    std::vector<SalientBlob> blobs;
    cv::Mat segments;  ///< CV_32S
    std::vector<ObjectCandidate> candidates;
  };

  std::string_view backend() const override { return "saliency"; }
  DetectorResult<std::vector<Detection>> detect(const DetectorFrame& frame) override;
  /// The stages for an rgb8 image already at the processing resolution.
  Stages run(const cv::Mat& rgb) const;

  const SaliencyOptions& options() const { return options_; }

 private:
  explicit SaliencyDetector(SaliencyOptions options) : options_(std::move(options)) {}
  SaliencyOptions options_;
};

}  // namespace vantage::perception
