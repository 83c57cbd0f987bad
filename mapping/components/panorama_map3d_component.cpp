// vantage::mapping::PanoramaMap3D (node name panorama_map3d): the 3D map of the panoramas.
//
// Subscribes panorama (vantage_msgs/Panorama, reliable). For each panorama:
//   - inserts its depth into a coloured OctoMap (ColorOctreeMap: resolution, max_range, ... );
//   - publishes its points in the panorama's frame (map) on panorama/points
//     (sensor_msgs/PointCloud2, fields x y z rgb, every cloud_stride-th pixel, optional range
//     limit and voxel filter);
//   - writes into output_directory ("" = no files) map.ot (the octree so far, replaced
//     atomically), panorama_<capture_id>.pcd when save_clouds, and memory.json: the memory of
//     all panoramas so far against a voxel grid of the same detail (compare_memory), also
//     logged. The comparison runs over every pixel of every panorama kept, so its time
//     grows with the mission; memory_report false skips it and keeps no panorama.
// map.ot and memory.json are written again when the node is destroyed (shutdown).

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <vantage/component.hpp>
#include <vantage/convert/geometry.hpp>
#include <vantage/mapping/color_octree.hpp>
#include <vantage/mapping/convert/panorama.hpp>
#include <vantage/mapping/panorama_memory.hpp>
#include <vantage/mapping/point_cloud.hpp>
#include <vantage/qos.hpp>

#include "parameters.hpp"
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
  using detail::declare_bool;
  using detail::declare_double;
  using detail::declare_int;
  using detail::declare_string;
  ColorOctreeOptions o;
  o.resolution =
      declare_double(*this, "resolution", o.resolution, 0.001, 10.0, "Octree leaf edge, metres");
  o.max_range = declare_double(*this, "max_range", o.max_range, 0.0, 100.0,
                               "Metres from the panorama centre; farther points only clear "
                               "space up to it (0 = unlimited)");
  o.probability_hit = declare_double(*this, "probability_hit", o.probability_hit, 0.5, 1.0,
                                     "Occupancy probability of a hit");
  o.probability_miss = declare_double(*this, "probability_miss", o.probability_miss, 0.0, 0.5,
                                      "Occupancy probability of a miss");
  o.clamping_min =
      declare_double(*this, "clamping_min", o.clamping_min, 0.0, 0.5, "Lower clamping bound");
  o.clamping_max =
      declare_double(*this, "clamping_max", o.clamping_max, 0.5, 1.0, "Upper clamping bound");
  o.pixel_stride = static_cast<int>(
      declare_int(*this, "pixel_stride", o.pixel_stride, 1, 64,
                  "Every n-th panorama pixel (both directions) goes into the octree"));
  o.clear_free_space = declare_bool(*this, "clear_free_space", o.clear_free_space,
                                    "Clear the voxels between the centre and each point");
  o.discretize = declare_bool(*this, "discretize", o.discretize,
                              "One ray per end voxel instead of one per point");
  cloud_options_.pixel_stride = static_cast<int>(declare_int(
      *this, "cloud_stride", 2, 1, 64, "Every n-th pixel (both directions) in panorama/points"));
  cloud_options_.max_range = declare_double(*this, "cloud_max_range", 0.0, 0.0, 100.0,
                                            "Metres of range kept in panorama/points; 0 = all");
  cloud_options_.voxel_size =
      declare_double(*this, "cloud_voxel_size", 0.0, 0.0, 10.0,
                     "Metres; > 0 averages the points of each voxel of panorama/points");
  save_clouds_ = declare_bool(*this, "save_clouds", false,
                              "Also write each cloud as panorama_<id>.pcd into output_directory");
  memory_report_ = declare_bool(*this, "memory_report", true,
                                "Compare the panoramas' memory with a voxel grid (memory.json)");
  memory_options_.voxel_size =
      declare_double(*this, "memory_voxel_size", 0.0, 0.0, 10.0,
                     "Voxel edge of the comparison grid, metres; 0 = the panoramas' own detail");
  memory_options_.encode_png =
      declare_bool(*this, "memory_encode_png", true, "Also count the PNG-encoded panorama bytes");
  output_directory_ = declare_string(*this, "output_directory", "",
                                     "Folder for map.ot, memory.json and clouds; \"\" = none");

  auto map = ColorOctreeMap::create(o);
  if (!map) {
    report_configuration_error(map.error().message);
    return;
  }
  if (cloud_options_.voxel_size > 0.0 && cloud_options_.voxel_size < 1e-3) {
    report_configuration_error(
        fmt::format("cloud_voxel_size {} m is below 1 mm", cloud_options_.voxel_size));
    return;
  }
  map_ = std::move(*map);
  cloud_publisher_ =
      create_publisher<sensor_msgs::msg::PointCloud2>("panorama/points", QoS{}.keep_last(4));
  subscription_ = create_subscription<vantage_msgs::msg::Panorama>(
      "panorama", QoS{}.reliable().keep_last(4),
      [this](const vantage_msgs::msg::Panorama& m) { on_panorama(m); });
  logger().info("3D map: octree of {} m, clouds every {} px, files {}", o.resolution,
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
  write_memory_report();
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
