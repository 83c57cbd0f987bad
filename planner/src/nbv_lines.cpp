#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <vantage/base/options.hpp>
#include <vantage/grid/line_iterator.hpp>
#include <vantage/planner/grid_search.hpp>
#include <vantage/planner/nbv_lines.hpp>

#include "grid_ops.hpp"

namespace vantage::planner {

double nbv_score(double gain, double distance, double turn, double c1, double c2) {
  return gain * std::exp(-c1 * distance) * std::exp(-c2 * std::abs(turn));
}

const options::Schema<SampledViewOptions>& SampledViewOptions::schema() {
  static const options::Schema<SampledViewOptions> s = [] {
    options::Schema<SampledViewOptions> o;
    o.add("free_threshold", &SampledViewOptions::free_threshold, {0, 100}, "%",
          "Map values 0..this are free")
        .add("occupied_threshold", &SampledViewOptions::occupied_threshold, {0, 100}, "%",
             "Map values this..100 are occupied")
        .add("clearance", &SampledViewOptions::clearance, {0.0, 10.0}, "m",
             "Candidates keep this far from non-free cells")
        .add("samples", &SampledViewOptions::samples, {1, 1000000}, "",
             "Candidate viewpoints per planning step")
        .add("seed", &SampledViewOptions::seed, {0, std::numeric_limits<std::int64_t>::max()}, "",
             "Seed of the candidate sampler")
        .add("headings", &SampledViewOptions::headings, {1, 360}, "",
             "Headings tried per candidate")
        .add("c1", &SampledViewOptions::c1, {0.0, 100.0}, "1/m", "Weight of the distance in S(p)")
        .add("c2", &SampledViewOptions::c2, {0.0, 100.0}, "1/rad", "Weight of the turn in S(p)")
        .add("min_gain", &SampledViewOptions::min_gain, {0.0, 1e6}, "gain units",
             "A view below this gain is not worth taking");
    return o;
  }();
  return s;
}

PlannerResult<void> SampledViewOptions::validate() const {
  if (auto e = schema().check_fields(*this))
    return fail(PlannerError::kInvalidOptions, "nbv.{}", *e);
  if (free_threshold >= occupied_threshold) {
    return fail(PlannerError::kInvalidOptions,
                "nbv: need 0 <= free_threshold < occupied_threshold <= 100, got {} and {}",
                free_threshold, occupied_threshold);
  }
  return exclusion.validate();
}

const options::Schema<AssumedLinesOptions>& AssumedLinesOptions::schema() {
  static const options::Schema<AssumedLinesOptions> s = [] {
    options::Schema<AssumedLinesOptions> o;
    o.add("free_threshold", &AssumedLinesOptions::free_threshold, {0, 100}, "%",
          "Map values 0..this are free")
        .add("occupied_threshold", &AssumedLinesOptions::occupied_threshold, {0, 100}, "%",
             "Map values this..100 are occupied")
        .add("hough_votes", &AssumedLinesOptions::hough_votes, {1, 100000}, "",
             "Accumulator threshold of the Hough transform")
        .add("min_line_length", &AssumedLinesOptions::min_line_length, {0.01, 100.0}, "m",
             "Shorter Hough lines are dropped")
        .add("max_line_gap", &AssumedLinesOptions::max_line_gap, {0.0, 100.0}, "m",
             "Missing cells bridged inside one line")
        .add("min_gap", &AssumedLinesOptions::min_gap, {0.0, 100.0}, "m",
             "Shorter assumed lines are not gaps")
        .add("only_open_gaps", &AssumedLinesOptions::only_open_gaps,
             "Count only gaps that open onto unknown space")
        .add("sensor_range", &AssumedLinesOptions::sensor_range, {0.1, 100.0}, "m",
             "Distance a view sees")
        .add("fov", &AssumedLinesOptions::fov,
             {.min = 0.0, .max = 2.0 * std::numbers::pi + 1e-9, .min_exclusive = true}, "rad",
             "Field of view of a view (2 pi = a panorama)");
    return o;
  }();
  return s;
}

PlannerResult<void> AssumedLinesOptions::validate() const {
  if (auto e = schema().check_fields(*this)) {
    return fail(PlannerError::kInvalidOptions, "nbv_lines.{}", *e);
  }
  if (free_threshold >= occupied_threshold) {
    return fail(PlannerError::kInvalidOptions,
                "nbv_lines: need 0 <= free_threshold < occupied_threshold <= 100, got {} and {}",
                free_threshold, occupied_threshold);
  }
  return {};
}

std::vector<LineSegment> extract_lines(const grid::OccupancyGrid& map,
                                       const AssumedLinesOptions& options) {
  const grid::GridGeometry& g = map.geometry;
  std::vector<LineSegment> out;
  if (g.width <= 0 || g.height <= 0) return out;
  // Surface cells: occupied with a free 4-neighbour (what a scan of the slice would return;
  // the inside of thick obstacles holds no lines).
  const auto is_free = [&](grid::CellIndex c) {
    const int v = map.value_or(c, grid::kUnknown);
    return v >= 0 && v <= options.free_threshold;
  };
  cv::Mat occupied(g.height, g.width, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < g.height; ++y) {
    auto* row = occupied.ptr<std::uint8_t>(y);
    for (int x = 0; x < g.width; ++x) {
      const bool surface = map.at({x, y}) >= options.occupied_threshold &&
                           (is_free({x + 1, y}) || is_free({x - 1, y}) || is_free({x, y + 1}) ||
                            is_free({x, y - 1}));
      row[x] = surface ? 255 : 0;
    }
  }
  std::vector<cv::Vec4i> found;
  cv::HoughLinesP(occupied, found, 1.0, std::numbers::pi / 180.0, options.hough_votes,
                  options.min_line_length / g.resolution, options.max_line_gap / g.resolution);
  for (const cv::Vec4i& l : found) {
    out.push_back({g.center({l[0], l[1]}), g.center({l[2], l[3]})});
  }
  return out;
}

std::vector<LineSegment> assumed_lines(std::span<const LineSegment> lines,
                                       const Eigen::Vector2d& viewpoint, double min_gap) {
  struct End {
    Eigen::Vector2d p;
    double angle;
    std::size_t line;
  };
  std::vector<End> ends;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    for (const Eigen::Vector2d& p : {lines[i].a, lines[i].b}) {
      const Eigen::Vector2d d = p - viewpoint;
      ends.push_back({p, std::atan2(d.y(), d.x()), i});
    }
  }
  std::stable_sort(ends.begin(), ends.end(),
                   [](const End& a, const End& b) { return a.angle < b.angle; });
  std::vector<LineSegment> out;
  const std::size_t n = ends.size();
  if (n < 2) return out;
  const std::size_t pairs = n == 2 ? 1 : n;  // with two end points the cycle has one pair
  for (std::size_t k = 0; k < pairs; ++k) {
    const End& a = ends[k];
    const End& b = ends[(k + 1) % n];
    if (a.line == b.line || (a.p - b.p).norm() < min_gap) continue;
    out.push_back({a.p, b.p});
  }
  return out;
}

PlannerResult<std::unique_ptr<AssumedLinesGain>> AssumedLinesGain::create(
    const AssumedLinesOptions& options) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  return std::unique_ptr<AssumedLinesGain>(new AssumedLinesGain(options));
}

PlannerResult<void> AssumedLinesGain::prepare(const PlanningRequest& request) {
  if (auto ok = check_request(request, false); !ok) return ok;
  map_ = request.map;
  const grid::GridGeometry& g = map_->geometry;
  lines_ = extract_lines(*map_, options_);
  assumed_ = assumed_lines(lines_, request.robot.translation(), options_.min_gap);
  points_.clear();
  for (const LineSegment& l : assumed_) {
    const int count = std::max(1, static_cast<int>(std::lround(l.length() / g.resolution)));
    for (int k = 0; k < count; ++k) {
      const Eigen::Vector2d p = l.a + (l.b - l.a) * ((k + 0.5) / count);
      const grid::CellIndex c = g.cell_at(p);
      if (map_->value_or(c, grid::kUnknown) >= options_.occupied_threshold) continue;
      points_.push_back(p);
    }
  }
  point_length_ = g.resolution;
  return {};
}

std::vector<std::pair<std::string, double>> AssumedLinesGain::metrics() const {
  return {{"lines", static_cast<double>(lines_.size())},
          {"assumed_lines", static_cast<double>(assumed_.size())},
          {"gap_points", static_cast<double>(points_.size())}};
}

double AssumedLinesGain::gain(const Eigen::Vector2d& position, double yaw) const {
  if (map_ == nullptr) return 0.0;
  const grid::GridGeometry& g = map_->geometry;
  const bool panorama = options_.fov >= 2.0 * std::numbers::pi - 1e-9;
  double visible = 0.0;
  for (const Eigen::Vector2d& p : points_) {
    const Eigen::Vector2d d = p - position;
    const double range = d.norm();
    if (range > options_.sensor_range) continue;
    if (!panorama && std::abs(angle_diff(std::atan2(d.y(), d.x()), yaw)) > 0.5 * options_.fov) {
      continue;
    }
    if (range < 1e-9) continue;
    // Line of sight to the gap point, then (only_open_gaps) on through it to unknown space.
    const grid::CellIndex target = g.cell_at(p);
    const Eigen::Vector2d end =
        options_.only_open_gaps ? position + d * (options_.sensor_range / range) : p;
    bool past = false, counts = !options_.only_open_gaps;
    for (const grid::LineStep& s : grid::GridLine(g, position, end)) {
      if (s.cell == target) {
        past = true;
        if (!options_.only_open_gaps) break;
        continue;
      }
      const int v = map_->value_or(s.cell, grid::kUnknown);
      if (v >= options_.occupied_threshold) {
        counts = false;
        break;
      }
      if (past && (v < 0 || v > options_.free_threshold)) {
        counts = true;
        break;
      }
    }
    if (counts) visible += point_length_;
  }
  return visible;
}

PlannerResult<std::unique_ptr<SampledViewSelector>> SampledViewSelector::create(
    std::string name, const SampledViewOptions& options, std::vector<WeightedGain> gains) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  if (gains.empty()) {
    return fail(PlannerError::kInvalidOptions, "{}: a sampled-view planner needs a gain", name);
  }
  for (const WeightedGain& g : gains) {
    if (!g.gain || !(g.weight >= 0.0) || !std::isfinite(g.weight)) {
      return fail(PlannerError::kInvalidOptions, "{}: every gain needs an object and a weight >= 0",
                  name);
    }
  }
  return std::unique_ptr<SampledViewSelector>(
      new SampledViewSelector(std::move(name), options, std::move(gains)));
}

PlannerResult<GoalDecision> SampledViewSelector::select(const PlanningRequest& request) {
  if (auto ok = check_request(request, false); !ok) return std::unexpected(ok.error());
  const grid::OccupancyGrid& map = *request.map;
  const grid::GridGeometry& g = map.geometry;
  const Eigen::Vector2d robot = request.robot.translation();

  // Reachable free space with clearance.
  const int pw = g.width + 2, ph = g.height + 2;
  cv::Mat free_mask(ph, pw, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < g.height; ++y) {
    auto* row = free_mask.ptr<std::uint8_t>(y + 1) + 1;
    for (int x = 0; x < g.width; ++x) {
      const int v = map.at({x, y});
      row[x] = (v >= 0 && v <= options_.free_threshold) ? 255 : 0;
    }
  }
  cv::Mat cleared = free_mask;
  const int r = static_cast<int>(std::lround(options_.clearance / g.resolution));
  if (r > 0) {
    cv::erode(free_mask, cleared,
              cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)),
              cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  }
  const auto start =
      detail::nearest_where(free_mask, cleared, g.cell_at(robot), 1.0 / g.resolution);
  if (!start) {
    GoalDecision d = finish_decision(name_, {}, options_.min_gain);
    d.outcome = SelectionOutcome::kNoFreeSpace;
    d.reason = "the robot is not in or near free space with clearance";
    return d;
  }
  const std::vector<std::uint8_t> padded =
      detail::flood_fill_8(cleared, {start->x + 1, start->y + 1});
  std::vector<std::uint8_t> region(g.cell_count(), 0);
  std::vector<grid::CellIndex> cells;
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      if (padded[static_cast<std::size_t>(y + 1) * pw + static_cast<std::size_t>(x + 1)] != 0) {
        region[g.linear({x, y})] = 1;
        cells.push_back({x, y});
      }
    }
  }

  std::mt19937_64 rng(options_.seed);
  std::uniform_int_distribution<std::size_t> pick(0, cells.size() - 1);
  std::vector<grid::CellIndex> samples;
  for (int i = 0; i < options_.samples; ++i) samples.push_back(cells[pick(rng)]);
  const std::vector<float> travel = path_lengths(g, region, *start, samples);

  for (WeightedGain& wg : gains_) {
    if (auto ok = wg.gain->prepare(request); !ok) return std::unexpected(ok.error());
  }
  std::vector<Candidate> candidates;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    Candidate best;
    best.score = -1.0;
    const Eigen::Vector2d p = g.center(samples[i]);
    const Eigen::Vector2d to = p - robot;
    for (int h = 0; h < options_.headings; ++h) {
      const double yaw =
          options_.headings == 1
              ? (to.squaredNorm() > 0.0 ? std::atan2(to.y(), to.x()) : request.robot.yaw)
              : normalize_angle(2.0 * std::numbers::pi * h / options_.headings);
      double v = 0.0;
      for (const WeightedGain& wg : gains_) v += wg.weight * wg.gain->gain(p, yaw);
      const double s =
          nbv_score(v, to.norm(), angle_diff(yaw, request.robot.yaw), options_.c1, options_.c2);
      if (s > best.score) {
        best.yaw = yaw;
        best.gain = v;
        best.score = s;
      }
    }
    best.position = p;
    best.travel = travel[g.linear(samples[i])];
    best.group = static_cast<int>(i);
    best.status = exclusion_status(request, p, options_.exclusion);
    if (best.status == CandidateStatus::kEligible && !std::isfinite(best.travel)) {
      best.status = CandidateStatus::kUnreachable;
    }
    candidates.push_back(best);
  }
  GoalDecision d = finish_decision(name_, std::move(candidates), options_.min_gain);
  d.metrics = {{"samples", static_cast<double>(samples.size())},
               {"reachable_cells", static_cast<double>(cells.size())}};
  for (const WeightedGain& wg : gains_) {
    for (auto& [key, value] : wg.gain->metrics()) {
      d.metrics.emplace_back(std::string(wg.gain->name()) + "." + key, value);
    }
  }
  return d;
}

}  // namespace vantage::planner
