// Stitching one 360 degree panorama from 640x480 RGB-D frames of a box room (rendered
// analytically once, outside the timed loop), at the seed's 5 deg spacing (72 frames) and at
// 30 deg (12 frames, about 50 % overlap for a 58 deg camera).
#include <numbers>
#include <vector>

#include <benchmark/benchmark.h>

#include <vantage/mapping/panorama.hpp>

#include "synthetic_room.hpp"

namespace {

using namespace vantage;
using namespace vantage::mapping;

constexpr double kDeg = std::numbers::pi / 180.0;

PinholeCamera xtion() {
  return PinholeCamera::from_fov(640, 480, 58 * kDeg, 45 * kDeg);
}

const std::vector<RgbdFrame>& frames(int count) {
  static std::vector<std::vector<RgbdFrame>> cache(73);
  auto& f = cache[static_cast<std::size_t>(count)];
  if (f.empty()) f = testing::spin(testing::BoxRoom{}, xtion(), {0.2, 0.1}, 0.1, 1.0, count);
  return f;
}

void BM_PanoramaStitch640x480(benchmark::State& state) {
  const int count = static_cast<int>(state.range(0));
  const std::vector<RgbdFrame>& input = frames(count);
  PanoramaOptions options;
  options.columns = static_cast<int>(state.range(1));
  options.min_frame_spacing = 0.0;
  Eigen::Isometry3d centre = Eigen::Isometry3d::Identity();
  centre.translation() = Eigen::Vector3d(0.2, 0.1, 1.0);
  std::size_t pixels = 0;
  for (auto _ : state) {
    auto builder = PanoramaBuilder::create(xtion(), centre, options);
    if (!builder) {
      state.SkipWithError(builder.error().message.c_str());
      return;
    }
    for (const RgbdFrame& f : input) benchmark::DoNotOptimize(builder->add_frame(f));
    auto pano = builder->finish();
    benchmark::DoNotOptimize(pano);
    pixels += input.size() * 640u * 480u;
  }
  state.counters["frames"] = count;
  state.counters["input_pixels_per_s"] =
      benchmark::Counter(static_cast<double>(pixels), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PanoramaStitch640x480)
    ->ArgNames({"frames", "columns"})
    ->Args({72, 2880})
    ->Args({12, 2880})
    ->Args({72, 3600})
    ->Unit(benchmark::kMillisecond);

}  // namespace
