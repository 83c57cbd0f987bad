// vantage::mapping::PanoramaMap3D (node name panorama_map3d): the 3D map of the panoramas.
//
// Subscribes panorama (vantage_msgs/Panorama, reliable). For each panorama:
//   - inserts its depth into a coloured OctoMap (ColorOctreeMap: resolution, max_range, ... );
//   - publishes its points in the panorama's frame (map) on panorama/points
//     (sensor_msgs/PointCloud2, fields x y z rgb, every cloud_stride-th pixel, optional range
//     limit and voxel filter);
//   - writes into output_directory ("" = no files) map.ot (the octree so far, replaced
//     atomically, after every panorama and when the node is destroyed), panorama_<capture_id>.pcd
//     when save_clouds, and, when the node is destroyed (shutdown), memory.json: the memory of
//     all panoramas against a voxel grid of the same detail (compare_memory), also logged. The
//     comparison runs over every pixel of every panorama kept, so it is made once, at the end;
//     memory_report false skips it and keeps no panorama.

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <vantage/base/options.hpp>
#include <vantage/component.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/mapping/color_octree.hpp>
#include <vantage/mapping/convert/panorama.hpp>
#include <vantage/mapping/panorama_memory.hpp>
#include <vantage/mapping/point_cloud.hpp>
#include <vantage/option_binding.hpp>
#include <vantage/qos.hpp>

#include <sensor_msgs/msg/point_cloud2.hpp>
#include <sensor_msgs/msg/point_field.hpp>
#include <vantage_msgs/msg/panorama.hpp>

namespace vantage::mapping {

namespace {

constexpr std::uint8_t kFloat32 = 7;  // sensor_msgs/PointField FLOAT32

sensor_msgs::msg::PointCloud2 to_cloud_message(const PackedPointCloud& cloud, Time stamp,
                                               const std::string& frame_id) {
  sensor_msgs::msg::PointCloud2 m;
  m.header().stamp(convert::to_time_msg(stamp));
  m.header().frame_id(frame_id);
  m.height(1);
  m.width(cloud.width);
  for (const PackedPointCloud::Field& f : cloud.fields) {
    sensor_msgs::msg::PointField field;
    field.name(f.name);
    field.offset(f.offset);
    field.datatype(kFloat32);
    field.count(1);
    m.fields().push_back(std::move(field));
  }
  m.is_bigendian(false);
  m.point_step(cloud.point_step);
  m.row_step(cloud.point_step * cloud.width);
  m.data(cloud.data);
  m.is_dense(true);
  return m;
}

std::string memory_json(const MemoryComparison& m) {
  const Eigen::Vector3d lo = m.bounds.min(), hi = m.bounds.max();
  return fmt::format(
      "{{\n"
      "  \"panoramas\": {},\n"
      "  \"pixels\": {},\n"
      "  \"panorama_bytes\": {},\n"
      "  \"panorama_png_bytes\": {},\n"
      "  \"voxel_size\": {},\n"
      "  \"bounds\": {{\"min\": [{}, {}, {}], \"max\": [{}, {}, {}]}},\n"
      "  \"dense_voxels\": {},\n"
      "  \"dense_bytes\": {},\n"
      "  \"occupied_voxels\": {},\n"
      "  \"sparse_bytes\": {},\n"
      "  \"dense_over_panorama\": {},\n"
      "  \"sparse_over_panorama\": {}\n"
      "}}\n",
      m.panoramas, m.pixels, m.panorama_bytes, m.panorama_png_bytes, m.voxel_size, lo.x(), lo.y(),
      lo.z(), hi.x(), hi.y(), hi.z(), m.dense_voxels, m.dense_bytes, m.occupied_voxels,
      m.sparse_bytes, static_cast<double>(m.dense_bytes) / static_cast<double>(m.panorama_bytes),
      static_cast<double>(m.sparse_bytes) / static_cast<double>(m.panorama_bytes));
}

// The 3D map's parameters: the octree's options under their own names, the published clouds'
// as cloud_<option> (pixel_stride as cloud_stride), the memory comparison's as memory_<option>,
// and the files.
struct Map3dOptions {
  ColorOctreeOptions octree;
  PointCloudOptions cloud{.pixel_stride = 2};
  bool save_clouds = false;
  bool memory_report = true;
  VoxelComparisonOptions memory{.encode_png = true};
  std::string output_directory;

  Result<void, Map3dError> validate() const {
    if (cloud.voxel_size > 0.0 && cloud.voxel_size < 1e-3) {
      return fail(Map3dError::kInvalidOptions, "cloud_voxel_size {} m is below 1 mm",
                  cloud.voxel_size);
    }
    return {};
  }

  static const options::Schema<Map3dOptions>& schema() {
    using O = Map3dOptions;
    static const options::Schema<O> s = [] {
      options::Schema<O> s;
      s.nest("", &O::octree, ColorOctreeOptions::schema());
      const options::Schema<PointCloudOptions>& cloud = PointCloudOptions::schema();
      const options::Field* f = cloud.find("pixel_stride");
      s.add_integer<int>(
          "cloud_stride", [](auto& o) -> auto& { return o.cloud.pixel_stride; }, *f->integer_range,
          f->unit, f->description);
      f = cloud.find("max_range");
      s.add_real<double>(
          "cloud_max_range", [](auto& o) -> auto& { return o.cloud.max_range; }, *f->real_range,
          f->unit, f->description);
      f = cloud.find("voxel_size");
      s.add_real<double>(
          "cloud_voxel_size", [](auto& o) -> auto& { return o.cloud.voxel_size; }, *f->real_range,
          f->unit, f->description);
      s.add("save_clouds", &O::save_clouds,
            "Also write each cloud as panorama_<id>.pcd into output_directory")
          .add("memory_report", &O::memory_report,
               "Compare the panoramas' memory with a voxel grid (memory.json)");
      const options::Schema<VoxelComparisonOptions>& memory = VoxelComparisonOptions::schema();
      f = memory.find("voxel_size");
      s.add_real<double>(
          "memory_voxel_size", [](auto& o) -> auto& { return o.memory.voxel_size; }, *f->real_range,
          f->unit, f->description);
      f = memory.find("encode_png");
      s.add_flag(
          "memory_encode_png", [](auto& o) -> auto& { return o.memory.encode_png; },
          f->description);
      s.add("output_directory", &O::output_directory,
            "Folder for map.ot, memory.json and clouds; \"\" = none");
      return s;
    }();
    return s;
  }
};

}  // namespace

class PanoramaMap3D : public Node {
 public:
  explicit PanoramaMap3D(const NodeOptions& options);
  ~PanoramaMap3D() override;

 private:
  void on_panorama(const vantage_msgs::msg::Panorama& msg);
  void write_map();
  void write_memory_report();

  PointCloudOptions cloud_options_;
  VoxelComparisonOptions memory_options_;
  bool memory_report_ = true;
  bool save_clouds_ = false;
  std::filesystem::path output_directory_;
  std::optional<ColorOctreeMap> map_;
  std::vector<Panorama> panoramas_;
  std::size_t png_bytes_ = 0;  // of panoramas_, each encoded once on arrival
  std::size_t inserted_ = 0;
  std::shared_ptr<Subscription<vantage_msgs::msg::Panorama>> subscription_;
  std::shared_ptr<Publisher<sensor_msgs::msg::PointCloud2>> cloud_publisher_;
};

PanoramaMap3D::PanoramaMap3D(const NodeOptions& options) : Node("panorama_map3d", options) {
  // Read-only: the octree is made once, and the memory report covers every panorama.
  const auto bound = vantage::bind(*this, "", Map3dOptions::schema());
  if (!bound) return;
  const Map3dOptions o = bound->get();
  cloud_options_ = o.cloud;
  memory_options_ = o.memory;
  memory_report_ = o.memory_report;
  save_clouds_ = o.save_clouds;
  output_directory_ = o.output_directory;

  auto map = ColorOctreeMap::create(o.octree);
  if (!map) {
    report_configuration_error(map.error().message);
    return;
  }
  map_ = std::move(*map);
  cloud_publisher_ =
      create_publisher<sensor_msgs::msg::PointCloud2>("panorama/points", QoS{}.keep_last(4));
  subscription_ = create_subscription<vantage_msgs::msg::Panorama>(
      "panorama", QoS{}.reliable().keep_last(4),
      [this](const vantage_msgs::msg::Panorama& m) { on_panorama(m); });
  logger().info("3D map: octree of {} m, clouds every {} px, files {}", o.octree.resolution,
                cloud_options_.pixel_stride,
                output_directory_.empty() ? "off" : output_directory_.string());
}

PanoramaMap3D::~PanoramaMap3D() {
  if (inserted_ > 0) {
    write_map();
    write_memory_report();
  }
}

void PanoramaMap3D::on_panorama(const vantage_msgs::msg::Panorama& msg) {
  auto panorama = convert::from_message(msg);
  if (!panorama) {
    logger().warn("ignoring panorama {}: {}", msg.capture_id(), panorama.error().message);
    return;
  }
  const OctreeInsertStats stats = map_->insert(*panorama);
  auto cloud = panorama_cloud(*panorama, cloud_options_);
  if (cloud) {
    cloud_publisher_->publish(
        to_cloud_message(pack_point_cloud(*cloud), panorama->stamp, panorama->frame_id));
    if (save_clouds_ && !output_directory_.empty()) {
      std::error_code ec;
      std::filesystem::create_directories(output_directory_, ec);
      const auto path = output_directory_ / fmt::format("panorama_{:04d}.pcd", msg.capture_id());
      if (auto saved = save_pcd(*cloud, path); !saved) {
        logger().error("{}", saved.error().message);
      }
    }
  } else {
    logger().warn("panorama {}: no cloud: {}", msg.capture_id(), cloud.error().message);
  }
  logger().info("panorama {}: {} points into the octree ({} leaves, {} bytes), cloud of {}",
                msg.capture_id(), stats.points, map_->leaf_count(), map_->memory_bytes(),
                cloud ? cloud->size() : 0);
  if (memory_report_) {
    if (memory_options_.encode_png) png_bytes_ += png_bytes(*panorama);
    panoramas_.push_back(std::move(*panorama));
  }
  ++inserted_;
  write_map();
}

void PanoramaMap3D::write_map() {
  if (output_directory_.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(output_directory_, ec);
  const auto path = output_directory_ / "map.ot";
  auto partial = path;
  partial += ".partial";
  if (auto saved = map_->save(partial); !saved) {
    logger().error("{}", saved.error().message);
    return;
  }
  std::filesystem::rename(partial, path, ec);
  if (ec) {
    logger().error("{}: cannot replace the map: {}", path.string(), ec.message());
  }
}

void PanoramaMap3D::write_memory_report() {
  if (!memory_report_ || panoramas_.empty()) return;
  VoxelComparisonOptions options = memory_options_;
  options.encode_png = false;  // counted once per panorama on arrival
  auto report = compare_memory(panoramas_, options);
  if (!report) {
    logger().warn("memory report: {}", report.error().message);
    return;
  }
  MemoryComparison& m = *report;
  m.panorama_png_bytes = png_bytes_;
  logger().info(
      "memory of {} panoramas: {} bytes raw, {} as PNG; a voxel grid of {:.4f} m over the same "
      "space: {} bytes dense ({:.1f}x), {} bytes sparse ({:.2f}x)",
      m.panoramas, m.panorama_bytes, m.panorama_png_bytes, m.voxel_size, m.dense_bytes,
      static_cast<double>(m.dense_bytes) / static_cast<double>(m.panorama_bytes), m.sparse_bytes,
      static_cast<double>(m.sparse_bytes) / static_cast<double>(m.panorama_bytes));
  if (output_directory_.empty()) return;
  const auto path = output_directory_ / "memory.json";
  std::ofstream out(path);
  out << memory_json(m);
  out.close();
  if (!out) logger().error("{}: cannot write the memory report", path.string());
}

}  // namespace vantage::mapping

VANTAGE_REGISTER_COMPONENT(vantage::mapping::PanoramaMap3D)
