// Saliency pipeline time per 640x480 frame and per 360-degree panorama; fusion time per
// detection (projection + voxel label update) into a map that already holds earlier views.

#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include <vantage/perception/label_uncertainty.hpp>
#include <vantage/perception/objects.hpp>
#include <vantage/perception/projection.hpp>
#include <vantage/perception/saliency.hpp>

namespace {

using namespace vantage;
using namespace vantage::perception;

// An indoor-like rgb8 image: a shaded, noisy wall, a darker floor and coloured boxes.
cv::Mat indoor_image(cv::Size size, int objects, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 4.0);
  cv::Mat img(size, CV_8UC3);
  const int horizon = size.height * 3 / 5;
  for (int y = 0; y < size.height; ++y) {
    for (int x = 0; x < size.width; ++x) {
      const double shade = 20.0 * std::sin(x * 0.01) + (y < horizon ? 170.0 : 110.0);
      const double n = noise(rng);
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<std::uint8_t>(shade + n),
                                          cv::saturate_cast<std::uint8_t>(shade - 5 + n),
                                          cv::saturate_cast<std::uint8_t>(shade - 15 + n));
    }
  }
  std::uniform_int_distribution<int> px(0, size.width - 80);
  std::uniform_int_distribution<int> py(horizon - 60, size.height - 80);
  std::uniform_int_distribution<int> side(30, 80);
  std::uniform_int_distribution<int> colour(0, 255);
  for (int i = 0; i < objects; ++i) {
    cv::rectangle(img, cv::Rect(px(rng), py(rng), side(rng), side(rng)),
                  cv::Scalar(colour(rng), colour(rng), colour(rng)), cv::FILLED);
  }
  return img;
}

void BM_SaliencyFrame640x480(benchmark::State& state) {
  const cv::Mat img = indoor_image({640, 480}, 4, 1);
  auto detector = SaliencyDetector::create(SaliencyOptions());
  DetectorFrame frame;
  frame.rgb = img;
  std::size_t detections = 0;
  for (auto _ : state) {
    auto dets = detector->detect(frame);
    detections = dets->size();
    benchmark::DoNotOptimize(dets);
  }
  state.counters["detections"] = static_cast<double>(detections);
}
BENCHMARK(BM_SaliencyFrame640x480)->Unit(benchmark::kMillisecond);

// The stages of the frame pipeline on their own.
void BM_SaliencyMap640x480(benchmark::State& state) {
  const cv::Mat img = indoor_image({640, 480}, 4, 1);
  for (auto _ : state) benchmark::DoNotOptimize(compute_saliency_map(img, SaliencyOptions()));
}
BENCHMARK(BM_SaliencyMap640x480)->Unit(benchmark::kMillisecond);

void BM_Segmentation640x480(benchmark::State& state) {
  const cv::Mat img = indoor_image({640, 480}, 4, 1);
  for (auto _ : state) benchmark::DoNotOptimize(segment_image(img, SaliencyOptions()));
}
BENCHMARK(BM_Segmentation640x480)->Unit(benchmark::kMillisecond);

// A 360-degree panorama of 640x480 frames with a 58-degree field of view: 3972 x 480 pixels.
// Argument: image_scale in percent.
void BM_SaliencyPanorama3972x480(benchmark::State& state) {
  const cv::Mat img = indoor_image({3972, 480}, 20, 2);
  SaliencyOptions options;
  options.image_scale = static_cast<double>(state.range(0)) / 100.0;
  auto detector = SaliencyDetector::create(options);
  DetectorFrame frame;
  frame.rgb = img;
  std::size_t detections = 0;
  for (auto _ : state) {
    auto dets = detector->detect(frame);
    detections = dets->size();
    benchmark::DoNotOptimize(dets);
  }
  state.counters["detections"] = static_cast<double>(detections);
}
BENCHMARK(BM_SaliencyPanorama3972x480)->Arg(100)->Arg(50)->Unit(benchmark::kMillisecond);

// Depth of a wall at 3 m with box objects at 1.5..2.5 m, CV_16UC1 mm.
cv::Mat box_depth(const std::vector<cv::Rect>& boxes) {
  cv::Mat depth(480, 640, CV_16UC1, cv::Scalar(3000));
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    depth(boxes[i]).setTo(static_cast<int>(1500 + 250 * (i % 5)));
  }
  return depth;
}

// Fusion of one 640x480 view's detections (projection + label update); the map already holds
// `range(0)` earlier views of the same objects from slightly different poses. Argument 1 selects
// box-only (0) or mask (1) detections. Time per detection.
void BM_FusionPerDetection(benchmark::State& state) {
  const PinholeCamera camera = PinholeCamera::from_fov(640, 480, 1.0123, 0.7854);
  std::vector<cv::Rect> rects;
  for (int i = 0; i < 8; ++i) rects.emplace_back(40 + 70 * i, 150 + 20 * (i % 3), 60, 120);
  const cv::Mat depth = box_depth(rects);
  std::vector<Detection> dets;
  for (const cv::Rect& r : rects) {
    Detection d;
    d.box = PixelBox::from_rect(r);
    d.class_name = "chair";
    d.score = 0.8;
    if (state.range(1) == 1) {
      d.mask_roi = r;
      d.mask = cv::Mat(r.size(), CV_8UC1, cv::Scalar(255));
    }
    dets.push_back(d);
  }
  auto pose_of = [](int view) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translate(Eigen::Vector3d(0.02 * view, 0.01 * view, 1.0));
    pose.rotate(Eigen::AngleAxisd(0.01 * view, Eigen::Vector3d::UnitY()));
    return pose;
  };
  auto prepared = LabelMap::create(FusionOptions());
  for (int v = 0; v < state.range(0); ++v) {
    (void)integrate_view(*prepared, v, dets, depth, camera, pose_of(v), ProjectionOptions());
  }
  const Eigen::Isometry3d pose = pose_of(static_cast<int>(state.range(0)));
  ProjectionOptions options;
  for (auto _ : state) {
    state.PauseTiming();
    LabelMap map = *prepared;
    state.ResumeTiming();
    for (const Detection& d : dets) {
      auto points = detection_points(d, depth, camera, pose, options);
      benchmark::DoNotOptimize(map.integrate({99, d.class_name, d.score, std::move(*points)}));
    }
  }
  state.counters["per_detection"] = benchmark::Counter(
      static_cast<double>(dets.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_FusionPerDetection)
    ->Args({0, 0})
    ->Args({10, 0})
    ->Args({10, 1})
    ->Unit(benchmark::kMicrosecond);

// Object extraction and the label gain of one 360-degree candidate.
void BM_ExtractObjectsAndGain(benchmark::State& state) {
  const PinholeCamera camera = PinholeCamera::from_fov(640, 480, 1.0123, 0.7854);
  std::vector<cv::Rect> rects;
  for (int i = 0; i < 8; ++i) rects.emplace_back(40 + 70 * i, 150, 60, 120);
  const cv::Mat depth = box_depth(rects);
  std::vector<Detection> dets;
  for (const cv::Rect& r : rects) {
    Detection d;
    d.box = PixelBox::from_rect(r);
    d.class_name = "chair";
    dets.push_back(d);
  }
  auto map = LabelMap::create(FusionOptions());
  for (int v = 0; v < 10; ++v) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translate(Eigen::Vector3d(0.02 * v, 0.0, 1.0));
    (void)integrate_view(*map, v, dets, depth, camera, pose, ProjectionOptions());
  }
  grid::GridGeometry g;
  g.origin = {-10.0, -10.0};
  g.resolution = 0.05;
  g.width = 400;
  g.height = 400;
  const grid::OccupancyGrid occupancy(g, grid::kFree);
  const bool gain = state.range(0) == 1;
  const auto uncertainty = label_uncertainty_map(*map, g);
  for (auto _ : state) {
    if (gain) {
      benchmark::DoNotOptimize(
          label_information_gain({0.5, 0.5, 0.0}, uncertainty, occupancy, ViewGainOptions()));
    } else {
      benchmark::DoNotOptimize(extract_objects(*map, ObjectOptions()));
    }
  }
}
BENCHMARK(BM_ExtractObjectsAndGain)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
