#include <array>
#include <cmath>
#include <unordered_map>

#include <octomap/ColorOcTree.h>

#include <vantage/base/options.hpp>
#include <vantage/mapping/color_octree.hpp>

namespace vantage::mapping {

const options::Schema<ColorOctreeOptions>& ColorOctreeOptions::schema() {
  using O = ColorOctreeOptions;
  static const options::Schema<O> s = [] {
    // OctoMap's probabilities lie strictly inside their halves of (0, 1).
    const auto open = [](double min, double max) {
      return options::Range<double>{min, max, true, true};
    };
    options::Schema<O> s;
    s.add("resolution", &O::resolution, {0.001, 10.0}, "m", "Octree leaf edge")
        .add("max_range", &O::max_range, {0.0, 100.0}, "m",
             "Range from the panorama centre; farther points only clear space up to it (0 = "
             "unlimited)")
        .add("probability_hit", &O::probability_hit, open(0.5, 1.0), "",
             "Occupancy probability of a hit")
        .add("probability_miss", &O::probability_miss, open(0.0, 0.5), "",
             "Occupancy probability of a miss")
        .add("clamping_min", &O::clamping_min, open(0.0, 0.5), "", "Lower clamping bound")
        .add("clamping_max", &O::clamping_max, open(0.5, 1.0), "", "Upper clamping bound")
        .add("pixel_stride", &O::pixel_stride, {1, 64}, "",
             "Every n-th panorama pixel (both directions) goes into the octree")
        .add("clear_free_space", &O::clear_free_space,
             "Clear the voxels between the centre and each point")
        .add("discretize", &O::discretize, "One ray per end voxel instead of one per point");
    return s;
  }();
  return s;
}

Result<void, Map3dError> ColorOctreeOptions::validate() const {
  if (auto e = schema().check_fields(*this)) {
    return fail(Map3dError::kInvalidOptions, "color octree: {}", *e);
  }
  return {};
}

ColorOctreeMap::ColorOctreeMap(const ColorOctreeOptions& options)
    : options_(options), tree_(std::make_unique<octomap::ColorOcTree>(options.resolution)) {
  tree_->setProbHit(options.probability_hit);
  tree_->setProbMiss(options.probability_miss);
  tree_->setClampingThresMin(options.clamping_min);
  tree_->setClampingThresMax(options.clamping_max);
}

ColorOctreeMap::ColorOctreeMap(ColorOctreeMap&&) noexcept = default;
ColorOctreeMap& ColorOctreeMap::operator=(ColorOctreeMap&&) noexcept = default;
ColorOctreeMap::~ColorOctreeMap() = default;

Result<ColorOctreeMap, Map3dError> ColorOctreeMap::create(const ColorOctreeOptions& options) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  return ColorOctreeMap(options);
}

OctreeInsertStats ColorOctreeMap::insert(const Panorama& panorama) {
  OctreeInsertStats stats;
  const std::vector<ColoredPoint> points = panorama_points(panorama, options_.pixel_stride);
  const Eigen::Vector3d centre = panorama.pose.translation();
  const octomap::point3d origin(static_cast<float>(centre.x()), static_cast<float>(centre.y()),
                                static_cast<float>(centre.z()));
  const double max_range = options_.max_range > 0.0 ? options_.max_range : -1.0;

  // Mean colour per voxel of the points within range.
  struct ColourSum {
    std::array<std::uint32_t, 3> sum{};
    std::uint32_t count = 0;
  };
  std::unordered_map<octomap::OcTreeKey, ColourSum, octomap::OcTreeKey::KeyHash> colours;
  octomap::Pointcloud cloud;
  cloud.reserve(points.size());
  for (const ColoredPoint& p : points) {
    const octomap::point3d q(p.position.x(), p.position.y(), p.position.z());
    cloud.push_back(q);
    if (max_range > 0.0 && (q - origin).norm() > max_range) continue;
    octomap::OcTreeKey key;
    if (!tree_->coordToKeyChecked(q, key)) continue;
    ColourSum& c = colours[key];
    c.sum[0] += p.r;
    c.sum[1] += p.g;
    c.sum[2] += p.b;
    ++c.count;
  }
  stats.points = cloud.size();

  if (options_.clear_free_space) {
    tree_->insertPointCloud(cloud, origin, max_range, /*lazy_eval=*/false, options_.discretize);
  } else {
    for (const auto& [key, unused] : colours) tree_->updateNode(key, true, /*lazy_eval=*/true);
  }
  for (const auto& [key, c] : colours) {
    const auto mean = [&](int i) {
      return static_cast<std::uint8_t>((c.sum[static_cast<std::size_t>(i)] + c.count / 2) /
                                       c.count);
    };
    if (tree_->averageNodeColor(key, mean(0), mean(1), mean(2)) != nullptr) ++stats.coloured_voxels;
  }
  tree_->updateInnerOccupancy();
  return stats;
}

Result<void, Map3dError> ColorOctreeMap::save(const std::filesystem::path& path) const {
  if (!tree_->write(path.string())) {
    return fail(Map3dError::kWrite, "{}: cannot write the octree", path.string());
  }
  return {};
}

std::vector<OccupiedVoxel> ColorOctreeMap::occupied_voxels() const {
  std::vector<OccupiedVoxel> out;
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    const octomap::point3d c = it.getCoordinate();
    const octomap::ColorOcTreeNode::Color colour = it->getColor();
    out.push_back({Eigen::Vector3d(c.x(), c.y(), c.z()), it.getSize(),
                   static_cast<float>(it->getOccupancy()), colour.r, colour.g, colour.b});
  }
  return out;
}

std::optional<double> ColorOctreeMap::occupancy_at(const Eigen::Vector3d& point) const {
  const octomap::ColorOcTreeNode* node = tree_->search(point.x(), point.y(), point.z());
  if (node == nullptr) return std::nullopt;
  return node->getOccupancy();
}

std::size_t ColorOctreeMap::leaf_count() const {
  return tree_->getNumLeafNodes();
}

std::size_t ColorOctreeMap::memory_bytes() const {
  return tree_->memoryUsage();
}

}  // namespace vantage::mapping
