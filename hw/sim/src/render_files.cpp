#include <cmath>
#include <fstream>
#include <numbers>
#include <system_error>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <vantage/sim/render_files.hpp>

namespace vantage::sim {

cv::Mat colourise_depth(const cv::Mat& depth, int min_mm, int max_mm) {
  cv::Mat scaled(depth.size(), CV_8UC1);
  const double span = std::max(1, max_mm - min_mm);
  for (int v = 0; v < depth.rows; ++v) {
    const auto* d = depth.ptr<std::uint16_t>(v);
    auto* s = scaled.ptr<std::uint8_t>(v);
    for (int u = 0; u < depth.cols; ++u) {
      s[u] = static_cast<std::uint8_t>(std::clamp((d[u] - min_mm) / span * 255.0, 0.0, 255.0));
    }
  }
  cv::bitwise_not(scaled, scaled);  // TURBO runs blue to red: near red, far blue
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  for (int v = 0; v < depth.rows; ++v) {
    const auto* d = depth.ptr<std::uint16_t>(v);
    auto* c = colour.ptr<cv::Vec3b>(v);
    for (int u = 0; u < depth.cols; ++u) {
      if (d[u] == 0) c[u] = cv::Vec3b(0, 0, 0);
    }
  }
  return colour;
}

SimResult<RenderedFiles> render_to_folder(const World& world, const Pose2& base_pose,
                                          const CameraOptions& options,
                                          const std::filesystem::path& folder, std::uint64_t seed) {
  auto camera = Camera::create(options);
  if (!camera) return std::unexpected(camera.error());
  if (options.mount.z >= world.wall_height()) {
    return fail(SimError::kOption, "camera.mount.z ({} m) must be below the wall height ({} m)",
                options.mount.z, world.wall_height());
  }
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec)
    return fail(SimError::kWrite, "{}: cannot create folder: {}", folder.string(), ec.message());

  RenderedFiles files;
  camera->render(world, base_pose, seed, files.image);
  files.rgb = folder / "rgb.png";
  files.depth = folder / "depth.png";
  files.depth_colour = folder / "depth_colour.png";
  files.ground_truth = folder / "ground_truth.yaml";

  cv::Mat bgr;
  cv::cvtColor(files.image.rgb, bgr, cv::COLOR_RGB2BGR);
  if (!cv::imwrite(files.rgb.string(), bgr)) {
    return fail(SimError::kWrite, "{}: cannot write image", files.rgb.string());
  }
  if (!cv::imwrite(files.depth.string(), files.image.depth)) {
    return fail(SimError::kWrite, "{}: cannot write image", files.depth.string());
  }
  const cv::Mat colour =
      colourise_depth(files.image.depth, static_cast<int>(std::lround(options.depth_min * 1000)),
                      static_cast<int>(std::lround(options.depth_max * 1000)));
  if (!cv::imwrite(files.depth_colour.string(), colour)) {
    return fail(SimError::kWrite, "{}: cannot write image", files.depth_colour.string());
  }

  std::ofstream gt(files.ground_truth);
  gt << fmt::format("# Ground truth of {}/rgb.png: world '{}', placement {}\n", folder.string(),
                    world.properties().name, world.placement());
  gt << fmt::format("base_pose: [{:.3f}, {:.3f}, {:.4f}]  # world <- base_link, metres, radians\n",
                    base_pose.x, base_pose.y, base_pose.yaw);
  gt << "objects:";
  if (files.image.objects.empty()) gt << " []";
  gt << "\n";
  for (const ObjectView& v : files.image.objects) {
    gt << fmt::format(
        "  - {{name: {}, class: \"{}\", bbox: [{}, {}, {}, {}], pixel_area: {}, "
        "visible_fraction: {:.3f}, distance: {:.3f}",
        v.name, v.object_class, v.bbox.x, v.bbox.y, v.bbox.width, v.bbox.height, v.pixel_area,
        v.visible_fraction, v.distance);
    if (v.viewing_angle) {
      gt << fmt::format(", viewing_angle_deg: {:.1f}", *v.viewing_angle * 180.0 / std::numbers::pi);
    }
    gt << "}\n";
  }
  if (!gt) return fail(SimError::kWrite, "{}: cannot write", files.ground_truth.string());
  return files;
}

}  // namespace vantage::sim
