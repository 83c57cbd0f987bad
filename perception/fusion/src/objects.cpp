#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <unordered_map>

#include <fmt/format.h>

#include <vantage/base/json.hpp>
#include <vantage/base/options.hpp>
#include <vantage/perception/objects.hpp>

namespace vantage::perception {
namespace {

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  std::size_t find(std::size_t i) {
    while (parent_[i] != i) {
      parent_[i] = parent_[parent_[i]];
      i = parent_[i];
    }
    return i;
  }
  // The smaller index stays root, so a group's root is its oldest label.
  void unite(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<std::size_t> parent_;
};

const std::string& dominant_class(const LabelInfo& info) {
  static const std::string kNone;
  const std::string* best = &kNone;
  double best_score = -std::numeric_limits<double>::infinity();
  for (const auto& [name, score] : info.class_scores) {
    if (score > best_score) {
      best_score = score;
      best = &name;
    }
  }
  return *best;
}

struct Group {
  VoxelKey lo{std::numeric_limits<std::int32_t>::max(), std::numeric_limits<std::int32_t>::max(),
              std::numeric_limits<std::int32_t>::max()};
  VoxelKey hi{std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::min(),
              std::numeric_limits<std::int32_t>::min()};
  double confidence_sum = 0.0;
  std::size_t entries = 0;
  std::size_t voxels = 0;
  std::set<std::int64_t> views;
  std::map<std::string, double> class_scores;
  std::vector<LabelId> labels;
  int detections = 0;
};


}  // namespace

const options::Schema<ObjectOptions>& ObjectOptions::schema() {
  using O = ObjectOptions;
  static const options::Schema<O> s = [] {
    options::Schema<O> o;
    o.add("min_voxels", &O::min_voxels, {1, 100000000}, "", "Smaller objects are omitted")
        .add("min_views", &O::min_views, {1, 100000}, "",
             "Objects seen in fewer panoramas are omitted")
        .add("min_confidence", &O::min_confidence, {0.0, 1.0}, "",
             "Objects of lower mean confidence are omitted")
        .add("merge_distance", &O::merge_distance, {0.0, 2.0}, "m",
             "Distance between voxels of one class that join one object");
    return o;
  }();
  return s;
}

FusionResult<void> ObjectOptions::validate() const {
  if (auto e = schema().check_fields(*this)) {
    return fail(FusionError::kInvalidOptions, "objects.{}", *e);
  }
  return {};
}

std::vector<FusedObject> extract_objects(const LabelMap& map, const ObjectOptions& o) {
  const auto& labels = map.labels();
  std::unordered_map<LabelId, std::size_t> index;
  std::vector<const LabelInfo*> infos;
  std::vector<const std::string*> classes;
  for (const auto& [id, info] : labels) {
    index.emplace(id, infos.size());
    infos.push_back(&info);
    classes.push_back(&dominant_class(info));
  }
  UnionFind groups(infos.size());
  auto unite_same_class = [&](const VoxelLabels& a, const VoxelLabels& b) {
    for (const LabelConfidence& ea : a.entries()) {
      const std::size_t ia = index.at(ea.label);
      for (const LabelConfidence& eb : b.entries()) {
        const std::size_t ib = index.at(eb.label);
        if (ia != ib && *classes[ia] == *classes[ib]) groups.unite(ia, ib);
      }
    }
  };

  // Neighbour offsets within merge_distance, one of each +/- pair.
  std::vector<VoxelKey> offsets;
  const double reach = o.merge_distance / map.options().voxel_size;
  const int r = static_cast<int>(std::floor(reach + 1e-9));
  for (int dx = -r; dx <= r; ++dx) {
    for (int dy = -r; dy <= r; ++dy) {
      for (int dz = -r; dz <= r; ++dz) {
        const VoxelKey d{dx, dy, dz};
        if (d <= VoxelKey{} || dx * dx + dy * dy + dz * dz > reach * reach + 1e-9) continue;
        offsets.push_back(d);
      }
    }
  }

  for (const auto& [key, voxel] : map.voxels()) {
    unite_same_class(voxel, voxel);
    for (const VoxelKey& d : offsets) {
      if (const VoxelLabels* n = map.find({key.x + d.x, key.y + d.y, key.z + d.z})) {
        unite_same_class(voxel, *n);
      }
    }
  }

  std::map<std::size_t, Group> by_root;
  for (const auto& [key, voxel] : map.voxels()) {
    std::size_t roots[VoxelLabels::kCapacity];
    std::size_t n_roots = 0;
    for (const LabelConfidence& e : voxel.entries()) {
      const std::size_t root = groups.find(index.at(e.label));
      Group& g = by_root[root];
      g.lo = {std::min(g.lo.x, key.x), std::min(g.lo.y, key.y), std::min(g.lo.z, key.z)};
      g.hi = {std::max(g.hi.x, key.x), std::max(g.hi.y, key.y), std::max(g.hi.z, key.z)};
      g.confidence_sum += e.confidence;
      ++g.entries;
      if (std::find(roots, roots + n_roots, root) == roots + n_roots) {
        roots[n_roots++] = root;
        ++g.voxels;
      }
    }
  }
  for (std::size_t i = 0; i < infos.size(); ++i) {
    const auto it = by_root.find(groups.find(i));
    if (it == by_root.end()) continue;
    Group& g = it->second;
    g.labels.push_back(infos[i]->id);
    g.views.insert(infos[i]->views.begin(), infos[i]->views.end());
    for (const auto& [name, score] : infos[i]->class_scores) g.class_scores[name] += score;
    g.detections += infos[i]->detections;
  }

  const double s = map.options().voxel_size;
  std::vector<FusedObject> out;
  for (auto& [root, g] : by_root) {
    if (g.voxels < static_cast<std::size_t>(o.min_voxels) ||
        g.views.size() < static_cast<std::size_t>(o.min_views)) {
      continue;
    }
    FusedObject obj;
    obj.confidence = g.confidence_sum / static_cast<double>(g.entries);
    if (obj.confidence < o.min_confidence) continue;
    std::sort(g.labels.begin(), g.labels.end());
    obj.id = g.labels.front();
    double total = 0.0, best = -1.0;
    for (const auto& [name, score] : g.class_scores) {
      total += score;
      if (score > best) {
        best = score;
        obj.class_name = name;
      }
    }
    obj.class_fraction = total > 0.0 ? best / total : 0.0;
    const Eigen::Vector3d lo(g.lo.x * s, g.lo.y * s, g.lo.z * s);
    const Eigen::Vector3d hi((g.hi.x + 1) * s, (g.hi.y + 1) * s, (g.hi.z + 1) * s);
    obj.box.center = 0.5 * (lo + hi);
    obj.box.size = hi - lo;
    obj.voxels = g.voxels;
    obj.view_ids.assign(g.views.begin(), g.views.end());
    obj.labels = std::move(g.labels);
    obj.detections = g.detections;
    out.push_back(std::move(obj));
  }
  std::sort(out.begin(), out.end(), [](const FusedObject& a, const FusedObject& b) {
    return a.confidence != b.confidence ? a.confidence > b.confidence : a.id < b.id;
  });
  return out;
}

std::string objects_to_json(std::span<const FusedObject> objects) {
  std::string out = "{\n  \"objects\": [";
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const FusedObject& o = objects[i];
    out += i == 0 ? "\n    {" : ",\n    {";
    out += fmt::format("\"id\": {}, \"class\": ", o.id);
    out += json_quote(o.class_name);
    out += fmt::format(
        ", \"class_fraction\": {:.4f}, \"confidence\": {:.4f}, \"views\": {}, \"view_ids\": [{}], "
        "\"detections\": {}, \"voxels\": {}, \"center\": [{:.4f}, {:.4f}, {:.4f}], "
        "\"size\": [{:.4f}, {:.4f}, {:.4f}], \"yaw\": {:.4f}}}",
        o.class_fraction, o.confidence, o.views(), fmt::join(o.view_ids, ", "), o.detections,
        o.voxels, o.box.center.x(), o.box.center.y(), o.box.center.z(), o.box.size.x(),
        o.box.size.y(), o.box.size.z(), o.box.yaw);
  }
  out += objects.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return out;
}

FusionResult<void> write_objects_json(const std::filesystem::path& path,
                                      std::span<const FusedObject> objects) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  if (!file) {
    return fail(FusionError::kWrite, "{}: cannot open for writing", path.string());
  }
  file << objects_to_json(objects);
  file.flush();
  if (!file) return fail(FusionError::kWrite, "{}: write failed", path.string());
  return {};
}

}  // namespace vantage::perception
