#include <cmath>
#include <limits>

#include <vantage/base/options.hpp>
#include <vantage/planner/partition.hpp>

namespace vantage::planner {

const options::Schema<PartitionOptions>& PartitionOptions::schema() {
  static const options::Schema<PartitionOptions> s = [] {
    options::Schema<PartitionOptions> o;
    o.add("cut_radius", &PartitionOptions::cut_radius, {0.0, 10.0}, "m",
          "Skeleton cut at each capture point")
        .add("max_snap_distance", &PartitionOptions::max_snap_distance, {0.0, 100.0}, "m",
             "Captures farther from the skeleton do not cut it");
    return o;
  }();
  return s;
}

PlannerResult<void> PartitionOptions::validate() const {
  if (auto e = schema().check_fields(*this)) {
    return fail(PlannerError::kInvalidOptions, "partition.{}", *e);
  }
  return {};
}

SkeletonPartition partition_skeleton(const Skeleton& skeleton,
                                     std::span<const Eigen::Vector2d> captures,
                                     const PartitionOptions& options) {
  const grid::GridGeometry& g = skeleton.geometry;
  SkeletonPartition out;
  if (skeleton.cells.empty()) return out;
  std::vector<std::uint8_t> mask = skeleton.mask;

  for (const Eigen::Vector2d& capture : captures) {
    double best = std::numeric_limits<double>::infinity();
    grid::CellIndex snapped{};
    for (const grid::CellIndex& c : skeleton.cells) {
      const double d = (g.center(c) - capture).squaredNorm();
      if (d < best) {
        best = d;
        snapped = c;
      }
    }
    if (std::sqrt(best) > options.max_snap_distance) continue;
    out.cuts.push_back(snapped);
    const int r = static_cast<int>(std::ceil(options.cut_radius / g.resolution));
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) {
        const grid::CellIndex c{snapped.x + dx, snapped.y + dy};
        if (!g.contains(c)) continue;
        if (std::hypot(dx, dy) * g.resolution <= options.cut_radius || (dx == 0 && dy == 0)) {
          mask[g.linear(c)] = 0;
        }
      }
    }
  }

  const auto neighbour_count = [&](grid::CellIndex c) {
    int n = 0;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const grid::CellIndex q{c.x + dx, c.y + dy};
        if ((dx != 0 || dy != 0) && g.contains(q) && mask[g.linear(q)] != 0) ++n;
      }
    }
    return n;
  };
  // label: 0 = not skeleton / not yet labelled, 1 = seen in the component scan, 2 = ordered.
  std::vector<std::uint8_t> label(g.cell_count(), 0);
  std::vector<grid::CellIndex> component;
  for (const grid::CellIndex& seed : skeleton.cells) {
    if (mask[g.linear(seed)] == 0 || label[g.linear(seed)] != 0) continue;
    // Collect the component, then order it breadth-first from one of its ends.
    component.assign(1, seed);
    label[g.linear(seed)] = 1;
    for (std::size_t head = 0; head < component.size(); ++head) {
      const grid::CellIndex c = component[head];
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const grid::CellIndex q{c.x + dx, c.y + dy};
          if (!g.contains(q) || mask[g.linear(q)] == 0 || label[g.linear(q)] != 0) continue;
          label[g.linear(q)] = 1;
          component.push_back(q);
        }
      }
    }
    grid::CellIndex root = component.front();
    for (const grid::CellIndex& c : component) {
      if (neighbour_count(c) <= 1) {
        root = c;
        break;
      }
    }
    SkeletonSegment segment;
    segment.cells.reserve(component.size());
    segment.hops.reserve(component.size());
    segment.cells.push_back(root);
    segment.hops.push_back(0);
    label[g.linear(root)] = 2;
    for (std::size_t head = 0; head < segment.cells.size(); ++head) {
      const grid::CellIndex c = segment.cells[head];
      const int hop = segment.hops[head];
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const grid::CellIndex q{c.x + dx, c.y + dy};
          if (!g.contains(q) || mask[g.linear(q)] == 0 || label[g.linear(q)] != 1) continue;
          label[g.linear(q)] = 2;
          segment.cells.push_back(q);
          segment.hops.push_back(hop + 1);
        }
      }
    }
    out.segments.push_back(std::move(segment));
  }
  return out;
}

}  // namespace vantage::planner
