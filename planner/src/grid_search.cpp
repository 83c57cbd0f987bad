#include <cmath>
#include <limits>
#include <numbers>
#include <queue>

#include <vantage/planner/grid_search.hpp>

#include "check.hpp"

namespace vantage::planner {

std::vector<float> path_lengths(const grid::GridGeometry& geometry,
                                std::span<const std::uint8_t> passable, grid::CellIndex start,
                                std::span<const grid::CellIndex> targets) {
  detail::check(passable.size() == geometry.cell_count(), "path_lengths: one value per cell");
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const std::size_t n = geometry.cell_count();
  std::vector<float> dist(n, kInf);
  if (!geometry.contains(start)) return dist;
  std::vector<std::uint8_t> settled(n, 0);
  std::vector<std::uint8_t> wanted;
  std::size_t remaining = 0;
  if (!targets.empty()) {
    wanted.assign(n, 0);
    for (const grid::CellIndex& t : targets) {
      if (geometry.contains(t) && wanted[geometry.linear(t)] == 0) {
        wanted[geometry.linear(t)] = 1;
        ++remaining;
      }
    }
  }
  using Entry = std::pair<float, std::int32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  const auto s = static_cast<std::int32_t>(geometry.linear(start));
  dist[static_cast<std::size_t>(s)] = 0.0f;
  open.push({0.0f, s});
  const int w = geometry.width, h = geometry.height;
  const auto step = static_cast<float>(geometry.resolution);
  const auto diagonal = static_cast<float>(geometry.resolution * std::numbers::sqrt2);
  const auto free_at = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < w && y < h &&
           passable[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                    static_cast<std::size_t>(x)] != 0;
  };
  while (!open.empty()) {
    const auto [d, i] = open.top();
    open.pop();
    const auto ui = static_cast<std::size_t>(i);
    if (settled[ui] != 0) continue;
    settled[ui] = 1;
    if (!wanted.empty() && wanted[ui] != 0 && --remaining == 0) break;
    const int x = i % w, y = i / w;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const int nx = x + dx, ny = y + dy;
        if (!free_at(nx, ny)) continue;
        if (dx != 0 && dy != 0 && (!free_at(x + dx, y) || !free_at(x, y + dy))) continue;
        const std::size_t j = static_cast<std::size_t>(ny) * static_cast<std::size_t>(w) +
                              static_cast<std::size_t>(nx);
        const float nd = d + ((dx != 0 && dy != 0) ? diagonal : step);
        if (nd < dist[j]) {
          dist[j] = nd;
          open.push({nd, static_cast<std::int32_t>(j)});
        }
      }
    }
  }
  if (!wanted.empty()) {
    for (std::size_t i = 0; i < n; ++i) {
      if (settled[i] == 0) dist[i] = kInf;
    }
  }
  return dist;
}

}  // namespace vantage::planner
