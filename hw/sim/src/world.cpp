#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <set>

#include <opencv2/imgproc.hpp>

#include <vantage/sim/coco.hpp>
#include <vantage/sim/world.hpp>

#include "world_checks.hpp"

namespace vantage::sim {

std::string_view to_string(SimError code) {
  switch (code) {
    case SimError::kWorldFolder:
      return "world folder";
    case SimError::kMap:
      return "map";
    case SimError::kYaml:
      return "yaml";
    case SimError::kUnknownClass:
      return "unknown class";
    case SimError::kObjectOutsideMap:
      return "object outside map";
    case SimError::kPlacement:
      return "placement";
    case SimError::kStartBlocked:
      return "start blocked";
    case SimError::kNoFreeSpace:
      return "no free space";
    case SimError::kOption:
      return "option";
    case SimError::kWrite:
      return "write";
  }
  return "unknown";
}

namespace detail {

std::optional<std::pair<SimError, std::string>> check_object(const SimObject& o,
                                                             const grid::GridGeometry& g) {
  using R = std::pair<SimError, std::string>;
  if (o.name.empty()) return R{SimError::kYaml, "object without a name"};
  if (!o.object_class.empty() && !is_coco_class(o.object_class)) {
    return R{SimError::kUnknownClass,
             fmt::format("object '{}': class '{}' is not a COCO class (use \"\" for clutter)",
                         o.name, o.object_class)};
  }
  const bool box = o.shape == Shape::kBox;
  if (box ? !(o.size_x > 0.0 && o.size_y > 0.0) : !(o.radius > 0.0)) {
    return R{SimError::kYaml, fmt::format("object '{}': footprint size must be positive", o.name)};
  }
  if (!(o.height > 0.0) || !(o.z >= 0.0)) {
    return R{SimError::kYaml, fmt::format("object '{}': need height > 0 and z >= 0 (got {}, {})",
                                          o.name, o.height, o.z)};
  }
  // The footprint's axis-aligned box must lie inside the map.
  double ex, ey;
  if (box) {
    const double c = std::abs(std::cos(o.pose.yaw)), s = std::abs(std::sin(o.pose.yaw));
    ex = 0.5 * (c * o.size_x + s * o.size_y);
    ey = 0.5 * (s * o.size_x + c * o.size_y);
  } else {
    ex = ey = o.radius;
  }
  const Eigen::Vector2d lo = g.origin, hi = g.max_corner();
  if (o.pose.x - ex < lo.x() || o.pose.x + ex > hi.x() || o.pose.y - ey < lo.y() ||
      o.pose.y + ey > hi.y()) {
    return R{SimError::kObjectOutsideMap,
             fmt::format("object '{}' at ({:.2f}, {:.2f}) reaches outside the map "
                         "[{:.2f}, {:.2f}] x [{:.2f}, {:.2f}]",
                         o.name, o.pose.x, o.pose.y, lo.x(), hi.x(), lo.y(), hi.y())};
  }
  return std::nullopt;
}

}  // namespace detail

SimResult<World> World::create(grid::OccupancyGrid map, WorldProperties properties,
                               std::vector<SimObject> objects, std::optional<Pose2> start) {
  if (!(properties.wall_height > 0.0)) {
    return fail(SimError::kOption, "world '{}': wall_height must be positive, got {}",
                properties.name, properties.wall_height);
  }
  if (map.geometry.width <= 0 || map.geometry.height <= 0 ||
      map.cells.size() != map.geometry.cell_count()) {
    return fail(SimError::kMap, "world '{}': the map is empty or inconsistent", properties.name);
  }
  std::set<std::string, std::less<>> names;
  for (const SimObject& o : objects) {
    if (auto problem = detail::check_object(o, map.geometry)) {
      return std::unexpected(Failure<SimError>{problem->first, problem->second});
    }
    if (!names.insert(o.name).second) {
      return fail(SimError::kYaml, "world '{}': two objects are named '{}'", properties.name,
                  o.name);
    }
  }
  World w;
  w.properties_ = std::move(properties);
  w.map_ = std::move(map);
  w.objects_ = std::move(objects);
  w.start_ = start;
  w.cell_flags_.resize(w.map_.cells.size());
  for (std::size_t i = 0; i < w.map_.cells.size(); ++i) {
    const std::int8_t v = w.map_.cells[i];
    w.cell_flags_[i] = (v < 0 || v >= 50) ? kSolidFlag : 0;
  }
  if (w.properties_.carve_objects >= 0.0) {
    const grid::GridGeometry& g = w.map_.geometry;
    constexpr double kFloorStanding = 0.05;  // metres: objects resting on the floor
    for (const SimObject& o : w.objects_) {
      if (o.z > kFloorStanding) continue;
      const double reach = o.bounding_radius() + w.properties_.carve_objects;
      const grid::CellIndex a = g.cell_at(o.pose.translation() - Eigen::Vector2d(reach, reach));
      const grid::CellIndex b = g.cell_at(o.pose.translation() + Eigen::Vector2d(reach, reach));
      for (int y = std::max(a.y, 0); y <= std::min(b.y, g.height - 1); ++y) {
        for (int x = std::max(a.x, 0); x <= std::min(b.x, g.width - 1); ++x) {
          if (o.footprint_distance(g.center({x, y})) <= w.properties_.carve_objects) {
            w.cell_flags_[g.linear({x, y})] = 0;
          }
        }
      }
    }
  }
  w.index_objects();
  return w;
}

void World::index_objects() {
  const grid::GridGeometry& g = map_.geometry;
  std::vector<std::uint32_t> counts(g.cell_count() + 1, 0);
  auto for_cells = [&](const SimObject& o, auto&& f) {
    const double r = o.bounding_radius();
    const grid::CellIndex a = g.cell_at(o.pose.translation() - Eigen::Vector2d(r, r));
    const grid::CellIndex b = g.cell_at(o.pose.translation() + Eigen::Vector2d(r, r));
    const double half_diagonal = 0.5 * std::numbers::sqrt2 * g.resolution;
    for (int y = std::max(a.y, 0); y <= std::min(b.y, g.height - 1); ++y) {
      for (int x = std::max(a.x, 0); x <= std::min(b.x, g.width - 1); ++x) {
        if (o.footprint_distance(g.center({x, y})) <= half_diagonal) f(g.linear({x, y}));
      }
    }
  };
  for (const SimObject& o : objects_) for_cells(o, [&](std::size_t i) { ++counts[i + 1]; });
  for (std::size_t i = 1; i < counts.size(); ++i) counts[i] += counts[i - 1];
  object_offsets_ = counts;
  object_ids_.assign(counts.back(), 0);
  std::vector<std::uint32_t> fill(counts.begin(), counts.end() - 1);
  for (std::uint32_t id = 0; id < objects_.size(); ++id) {
    for_cells(objects_[id], [&](std::size_t i) { object_ids_[fill[i]++] = id; });
  }
  for (std::size_t i = 0; i < g.cell_count(); ++i) {
    if (object_offsets_[i + 1] != object_offsets_[i]) cell_flags_[i] |= kObjectFlag;
  }
  coarse_.origin = g.origin;
  coarse_.resolution = g.resolution * kCoarseFactor;
  coarse_.width = (g.width + kCoarseFactor - 1) / kCoarseFactor;
  coarse_.height = (g.height + kCoarseFactor - 1) / kCoarseFactor;
  coarse_flags_.assign(coarse_.cell_count(), 0);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      coarse_flags_[coarse_.linear({x / kCoarseFactor, y / kCoarseFactor})] |=
          cell_flags_[g.linear({x, y})];
    }
  }
  // Coarse cells that reach beyond the map hold solid (outside) cells.
  for (int cy = 0; cy < coarse_.height; ++cy) {
    for (int cx = 0; cx < coarse_.width; ++cx) {
      if ((cx + 1) * kCoarseFactor > g.width || (cy + 1) * kCoarseFactor > g.height) {
        coarse_flags_[coarse_.linear({cx, cy})] |= kSolidFlag;
      }
    }
  }
}

RayHit World::cast(const Eigen::Vector2d& origin, const Eigen::Vector2d& direction,
                   double max_range, double height) const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  RayHit hit = trace(origin, direction, max_range, [&](int id) {
    const SimObject& o = objects_[static_cast<std::size_t>(id)];
    if (height < o.z || height > o.top()) return kInf;
    const auto f = o.intersect(origin, direction);
    return f ? std::max(f->enter, 0.0) : kInf;
  });
  if (hit.object >= 0) {
    const auto f = objects_[static_cast<std::size_t>(hit.object)].intersect(origin, direction);
    hit.normal = f && f->enter >= 0.0 ? f->normal : Eigen::Vector2d(-direction);
  }
  return hit;
}

std::optional<int> World::disc_contact(const Eigen::Vector2d& centre, double radius,
                                       double body_height) const {
  const grid::GridGeometry& g = map_.geometry;
  const grid::CellIndex a = g.cell_at(centre - Eigen::Vector2d(radius, radius));
  const grid::CellIndex b = g.cell_at(centre + Eigen::Vector2d(radius, radius));
  const double half = 0.5 * g.resolution;
  const double r2 = radius * radius;
  for (int y = a.y; y <= b.y; ++y) {
    for (int x = a.x; x <= b.x; ++x) {
      const grid::CellIndex c{x, y};
      const Eigen::Vector2d m = g.center(c);
      const double dx = std::max(std::abs(centre.x() - m.x()) - half, 0.0);
      const double dy = std::max(std::abs(centre.y() - m.y()) - half, 0.0);
      if (dx * dx + dy * dy >= r2) continue;
      if (solid(c)) return -1;
      int hit = -1;
      for_each_object_in(c, [&](std::uint32_t id) {
        const SimObject& o = objects_[id];
        if (hit < 0 && o.z < body_height && o.footprint_distance(centre) < radius) {
          hit = static_cast<int>(id);
        }
      });
      if (hit >= 0) return hit;
    }
  }
  return std::nullopt;
}

SimResult<Pose2> World::choose_start(double clearance, std::uint64_t seed) const {
  const grid::GridGeometry& g = map_.geometry;
  cv::Mat free_mask(g.height, g.width, CV_8UC1);
  for (int y = 0; y < g.height; ++y) {
    auto* row = free_mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < g.width; ++x) row[x] = solid({x, y}) ? 0 : 255;
  }
  for (const SimObject& o : objects_) {
    const double r = o.bounding_radius();
    const grid::CellIndex a = g.cell_at(o.pose.translation() - Eigen::Vector2d(r, r));
    const grid::CellIndex b = g.cell_at(o.pose.translation() + Eigen::Vector2d(r, r));
    for (int y = std::max(a.y, 0); y <= std::min(b.y, g.height - 1); ++y) {
      for (int x = std::max(a.x, 0); x <= std::min(b.x, g.width - 1); ++x) {
        if (o.footprint_distance(g.center({x, y})) <= 0.5 * g.resolution) {
          free_mask.at<std::uint8_t>(y, x) = 0;
        }
      }
    }
  }
  // Cells on the map border count as next to a wall (outside is solid).
  cv::Mat padded;
  cv::copyMakeBorder(free_mask, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat distance;
  cv::distanceTransform(padded, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  cv::Mat fits(g.height, g.width, CV_8UC1);
  for (int y = 0; y < g.height; ++y) {
    const float* d = distance.ptr<float>(y + 1) + 1;
    auto* out = fits.ptr<std::uint8_t>(y);
    // Distance from this cell's centre to the nearest wall cell's edge.
    for (int x = 0; x < g.width; ++x) out[x] = (d[x] - 0.5) * g.resolution >= clearance ? 1 : 0;
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(fits, labels, stats, centroids, 8, CV_32S);
  int best = 0, best_area = 0;
  for (int label = 1; label < n; ++label) {
    const int area = stats.at<int>(label, cv::CC_STAT_AREA);
    if (area > best_area) {
      best = label;
      best_area = area;
    }
  }
  if (best == 0) {
    return fail(SimError::kNoFreeSpace,
                "world '{}': no free cell with {:.2f} m clearance to start the robot from",
                properties_.name, clearance);
  }
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> pick(0, best_area - 1);
  std::uniform_real_distribution<double> yaw(-std::numbers::pi, std::numbers::pi);
  int k = pick(rng);
  const double start_yaw = yaw(rng);
  for (int y = 0; y < g.height; ++y) {
    const int* row = labels.ptr<int>(y);
    for (int x = 0; x < g.width; ++x) {
      if (row[x] == best && k-- == 0) {
        const Eigen::Vector2d c = g.center({x, y});
        return Pose2{c.x(), c.y(), start_yaw};
      }
    }
  }
  return fail(SimError::kNoFreeSpace, "world '{}': start cell lookup failed", properties_.name);
}

}  // namespace vantage::sim
