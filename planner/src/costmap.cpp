#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <vantage/base/options.hpp>
#include <vantage/planner/costmap.hpp>

namespace vantage::planner {

const options::Schema<CostmapOptions>& CostmapOptions::schema() {
  static const options::Schema<CostmapOptions> schema = [] {
    options::Schema<CostmapOptions> s;
    s.add("free_threshold", &CostmapOptions::free_threshold, {0, 100}, "%",
          "Map values 0..this are free")
        .add("occupied_threshold", &CostmapOptions::occupied_threshold, {0, 100}, "%",
             "Map values this..100 are obstacles")
        .add("robot_radius", &CostmapOptions::robot_radius, {0.0, 5.0}, "m",
             "Radius of the robot's disc")
        .add("inflation_radius", &CostmapOptions::inflation_radius, {0.0, 20.0}, "m",
             "Distance from an obstacle at which the inflation cost reaches 0")
        .add("cost_scaling", &CostmapOptions::cost_scaling, {0.0, 1000.0}, "1/m",
             "Decay of the inflation cost");
    return s;
  }();
  return schema;
}

PlannerResult<void> CostmapOptions::validate() const {
  if (auto e = schema().check_fields(*this)) {
    return fail(PlannerError::kInvalidOptions, "costmap.{}", *e);
  }
  if (free_threshold >= occupied_threshold) {
    return fail(PlannerError::kInvalidOptions,
                "costmap: need free_threshold < occupied_threshold, got {} and {}", free_threshold,
                occupied_threshold);
  }
  if (!(inflation_radius >= robot_radius)) {
    return fail(PlannerError::kInvalidOptions,
                "costmap.inflation_radius must be at least robot_radius ({} m), got {}",
                robot_radius, inflation_radius);
  }
  return {};
}

std::uint8_t CostmapOptions::cost_at(double distance) const {
  if (distance <= 0.0) return kLethalCost;
  if (distance <= robot_radius) return kInscribedCost;
  if (distance > inflation_radius) return 0;
  return static_cast<std::uint8_t>(
      std::lround(kMaxFreeCost * std::exp(-cost_scaling * (distance - robot_radius))));
}

PlannerResult<CostmapBuilder> CostmapBuilder::create(const CostmapOptions& options) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  return CostmapBuilder(options);
}

Costmap CostmapBuilder::build(const grid::OccupancyGrid& map) const {
  const grid::GridGeometry& g = map.geometry;
  Costmap out;
  out.geometry = g;
  out.cost.assign(g.cell_count(), 0);
  if (g.width <= 0 || g.height <= 0) return out;
  // Distance from every cell to the nearest obstacle cell (0 on obstacles).
  cv::Mat clear(g.height, g.width, CV_8UC1);
  bool any_obstacle = false;
  for (int y = 0; y < g.height; ++y) {
    auto* row = clear.ptr<std::uint8_t>(y);
    for (int x = 0; x < g.width; ++x) {
      const int v = map.at({x, y});
      const bool free = v >= 0 && v <= options_.free_threshold;
      const bool occupied = v >= options_.occupied_threshold;
      const bool obstacle = occupied || (!free && options_.unknown == UnknownSpace::kObstacle);
      row[x] = obstacle ? 0 : 255;
      any_obstacle = any_obstacle || obstacle;
    }
  }
  if (!any_obstacle) return out;
  cv::Mat distance;
  cv::distanceTransform(clear, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  for (int y = 0; y < g.height; ++y) {
    const float* row = distance.ptr<float>(y);
    for (int x = 0; x < g.width; ++x) {
      out.cost[g.linear({x, y})] = options_.cost_at(row[x] <= 0.0f ? 0.0 : row[x] * g.resolution);
    }
  }
  return out;
}

}  // namespace vantage::planner
