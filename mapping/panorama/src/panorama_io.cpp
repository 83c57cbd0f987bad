#include <cmath>
#include <fstream>
#include <string>
#include <type_traits>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <vantage/base/json.hpp>
#include <vantage/base/yaml_reader.hpp>
#include <vantage/mapping/panorama_io.hpp>

namespace vantage::mapping {

namespace {

using E = PanoramaError;

Result<void, PanoramaError> check_images(const Panorama& p) {
  const cv::Size size(p.projection.columns, p.projection.rows);
  if (p.rgb.type() != CV_8UC3 || p.rgb.size() != size || p.depth.type() != CV_16UC1 ||
      p.depth.size() != size) {
    return fail(E::kInvalidOptions,
                "panorama: images must be CV_8UC3 and CV_16UC1 of {}x{} (its projection)",
                size.width, size.height);
  }
  return {};
}

bool write_png(const std::filesystem::path& path, const cv::Mat& image) {
  try {
    return cv::imwrite(path.string(), image, {cv::IMWRITE_PNG_COMPRESSION, 3});
  } catch (const cv::Exception&) {
    return false;
  }
}

template <typename T>
Result<T, PanoramaError> meta(ConfigResult<T> r) {
  if (!r) return fail_from(E::kMetadata, r.error());
  if constexpr (std::is_void_v<T>) {
    return {};
  } else {
    return std::move(*r);
  }
}

}  // namespace

Result<PanoramaFiles, PanoramaError> save_panorama(const Panorama& panorama,
                                                   const std::filesystem::path& base) {
  if (auto ok = check_images(panorama); !ok) return std::unexpected(ok.error());
  if (!panorama.pose.matrix().allFinite() || !std::isfinite(panorama.projection.top)) {
    return fail(E::kInvalidOptions, "panorama: pose and projection must be finite");
  }
  PanoramaFiles files;
  files.metadata = base;
  files.metadata += ".json";
  files.rgb = base;
  files.rgb += "_rgb.png";
  files.depth = base;
  files.depth += "_depth.png";

  cv::Mat bgr;
  cv::cvtColor(panorama.rgb, bgr, cv::COLOR_RGB2BGR);
  if (!write_png(files.rgb, bgr)) {
    return fail(E::kWrite, "{}: cannot write the colour image", files.rgb.string());
  }
  if (!write_png(files.depth, panorama.depth)) {
    return fail(E::kWrite, "{}: cannot write the depth image", files.depth.string());
  }

  const Eigen::Vector3d t = panorama.pose.translation();
  const Eigen::Quaterniond q(panorama.pose.linear());
  std::ofstream out(files.metadata);
  out << fmt::format(
      "{{\n"
      "  \"format\": \"vantage_panorama\",\n"
      "  \"version\": 1,\n"
      "  \"stamp_ns\": {},\n"
      "  \"end_stamp_ns\": {},\n"
      "  \"frame_id\": {},\n"
      "  \"frame_count\": {},\n"
      "  \"pose\": {{\"translation\": [{}, {}, {}], \"rotation_xyzw\": [{}, {}, {}, {}]}},\n"
      "  \"projection\": {{\"model\": \"cylindrical\", \"columns\": {}, \"rows\": {}, "
      "\"top\": {}, \"depth\": \"cylinder_distance_mm\"}},\n"
      "  \"rgb\": {},\n"
      "  \"depth\": {}\n"
      "}}\n",
      panorama.stamp.nanoseconds(), panorama.end_stamp.nanoseconds(), json_quote(panorama.frame_id),
      panorama.frame_count, t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w(),
      panorama.projection.columns, panorama.projection.rows, panorama.projection.top,
      json_quote(files.rgb.filename().string()), json_quote(files.depth.filename().string()));
  out.close();
  if (!out) return fail(E::kWrite, "{}: cannot write the metadata", files.metadata.string());
  return files;
}

Result<Panorama, PanoramaError> load_panorama(const std::filesystem::path& metadata) {
  auto doc = load_yaml_file(metadata);
  if (!doc) return fail_from(E::kRead, doc.error());
  const std::string file = metadata.string();
  auto top_map = meta(YamlMap::from(*doc, file));
  if (!top_map) return std::unexpected(top_map.error());
  YamlMap& m = *top_map;

  auto format = meta(m.get<std::string>("format"));
  if (!format) return std::unexpected(format.error());
  if (*format != "vantage_panorama") {
    return fail(E::kMetadata, "{}: format must be 'vantage_panorama', got '{}'", m.where("format"),
                *format);
  }
  auto version = meta(m.get<int>("version"));
  if (!version) return std::unexpected(version.error());
  if (*version != 1) {
    return fail(E::kMetadata, "{}: unsupported version {}", m.where("version"), *version);
  }
  auto stamp = meta(m.get<std::int64_t>("stamp_ns"));
  if (!stamp) return std::unexpected(stamp.error());
  // Files written before end_stamp_ns existed end where they start.
  auto end_stamp = meta(m.get_or<std::int64_t>("end_stamp_ns", *stamp));
  if (!end_stamp) return std::unexpected(end_stamp.error());
  auto frame_id = meta(m.get<std::string>("frame_id"));
  auto frame_count = meta(m.get<int>("frame_count"));
  auto rgb_name = meta(m.get<std::string>("rgb"));
  auto depth_name = meta(m.get<std::string>("depth"));
  if (!frame_id) return std::unexpected(frame_id.error());
  if (!frame_count) return std::unexpected(frame_count.error());
  if (!rgb_name) return std::unexpected(rgb_name.error());
  if (!depth_name) return std::unexpected(depth_name.error());

  auto pose_map = meta(m.map("pose"));
  if (!pose_map) return std::unexpected(pose_map.error());
  auto translation = meta(pose_map->get<std::vector<double>>("translation"));
  auto rotation = meta(pose_map->get<std::vector<double>>("rotation_xyzw"));
  if (!translation) return std::unexpected(translation.error());
  if (!rotation) return std::unexpected(rotation.error());
  if (auto done = meta(pose_map->finish()); !done) return std::unexpected(done.error());
  if (translation->size() != 3 || rotation->size() != 4) {
    return fail(E::kMetadata, "{}: pose needs 3 translation and 4 rotation values",
                m.where("pose"));
  }
  const Eigen::Quaterniond q((*rotation)[3], (*rotation)[0], (*rotation)[1], (*rotation)[2]);
  if (!(std::abs(q.norm() - 1.0) < 1e-6)) {
    return fail(E::kMetadata, "{}: rotation_xyzw is not a unit quaternion (norm {})",
                pose_map->where("rotation_xyzw"), q.norm());
  }

  auto proj_map = meta(m.map("projection"));
  if (!proj_map) return std::unexpected(proj_map.error());
  auto model = meta(proj_map->get<std::string>("model"));
  auto columns = meta(proj_map->get<int>("columns"));
  auto rows = meta(proj_map->get<int>("rows"));
  auto top = meta(proj_map->get<double>("top"));
  auto depth_kind = meta(proj_map->get<std::string>("depth"));
  if (!model) return std::unexpected(model.error());
  if (!columns) return std::unexpected(columns.error());
  if (!rows) return std::unexpected(rows.error());
  if (!top) return std::unexpected(top.error());
  if (!depth_kind) return std::unexpected(depth_kind.error());
  if (auto done = meta(proj_map->finish()); !done) return std::unexpected(done.error());
  if (auto done = meta(m.finish()); !done) return std::unexpected(done.error());
  if (*model != "cylindrical" || *depth_kind != "cylinder_distance_mm") {
    return fail(E::kMetadata,
                "{}: only model 'cylindrical' with depth 'cylinder_distance_mm' is supported",
                m.where("projection"));
  }
  if (*columns < 8 || *rows < 1 || !std::isfinite(*top)) {
    return fail(E::kMetadata, "{}: bad projection ({} columns, {} rows, top {})",
                m.where("projection"), *columns, *rows, *top);
  }

  Panorama p;
  p.stamp = Time(*stamp);
  p.end_stamp = Time(*end_stamp);
  p.frame_id = *frame_id;
  p.frame_count = *frame_count;
  p.pose = Eigen::Translation3d((*translation)[0], (*translation)[1], (*translation)[2]) *
           q.normalized();
  p.projection = {*columns, *rows, *top};

  const std::filesystem::path dir = metadata.parent_path();
  const std::filesystem::path rgb_path = dir / *rgb_name, depth_path = dir / *depth_name;
  const cv::Mat bgr = cv::imread(rgb_path.string(), cv::IMREAD_COLOR);
  if (bgr.empty()) {
    return fail(E::kRead, "{}: cannot read the colour image '{}'", m.where("rgb"),
                rgb_path.string());
  }
  p.depth = cv::imread(depth_path.string(), cv::IMREAD_UNCHANGED);
  if (p.depth.empty()) {
    return fail(E::kRead, "{}: cannot read the depth image '{}'", m.where("depth"),
                depth_path.string());
  }
  cv::cvtColor(bgr, p.rgb, cv::COLOR_BGR2RGB);
  if (auto ok = check_images(p); !ok) {
    return fail(E::kMetadata,
                "{}: images {} ({}x{}) and {} ({}x{}, type {}) do not match the "
                "projection {}x{} or are not 8-bit colour and 16-bit depth",
                file, rgb_path.string(), p.rgb.cols, p.rgb.rows, depth_path.string(), p.depth.cols,
                p.depth.rows, p.depth.type(), *columns, *rows);
  }
  return p;
}

}  // namespace vantage::mapping
