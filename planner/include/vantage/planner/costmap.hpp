#pragma once
// A navigation costmap from the flattened occupancy grid, in the costmap_2d convention: 254
// lethal (an obstacle), 253 inscribed (the robot's centre there would touch an obstacle), 0..252
// decaying with the distance to the nearest obstacle out to the inflation radius, 0 beyond.

#include <cstdint>
#include <vector>

#include <vantage/base/options_fwd.hpp>
#include <vantage/grid/occupancy_grid.hpp>
#include <vantage/planner/planner_error.hpp>

namespace vantage::planner {

inline constexpr std::uint8_t kLethalCost = 254;
inline constexpr std::uint8_t kInscribedCost = 253;
inline constexpr std::uint8_t kMaxFreeCost = 252;

enum class UnknownSpace {
  kObstacle,  ///< unknown cells are lethal (never plan through the unseen)
  kFree,      ///< unknown cells are free (optimistic planning)
};

struct CostmapOptions {
  int free_threshold = 25;      ///< 0 <= value <= this: free
  int occupied_threshold = 65;  ///< value >= this: obstacle; in between and -1: unknown
  UnknownSpace unknown = UnknownSpace::kObstacle;
  double robot_radius = 0.2;       ///< metres
  double inflation_radius = 0.55;  ///< metres; costs fall to 0 here
  double cost_scaling = 5.0;       ///< 1/m; cost = 252 exp(-scaling (d - robot_radius))

  /// The cost of a cell `distance` metres from the nearest obstacle (0 = on it).
  std::uint8_t cost_at(double distance) const;

  /// Every option but `unknown` (the navigator exposes it as the flag unknown_is_obstacle).
  static const options::Schema<CostmapOptions>& schema();
  PlannerResult<void> validate() const;
};

struct Costmap {
  grid::GridGeometry geometry;
  std::vector<std::uint8_t> cost;  ///< one per cell, row-major

  std::uint8_t at(grid::CellIndex c) const { return cost[geometry.linear(c)]; }
  /// Inside the grid and the robot's centre may be there.
  bool passable(grid::CellIndex c) const {
    return geometry.contains(c) && cost[geometry.linear(c)] < kInscribedCost;
  }
};

class CostmapBuilder {
 public:
  static PlannerResult<CostmapBuilder> create(const CostmapOptions& options);
  const CostmapOptions& options() const { return options_; }
  Costmap build(const grid::OccupancyGrid& map) const;

 private:
  explicit CostmapBuilder(const CostmapOptions& options) : options_(options) {}
  CostmapOptions options_;
};

}  // namespace vantage::planner
