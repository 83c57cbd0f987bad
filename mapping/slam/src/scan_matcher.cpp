#include <algorithm>
#include <array>
#include <bit>
#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>

#include <vantage/grid/line_iterator.hpp>
#include <vantage/slam/scan_matcher.hpp>

#include "check.hpp"

namespace vantage::slam {
namespace {

constexpr double kNullLikelihood = -0.5;  // GMapping's log-likelihood of a beam matching nothing

// Reads cells through the tile of the previous read: neighbouring cells mostly share a tile.
class TileReader {
 public:
  explicit TileReader(const TileMap& map) : map_(map) {}
  bool occupied(int x, int y) {
    const TileMap::Tile* t = tile_of(x, y);
    return t && t->occupied(x & (TileMap::kTileSize - 1), y & (TileMap::kTileSize - 1));
  }
  const Cell& cell(int x, int y) {
    const TileMap::Tile* t = tile_of(x, y);
    return t ? t->cells[TileMap::local_index(x, y)] : TileMap::kUnknownCell;
  }
  /// The tile at tile coordinates (tx, ty), remembered for the next call.
  const TileMap::Tile* tile(int tx, int ty) {
    if (tx != tx_ || ty != ty_) {
      tx_ = tx;
      ty_ = ty;
      tile_ = map_.tile(tx, ty);
    }
    return tile_;
  }

 private:
  const TileMap::Tile* tile_of(int x, int y) {
    const int tx = x >> TileMap::kTileBits;
    const int ty = y >> TileMap::kTileBits;
    if (tx != tx_ || ty != ty_) {
      tx_ = tx;
      ty_ = ty;
      tile_ = map_.tile(tx, ty);
    }
    return tile_;
  }
  const TileMap& map_;
  int tx_ = INT_MIN;
  int ty_ = INT_MIN;
  const TileMap::Tile* tile_ = nullptr;
};

// floor() without the libm call (the baseline x86-64 target has no rounding instruction).
inline int floor_int(double v) {
  const int i = static_cast<int>(v);
  return i - (v < static_cast<double>(i) ? 1 : 0);
}

constexpr std::size_t kExpTableSize = 2048;

// mean * (1 / Cell::kMeanScale) for every int8 mean offset, indexed by the offset's byte.
struct MeanTable {
  std::array<double, 256> unit{};
  MeanTable() {
    constexpr double kMeanUnit = 1.0 / Cell::kMeanScale;
    for (int i = 0; i < 256; ++i) {
      unit[static_cast<std::size_t>(i)] = static_cast<std::int8_t>(i) * kMeanUnit;
    }
  }
  double operator[](std::int8_t mean) const { return unit[static_cast<std::uint8_t>(mean)]; }
};
const MeanTable kMeanOffset;

}  // namespace

PreparedScan prepare_scan(const PlanarScan& scan, const Pose2& laser_mount,
                          const PrepareOptions& options) {
  PreparedScan out;
  out.origin = {laser_mount.x, laser_mount.y};
  out.match.reserve(scan.ranges.size());
  out.rays.reserve(scan.ranges.size());
  const std::size_t stride = static_cast<std::size_t>(options.lskip) + 1;
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    if (std::isnan(r) || r <= 0.0 || r < scan.range_min || !(r <= options.max_range)) continue;
    const double phi = laser_mount.yaw + scan.angle(i);
    const Eigen::Vector2d dir(std::cos(phi), std::sin(phi));
    const double d = std::min(r, options.max_urange);
    out.rays.push_back({out.origin + d * dir, r < options.max_urange});
    if (r <= options.max_urange && i % stride == 0) {
      out.match.push_back({out.origin + r * dir});
    }
  }
  return out;
}

PreparedScan observed_part(const TileMap& map, const PreparedScan& scan, const Pose2& pose) {
  PreparedScan out;
  out.origin = scan.origin;
  out.match.reserve(scan.match.size());
  for (const PreparedScan::MatchBeam& beam : scan.match) {
    if (map.cell(map.cell_at(pose.transform(beam.end))).known()) out.match.push_back(beam);
  }
  return out;
}

ScanMatcher::ScanMatcher(const MatcherOptions& options) : options_(options) {
  // exp(-x) on the squared distances (in cells^2) a kernel search can return, for the score.
  const double max_d2 = 2.0 * (options.kernel_size + 1) * (options.kernel_size + 1) + 1.0;
  exp_step_ = max_d2 / (kExpTableSize - 1);
  const double gain = options.resolution * options.resolution / options.sigma;
  exp_table_.resize(kExpTableSize + 1);
  for (std::size_t i = 0; i <= kExpTableSize; ++i) {
    exp_table_[i] = std::exp(-gain * static_cast<double>(i) * exp_step_);
  }
}

inline double ScanMatcher::score_of(double d2_cells) const {
  const double t = d2_cells / exp_step_;
  const auto i = static_cast<std::size_t>(t);
  if (i >= kExpTableSize) return exp_table_[kExpTableSize];
  const double f = t - static_cast<double>(i);
  return exp_table_[i] + f * (exp_table_[i + 1] - exp_table_[i]);
}

template <bool kLikelihood, bool kScore>
ScanMatcher::Evaluation ScanMatcher::evaluate_impl(const TileMap& map, const PreparedScan& scan,
                                                   const Pose2& pose, double to_beat) const {
  constexpr int kBits = TileMap::kTileBits;
  constexpr int kMask = TileMap::kTileSize - 1;
  const double res = map.resolution();
  VANTAGE_SLAM_CHECK(std::abs(res - options_.resolution) <= 1e-9 * res,
                     "scan matcher built for another map resolution");
  const double inv = 1.0 / res;
  const double c = std::cos(pose.yaw) * inv;
  const double s = std::sin(pose.yaw) * inv;
  const double tx = (pose.x - map.origin().x()) * inv;
  const double ty = (pose.y - map.origin().y()) * inv;
  const double likelihood_gain = -res * res / options_.lsigma;
  const double no_hit = kNullLikelihood / options_.lsigma;
  const int k = options_.kernel_size;
  const unsigned kernel_mask = (1U << (2 * k + 1)) - 1U;

  TileReader reader(map);
  Evaluation e;
  const std::size_t beams = scan.match.size();
  for (std::size_t b = 0; b < beams; ++b) {
    // A beam adds at most 1 to the score: stop once the rest cannot lift it above to_beat.
    if constexpr (!kLikelihood) {
      if ((b & 15U) == 0 && e.score + static_cast<double>(beams - b) <= to_beat) return e;
    }
    const PreparedScan::MatchBeam& beam = scan.match[b];
    // End point in continuous cell coordinates.
    const double ux = c * beam.end.x() - s * beam.end.y() + tx;
    const double uy = s * beam.end.x() + c * beam.end.y() + ty;
    const int ix = floor_int(ux);
    const int iy = floor_int(uy);
    double best = std::numeric_limits<double>::infinity();
    // The same values as x + 0.5 + cell.mean_x * kMeanUnit, the product read from a table.
    const auto consider = [&](const Cell& cell, int x, int y) {
      const double mx = (x + 0.5) + kMeanOffset[cell.mean_x];
      const double my = (y + 0.5) + kMeanOffset[cell.mean_y];
      best = std::min(best, (ux - mx) * (ux - mx) + (uy - my) * (uy - my));
    };
    // Mostly the kernel lies inside one tile, where a kernel row's occupancy bits are read at
    // once.
    const int lx = ix & kMask;
    const int ly = iy & kMask;
    if (lx >= k && lx + k <= kMask && ly >= k && ly + k <= kMask) {
      if (const TileMap::Tile* tile = reader.tile(ix >> kBits, iy >> kBits)) {
        for (int dy = -k; dy <= k; ++dy) {
          unsigned bits =
              (static_cast<unsigned>(tile->occupied_rows[static_cast<std::size_t>(ly + dy)]) >>
               (lx - k)) &
              kernel_mask;
          while (bits) {
            const int dx = std::countr_zero(bits) - k;
            bits &= bits - 1U;
            consider(tile->cells[static_cast<std::size_t>(((ly + dy) << kBits) | (lx + dx))],
                     ix + dx, iy + dy);
          }
        }
      }
    } else {
      for (int dy = -k; dy <= k; ++dy) {
        for (int dx = -k; dx <= k; ++dx) {
          if (reader.occupied(ix + dx, iy + dy))
            consider(reader.cell(ix + dx, iy + dy), ix + dx, iy + dy);
        }
      }
    }
    const bool found = best < std::numeric_limits<double>::infinity();
    if constexpr (kScore) {
      if (found) {
        e.score += score_of(best);
        ++e.matched;
      }
    }
    if constexpr (kLikelihood) {
      e.log_likelihood += found ? likelihood_gain * best : no_hit;
    }
  }
  return e;
}

ScanMatcher::Evaluation ScanMatcher::evaluate(const TileMap& map, const PreparedScan& scan,
                                              const Pose2& pose) const {
  return evaluate_impl<true>(map, scan, pose, 0.0);
}

double ScanMatcher::log_likelihood(const TileMap& map, const PreparedScan& scan,
                                   const Pose2& pose) const {
  return evaluate_impl<true, false>(map, scan, pose, 0.0).log_likelihood;
}

double ScanMatcher::score(const TileMap& map, const PreparedScan& scan, const Pose2& pose) const {
  return evaluate_impl<false>(map, scan, pose, -1.0).score;
}

ScanMatcher::Match ScanMatcher::optimize(const TileMap& map, const PreparedScan& scan,
                                         const Pose2& start) const {
  Match m;
  Pose2 current = start;
  double current_score = score(map, scan, current);
  m.evaluations = 1;
  double best_score = -1.0;
  double ldelta = options_.lstep;
  double adelta = options_.astep;
  int refinement = 0;
  // The move that led to the current pose; its reverse returns to a pose known to score lower
  // at the same step size, so it is not evaluated again.
  int arrived_by = -1;
  do {
    if (best_score >= current_score) {
      ++refinement;
      ldelta *= 0.5;
      adelta *= 0.5;
      arrived_by = -1;
    }
    best_score = current_score;
    Pose2 best_local = current;
    int best_move = -1;
    const Pose2 moves[6] = {
        {current.x + ldelta, current.y, current.yaw},
        {current.x - ldelta, current.y, current.yaw},
        {current.x, current.y - ldelta, current.yaw},
        {current.x, current.y + ldelta, current.yaw},
        {current.x, current.y, normalize_angle(current.yaw + adelta)},
        {current.x, current.y, normalize_angle(current.yaw - adelta)},
    };
    for (int i = 0; i < 6; ++i) {
      if (arrived_by >= 0 && i == (arrived_by ^ 1)) continue;
      const double candidate_score = evaluate_impl<false>(map, scan, moves[i], current_score).score;
      ++m.evaluations;
      if (candidate_score > current_score) {
        current_score = candidate_score;
        best_local = moves[i];
        best_move = i;
      }
    }
    current = best_local;
    arrived_by = best_move;
  } while (current_score > best_score || refinement < options_.iterations);
  m.pose = current;
  m.score = best_score;
  return m;
}

void integrate_scan(TileMap& map, const PreparedScan& scan, const Pose2& pose) {
  if (scan.rays.empty()) return;
  const Eigen::Vector2d origin = pose.transform(scan.origin);
  const grid::CellIndex origin_cell = map.cell_at(origin);
  CellBox box{origin_cell, {origin_cell.x + 1, origin_cell.y + 1}};
  std::vector<Eigen::Vector2d> ends;
  ends.reserve(scan.rays.size());
  for (const PreparedScan::Ray& ray : scan.rays) {
    ends.push_back(pose.transform(ray.end));
    const grid::CellIndex c = map.cell_at(ends.back());
    box.min = {std::min(box.min.x, c.x), std::min(box.min.y, c.y)};
    box.max = {std::max(box.max.x, c.x + 1), std::max(box.max.y, c.y + 1)};
  }
  map.reserve(box);

  grid::GridGeometry geometry;
  geometry.origin = map.origin();
  geometry.resolution = map.resolution();
  TileMap::Writer writer(map);
  for (std::size_t i = 0; i < scan.rays.size(); ++i) {
    const grid::GridLine line(geometry, origin, ends[i]);
    const grid::CellIndex end_cell = line.end_cell();
    for (const grid::LineStep& step : line) {
      if (step.cell == end_cell) break;
      writer.add_miss(step.cell);
    }
    if (scan.rays[i].hit) {
      writer.add_hit(end_cell, (ends[i] - map.center(end_cell)) / map.resolution());
    }
  }
}

}  // namespace vantage::slam
