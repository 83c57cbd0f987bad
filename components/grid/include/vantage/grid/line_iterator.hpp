#pragma once
// The one ray-traversal primitive of the project: every cell a segment passes through, in order,
// by exact grid traversal (Amanatides & Woo, 1987). The mapper, the simulator's raycaster,
// frontier search and CSQMI all walk rays with it.
//
//   for (const auto& step : GridLine(geometry, from, to)) { use(step.cell, step.enter, step.exit); }
//
// Cells outside the grid are visited too (their indices may be negative); callers decide.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iterator>
#include <limits>
#include <optional>

#include <vantage/grid/grid_geometry.hpp>

namespace vantage::grid {

/// One cell along a line: where the segment enters and leaves it, metres from its start.
struct LineStep {
  CellIndex cell;
  double enter = 0.0;
  double exit = 0.0;
};

class GridLine {
 public:
  class Iterator;
  struct Sentinel {};

  /// The segment from `from` to `to` (metres, grid frame), both end cells included.
  GridLine(const GridGeometry& geometry, const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
    // Continuous cell coordinates.
    const Eigen::Vector2d u0 = (from - geometry.origin) / geometry.resolution;
    const Eigen::Vector2d u1 = (to - geometry.origin) / geometry.resolution;
    const Eigen::Vector2d du = u1 - u0;
    start_cell_ = {static_cast<int>(std::floor(u0.x())), static_cast<int>(std::floor(u0.y()))};
    end_cell_ = {static_cast<int>(std::floor(u1.x())), static_cast<int>(std::floor(u1.y()))};
    axis_setup(u0.x(), du.x(), start_cell_.x, step_x_, t_max_x_, t_delta_x_);
    axis_setup(u0.y(), du.y(), start_cell_.y, step_y_, t_max_y_, t_delta_y_);
    length_ = (to - from).norm();
    max_steps_ = std::abs(end_cell_.x - start_cell_.x) + std::abs(end_cell_.y - start_cell_.y) + 1;
  }

  Iterator begin() const;
  Sentinel end() const { return {}; }
  /// Length of the segment, metres.
  double length() const { return length_; }
  CellIndex start_cell() const { return start_cell_; }
  CellIndex end_cell() const { return end_cell_; }

 private:
  friend class Iterator;
  // Parameter (0..1 along the segment) of the first boundary on one axis, and per cell.
  static void axis_setup(double u0, double du, int cell, int& step, double& t_max,
                         double& t_delta) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    if (du > 0) {
      step = 1;
      t_delta = 1.0 / du;
      t_max = (cell + 1 - u0) / du;
    } else if (du < 0) {
      step = -1;
      t_delta = -1.0 / du;
      t_max = (cell - u0) / du;
    } else {
      step = 0;
      t_delta = kInf;
      t_max = kInf;
    }
  }

  CellIndex start_cell_{};
  CellIndex end_cell_{};
  int step_x_ = 0, step_y_ = 0;
  double t_max_x_ = 0, t_max_y_ = 0;
  double t_delta_x_ = 0, t_delta_y_ = 0;
  double length_ = 0;
  int max_steps_ = 0;
};

class GridLine::Iterator {
 public:
  using value_type = LineStep;
  using difference_type = std::ptrdiff_t;
  using iterator_category = std::input_iterator_tag;

  Iterator() = default;
  const LineStep& operator*() const { return step_; }
  const LineStep* operator->() const { return &step_; }
  bool operator==(Sentinel) const { return done_; }
  void operator++(int) { ++*this; }

  Iterator& operator++() {
    ++steps_;
    // The end cell is reached (or rounding would take the walk past it): traversal complete.
    if (step_.cell == line_->end_cell_ || steps_ >= line_->max_steps_) {
      done_ = true;
      return *this;
    }
    double t_enter;
    if (t_max_x_ < t_max_y_) {
      step_.cell.x += line_->step_x_;
      t_enter = t_max_x_;
      t_max_x_ += line_->t_delta_x_;
    } else {
      step_.cell.y += line_->step_y_;
      t_enter = t_max_y_;
      t_max_y_ += line_->t_delta_y_;
    }
    step_.enter = std::min(t_enter, 1.0) * line_->length_;
    set_exit();
    return *this;
  }

 private:
  friend class GridLine;
  explicit Iterator(const GridLine& line)
      : line_(&line), t_max_x_(line.t_max_x_), t_max_y_(line.t_max_y_), done_(false) {
    step_.cell = line.start_cell_;
    step_.enter = 0.0;
    set_exit();
  }
  void set_exit() { step_.exit = std::min({t_max_x_, t_max_y_, 1.0}) * line_->length_; }

  const GridLine* line_ = nullptr;
  LineStep step_{};
  double t_max_x_ = 0, t_max_y_ = 0;
  int steps_ = 0;
  bool done_ = true;
};

inline GridLine::Iterator GridLine::begin() const { return Iterator(*this); }

/// Casts a ray from `from` along the unit vector `direction` for at most `max_range` metres and
/// returns the distance (metres) at which it enters the first cell with `blocked(cell)` true,
/// or nothing when it travels `max_range` unobstructed.
template <typename Blocked>
std::optional<double> cast_ray(const GridGeometry& geometry, const Eigen::Vector2d& from,
                               const Eigen::Vector2d& direction, double max_range,
                               Blocked&& blocked) {
  for (const LineStep& step : GridLine(geometry, from, from + direction * max_range)) {
    if (blocked(step.cell)) return step.enter;
  }
  return std::nullopt;
}

}  // namespace vantage::grid
