#include <cmath>
#include <cstring>
#include <limits>

#include <Eigen/Geometry>
#include <pcl/filters/voxel_grid.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <vantage/base/options.hpp>
#include <vantage/mapping/point_cloud.hpp>

namespace vantage::mapping {

namespace {

pcl::PointCloud<pcl::PointXYZRGB> to_pcl(std::span<const ColoredPoint> points) {
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  cloud.reserve(points.size());
  for (const ColoredPoint& p : points) {
    pcl::PointXYZRGB q(p.r, p.g, p.b);
    q.x = p.position.x();
    q.y = p.position.y();
    q.z = p.position.z();
    cloud.push_back(q);
  }
  return cloud;
}

}  // namespace

const options::Schema<PointCloudOptions>& PointCloudOptions::schema() {
  using O = PointCloudOptions;
  static const options::Schema<O> s = [] {
    options::Schema<O> s;
    s.add("pixel_stride", &O::pixel_stride, {1, 64}, "",
          "Every n-th pixel (both directions) becomes a point")
        .add("max_range", &O::max_range, {0.0, 100.0}, "m",
             "Range from the panorama centre kept in the cloud; 0 = all")
        .add("voxel_size", &O::voxel_size, {0.0, 10.0}, "m",
             "> 0 averages the points of each voxel of the cloud");
    return s;
  }();
  return s;
}

Result<std::vector<ColoredPoint>, Map3dError> panorama_cloud(const Panorama& panorama,
                                                             const PointCloudOptions& options) {
  using E = Map3dError;
  if (options.pixel_stride < 1 || !(options.max_range >= 0.0) || !(options.voxel_size >= 0.0)) {
    return fail(E::kInvalidOptions,
                "point cloud: need pixel_stride >= 1, max_range >= 0, voxel_size >= 0 (got {}, "
                "{}, {})",
                options.pixel_stride, options.max_range, options.voxel_size);
  }
  std::vector<ColoredPoint> points = panorama_points(panorama, options.pixel_stride);
  if (options.max_range > 0.0) {
    const Eigen::Vector3f centre = panorama.pose.translation().cast<float>();
    const auto far = static_cast<float>(options.max_range);
    std::erase_if(points,
                  [&](const ColoredPoint& p) { return (p.position - centre).norm() > far; });
  }
  if (options.voxel_size <= 0.0 || points.empty()) return points;

  // PCL's voxel grid indexes voxels with 32-bit integers.
  Eigen::AlignedBox3f box;
  for (const ColoredPoint& p : points) box.extend(p.position);
  const Eigen::Array3d cells =
      (box.sizes().cast<double>().array() / options.voxel_size).floor() + 1.0;
  if (cells.prod() > static_cast<double>(std::numeric_limits<std::int32_t>::max())) {
    return fail(E::kInvalidOptions,
                "point cloud: voxel_size {} m is too small for an extent of {} m",
                options.voxel_size, box.sizes().maxCoeff());
  }
  pcl::PointCloud<pcl::PointXYZRGB>::Ptr cloud(
      new pcl::PointCloud<pcl::PointXYZRGB>(to_pcl(points)));
  pcl::VoxelGrid<pcl::PointXYZRGB> grid;
  grid.setInputCloud(cloud);
  const auto leaf = static_cast<float>(options.voxel_size);
  grid.setLeafSize(leaf, leaf, leaf);
  pcl::PointCloud<pcl::PointXYZRGB> filtered;
  grid.filter(filtered);
  std::vector<ColoredPoint> out;
  out.reserve(filtered.size());
  for (const pcl::PointXYZRGB& q : filtered) {
    out.push_back({Eigen::Vector3f(q.x, q.y, q.z), q.r, q.g, q.b});
  }
  return out;
}

PackedPointCloud pack_point_cloud(std::span<const ColoredPoint> points) {
  PackedPointCloud out;
  out.fields = {{"x", 0}, {"y", 4}, {"z", 8}, {"rgb", 12}};
  out.point_step = 16;
  out.width = static_cast<std::uint32_t>(points.size());
  out.data.resize(points.size() * out.point_step);
  std::uint8_t* d = out.data.data();
  for (const ColoredPoint& p : points) {
    const std::uint32_t rgb =
        (static_cast<std::uint32_t>(p.r) << 16) | (static_cast<std::uint32_t>(p.g) << 8) | p.b;
    const float xyz[3] = {p.position.x(), p.position.y(), p.position.z()};
    std::memcpy(d, xyz, sizeof(xyz));
    std::memcpy(d + 12, &rgb, sizeof(rgb));
    d += out.point_step;
  }
  return out;
}

Result<void, Map3dError> save_pcd(std::span<const ColoredPoint> points,
                                  const std::filesystem::path& path) {
  const pcl::PointCloud<pcl::PointXYZRGB> cloud = to_pcl(points);
  int status = -1;
  try {
    status = cloud.empty() ? -1 : pcl::io::savePCDFileBinary(path.string(), cloud);
  } catch (const pcl::PCLException&) {
    status = -1;
  }
  if (status != 0) {
    return fail(Map3dError::kWrite, "{}: cannot write the point cloud ({} points)", path.string(),
                points.size());
  }
  return {};
}

}  // namespace vantage::mapping
