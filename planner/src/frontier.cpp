#include <cmath>
#include <limits>
#include <optional>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <vantage/base/options.hpp>
#include <vantage/planner/frontier.hpp>
#include <vantage/planner/grid_search.hpp>

#include "grid_ops.hpp"

namespace vantage::planner {

const options::Schema<FrontierOptions>& FrontierOptions::schema() {
  static const options::Schema<FrontierOptions> s = [] {
    options::Schema<FrontierOptions> o;
    o.add("free_threshold", &FrontierOptions::free_threshold, {0, 100}, "%",
          "Map values 0..this are free")
        .add("occupied_threshold", &FrontierOptions::occupied_threshold, {0, 100}, "%",
             "Map values this..100 are occupied")
        .add("obstacle_inflation", &FrontierOptions::obstacle_inflation, {0.0, 10.0}, "m",
             "Distance the frontier search keeps from occupied cells")
        .add("min_frontier_length", &FrontierOptions::min_frontier_length, {0.0, 1000.0}, "m",
             "Shorter frontiers are dropped");
    return o;
  }();
  return s;
}

PlannerResult<void> FrontierOptions::validate() const {
  if (auto e = schema().check_fields(*this))
    return fail(PlannerError::kInvalidOptions, "frontier.{}", *e);
  if (free_threshold >= occupied_threshold) {
    return fail(PlannerError::kInvalidOptions,
                "frontier: need 0 <= free_threshold < occupied_threshold <= 100, got {} and {}",
                free_threshold, occupied_threshold);
  }
  if (!(view_distance >= 0.0 && view_distance <= 20.0 && clearance >= 0.0 && clearance <= 5.0)) {
    return fail(PlannerError::kInvalidOptions,
                "frontier: view_distance must be in [0, 20] m and clearance in [0, 5] m, got {} "
                "and {}",
                view_distance, clearance);
  }
  return exclusion.validate();
}

namespace {

struct Classified {
  cv::Mat free;         ///< padded by one cell, 255 = free
  cv::Mat traversable;  ///< free and away from occupied cells
  cv::Mat unknown;      ///< unknown, including the padding
};

Classified classify(const grid::OccupancyGrid& map, const FrontierOptions& options) {
  const grid::GridGeometry& g = map.geometry;
  const int pw = g.width + 2, ph = g.height + 2;
  Classified c;
  c.free = cv::Mat(ph, pw, CV_8UC1, cv::Scalar(0));
  c.unknown = cv::Mat(ph, pw, CV_8UC1, cv::Scalar(255));
  cv::Mat occupied(ph, pw, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < g.height; ++y) {
    const std::int8_t* row = map.cells.data() + static_cast<std::size_t>(y) * g.width;
    auto* f = c.free.ptr<std::uint8_t>(y + 1) + 1;
    auto* u = c.unknown.ptr<std::uint8_t>(y + 1) + 1;
    auto* o = occupied.ptr<std::uint8_t>(y + 1) + 1;
    for (int x = 0; x < g.width; ++x) {
      const int v = row[x];
      const bool is_free = v >= 0 && v <= options.free_threshold;
      const bool is_occupied = v >= options.occupied_threshold;
      f[x] = is_free ? 255 : 0;
      o[x] = is_occupied ? 255 : 0;
      u[x] = (!is_free && !is_occupied) ? 255 : 0;
    }
  }
  const int r = static_cast<int>(std::lround(options.obstacle_inflation / g.resolution));
  cv::Mat inflated = occupied;
  if (r > 0) {
    cv::dilate(occupied, inflated,
               cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)));
  }
  c.traversable = c.free & ~inflated;
  c.traversable.row(0).setTo(0);
  c.traversable.row(ph - 1).setTo(0);
  c.traversable.col(0).setTo(0);
  c.traversable.col(pw - 1).setTo(0);
  return c;
}

bool is_frontier(const Classified& c, int px, int py) {
  if (c.free.at<std::uint8_t>(py, px) == 0) return false;
  return c.unknown.at<std::uint8_t>(py - 1, px) != 0 ||
         c.unknown.at<std::uint8_t>(py + 1, px) != 0 ||
         c.unknown.at<std::uint8_t>(py, px - 1) != 0 || c.unknown.at<std::uint8_t>(py, px + 1) != 0;
}

// State of each padded pixel during the search.
enum : std::uint8_t { kNone = 0, kReached = 1, kInFrontier = 2 };

struct Search {
  std::vector<Frontier> frontiers;
  std::vector<std::uint8_t> state;
  std::optional<grid::CellIndex> start;
};

Search wavefront(const grid::OccupancyGrid& map, const Classified& c,
                 const Eigen::Vector2d& start_position, const FrontierOptions& options) {
  const grid::GridGeometry& g = map.geometry;
  const int pw = g.width + 2, ph = g.height + 2;
  Search out;
  out.state.assign(static_cast<std::size_t>(pw) * ph, kNone);
  out.start = detail::nearest_where(c.free, c.traversable, g.cell_at(start_position),
                                    1.0 / g.resolution + options.obstacle_inflation / g.resolution);
  if (!out.start) return out;
  std::vector<std::uint8_t>& state = out.state;
  std::vector<std::int32_t> queue, inner;
  const std::int32_t s = (out.start->y + 1) * pw + (out.start->x + 1);
  queue.push_back(s);
  state[static_cast<std::size_t>(s)] |= kReached;
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::int32_t i = queue[head];
    const int x = i % pw, y = i / pw;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const int nx = x + dx, ny = y + dy;
        if (nx < 1 || ny < 1 || nx > pw - 2 || ny > ph - 2) continue;
        const std::int32_t j = ny * pw + nx;
        std::uint8_t& sj = state[static_cast<std::size_t>(j)];
        if ((sj & kInFrontier) == 0 && is_frontier(c, nx, ny)) {
          // Grow the whole frontier from here (8-connected over frontier cells).
          Frontier f;
          inner.assign(1, j);
          sj |= kInFrontier;
          for (std::size_t h = 0; h < inner.size(); ++h) {
            const int fx = inner[h] % pw, fy = inner[h] / pw;
            f.cells.push_back({fx - 1, fy - 1});
            for (int ey = -1; ey <= 1; ++ey) {
              for (int ex = -1; ex <= 1; ++ex) {
                const int qx = fx + ex, qy = fy + ey;
                if (qx < 1 || qy < 1 || qx > pw - 2 || qy > ph - 2) continue;
                std::uint8_t& sq = state[static_cast<std::size_t>(qy * pw + qx)];
                if ((sq & kInFrontier) != 0 || !is_frontier(c, qx, qy)) continue;
                sq |= kInFrontier;
                inner.push_back(qy * pw + qx);
              }
            }
          }
          f.length = static_cast<double>(f.cells.size()) * g.resolution;
          Eigen::Vector2d sum(0.0, 0.0);
          for (const grid::CellIndex& fc : f.cells) sum += g.center(fc);
          f.centroid = sum / static_cast<double>(f.cells.size());
          f.goal = {x - 1, y - 1};  // provisional: where the wavefront met it
          if (f.length >= options.min_frontier_length) out.frontiers.push_back(std::move(f));
        }
        if ((sj & kReached) == 0 && c.traversable.at<std::uint8_t>(ny, nx) != 0) {
          sj |= kReached;
          queue.push_back(j);
        }
      }
    }
  }
  // Goals: the reached cell nearest each centroid (the centroid of a curved frontier can lie in
  // unknown or occupied space), at least view_distance from it when such a cell is in reach.
  const int window = static_cast<int>(std::ceil((1.5 + options.view_distance) / g.resolution));
  const double min_d2 = options.view_distance * options.view_distance;
  // Pixels (padded grid) from each free cell to the nearest cell not known free.
  cv::Mat room;
  cv::distanceTransform(c.free, room, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  const auto clearance_px = static_cast<float>(options.clearance / g.resolution);
  for (Frontier& f : out.frontiers) {
    const grid::CellIndex cc = g.cell_at(f.centroid);
    double best = std::numeric_limits<double>::infinity();
    double best_near = std::numeric_limits<double>::infinity();
    std::optional<grid::CellIndex> near_goal;
    for (int dy = -window; dy <= window; ++dy) {
      for (int dx = -window; dx <= window; ++dx) {
        const grid::CellIndex q{cc.x + dx, cc.y + dy};
        if (!g.contains(q)) continue;
        if ((state[static_cast<std::size_t>((q.y + 1) * pw + q.x + 1)] & kReached) == 0) continue;
        if (room.at<float>(q.y + 1, q.x + 1) < clearance_px) continue;
        const double d = (g.center(q) - f.centroid).squaredNorm();
        if (d >= min_d2 && d < best) {
          best = d;
          f.goal = q;
        } else if (d < min_d2 && d < best_near) {
          best_near = d;
          near_goal = q;
        }
      }
    }
    if (!std::isfinite(best) && near_goal) f.goal = *near_goal;
  }
  return out;
}

}  // namespace

std::vector<Frontier> detect_frontiers(const grid::OccupancyGrid& map, const Eigen::Vector2d& start,
                                       const FrontierOptions& options) {
  if (map.geometry.width <= 0 || map.geometry.height <= 0) return {};
  return wavefront(map, classify(map, options), start, options).frontiers;
}

PlannerResult<std::unique_ptr<FrontierGoalSelector>> FrontierGoalSelector::create(
    const FrontierOptions& options) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  return std::unique_ptr<FrontierGoalSelector>(new FrontierGoalSelector(options));
}

PlannerResult<GoalDecision> FrontierGoalSelector::select(const PlanningRequest& request) {
  if (auto ok = check_request(request, false); !ok) return std::unexpected(ok.error());
  const grid::OccupancyGrid& map = *request.map;
  const grid::GridGeometry& g = map.geometry;
  const Eigen::Vector2d robot = request.robot.translation();
  const Classified c = classify(map, options_);
  const Search search = wavefront(map, c, robot, options_);
  if (!search.start) {
    GoalDecision d = finish_decision("frontier", {}, 0.0);
    d.outcome = SelectionOutcome::kNoFreeSpace;
    d.reason = "the robot is not in or near traversable free space";
    return d;
  }
  std::vector<grid::CellIndex> targets;
  for (const Frontier& f : search.frontiers) targets.push_back(f.goal);
  std::vector<std::uint8_t> passable(g.cell_count(), 0);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      passable[g.linear({x, y})] = c.traversable.at<std::uint8_t>(y + 1, x + 1) != 0 ? 1 : 0;
    }
  }
  const std::vector<float> travel = path_lengths(g, passable, *search.start, targets);
  std::vector<Candidate> candidates;
  std::size_t frontier_cells = 0;
  for (std::size_t i = 0; i < search.frontiers.size(); ++i) {
    const Frontier& f = search.frontiers[i];
    frontier_cells += f.cells.size();
    Candidate cand;
    cand.position = g.center(f.goal);
    const Eigen::Vector2d to = f.centroid - cand.position;
    cand.yaw = to.squaredNorm() > 0.0 ? std::atan2(to.y(), to.x()) : request.robot.yaw;
    cand.gain = f.length;
    cand.travel = travel[g.linear(f.goal)];
    cand.score = std::isfinite(cand.travel) ? -cand.travel : -std::numeric_limits<double>::max();
    cand.group = static_cast<int>(i);
    cand.status = exclusion_status(request, cand.position, options_.exclusion);
    if (cand.status == CandidateStatus::kEligible && !std::isfinite(cand.travel)) {
      cand.status = CandidateStatus::kUnreachable;
    }
    candidates.push_back(cand);
  }
  GoalDecision d = finish_decision("frontier", std::move(candidates), 0.0);
  if (d.outcome == SelectionOutcome::kNoCandidates) d.reason = "no frontier left: map complete";
  d.metrics = {{"frontiers", static_cast<double>(search.frontiers.size())},
               {"frontier_cells", static_cast<double>(frontier_cells)}};
  return d;
}

}  // namespace vantage::planner
