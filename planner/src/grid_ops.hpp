#pragma once
// Small grid searches shared by the planners (private to the library).

#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include <vantage/grid/grid_geometry.hpp>

namespace vantage::planner::detail {

/// Breadth-first search (8-connected) from `start` (grid cell; the images are padded by one cell,
/// so grid cell (x, y) is pixel (x + 1, y + 1)) through pixels where `passable` is non-zero, up
/// to `max_steps` steps; returns the first cell reached where `target` is non-zero. The start
/// cell itself needs not be passable.
inline std::optional<grid::CellIndex> nearest_where(const cv::Mat& passable, const cv::Mat& target,
                                                    grid::CellIndex start, double max_steps) {
  const int w = passable.cols, h = passable.rows;
  const int sx = start.x + 1, sy = start.y + 1;
  if (sx < 1 || sy < 1 || sx > w - 2 || sy > h - 2) return std::nullopt;
  if (target.at<std::uint8_t>(sy, sx) != 0) return start;
  const int limit = static_cast<int>(max_steps);
  std::vector<std::int32_t> depth(static_cast<std::size_t>(w) * h, -1);
  std::vector<std::int32_t> queue;
  queue.push_back(sy * w + sx);
  depth[static_cast<std::size_t>(sy * w + sx)] = 0;
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::int32_t i = queue[head];
    const std::int32_t d = depth[static_cast<std::size_t>(i)];
    if (d >= limit) continue;
    const int x = i % w, y = i / w;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = x + dx, ny = y + dy;
        if ((dx == 0 && dy == 0) || nx < 1 || ny < 1 || nx > w - 2 || ny > h - 2) continue;
        const std::int32_t j = ny * w + nx;
        if (depth[static_cast<std::size_t>(j)] >= 0) continue;
        if (target.at<std::uint8_t>(ny, nx) != 0) return grid::CellIndex{nx - 1, ny - 1};
        if (passable.at<std::uint8_t>(ny, nx) == 0) continue;
        depth[static_cast<std::size_t>(j)] = d + 1;
        queue.push_back(j);
      }
    }
  }
  return std::nullopt;
}

/// The 8-connected component of non-zero pixels of `mask` containing `seed` (pixel
/// coordinates), as a row-major 0/1 image of the same size.
inline std::vector<std::uint8_t> flood_fill_8(const cv::Mat& mask, cv::Point seed) {
  const int w = mask.cols, h = mask.rows;
  std::vector<std::uint8_t> out(static_cast<std::size_t>(w) * h, 0);
  if (seed.x < 0 || seed.y < 0 || seed.x >= w || seed.y >= h ||
      mask.at<std::uint8_t>(seed.y, seed.x) == 0) {
    return out;
  }
  std::vector<std::int32_t> stack{seed.y * w + seed.x};
  out[static_cast<std::size_t>(stack.back())] = 1;
  while (!stack.empty()) {
    const std::int32_t i = stack.back();
    stack.pop_back();
    const int x = i % w, y = i / w;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = x + dx, ny = y + dy;
        if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
        const std::int32_t j = ny * w + nx;
        if (out[static_cast<std::size_t>(j)] != 0 || mask.at<std::uint8_t>(ny, nx) == 0) continue;
        out[static_cast<std::size_t>(j)] = 1;
        stack.push_back(j);
      }
    }
  }
  return out;
}

}  // namespace vantage::planner::detail
