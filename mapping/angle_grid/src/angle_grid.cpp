#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <utility>

#include <vantage/base/options.hpp>
#include <vantage/grid/line_iterator.hpp>
#include <vantage/mapping/angle_grid.hpp>

namespace vantage::mapping {

namespace {

constexpr int kMaxTileIndex = 1 << 20;  // keeps tile_index * tile_size well inside int
constexpr double kMaxRayCells = 8192;   // bounds the per-scan scratch window

int quantise(double value, double quantum) {
  return static_cast<int>(std::lround(value / quantum));
}

}  // namespace

struct AngleGrid::Tile {
  int x = 0;
  int y = 0;
  bool changed = false;
  std::unique_ptr<std::int8_t[]> data;
};

struct AngleGrid::Ray {
  Eigen::Vector2d end;
  grid::CellIndex end_cell;
  bool hit = false;
  int bin = 0;
};

// An occupied (cell, bin) pair: the cell's index in the scan window and the bin, packed so
// that sorting groups the bins of a cell together.
struct AngleGrid::Hit {
  std::uint64_t key = 0;
  static constexpr int kBinBits = 9;  // bins <= 360
  static Hit of(std::size_t window_index, int bin) {
    return {(static_cast<std::uint64_t>(window_index) << kBinBits) |
            static_cast<std::uint64_t>(bin)};
  }
  std::size_t window_index() const { return static_cast<std::size_t>(key >> kBinBits); }
  int bin() const { return static_cast<int>(key & ((1u << kBinBits) - 1)); }
  bool operator==(const Hit&) const = default;
  bool operator<(const Hit& other) const { return key < other.key; }
};

std::size_t AngleGridUpdate::payload_bytes() const {
  std::size_t bytes = 0;
  for (const AngleGridTile& t : tiles) bytes += 2 * sizeof(std::int32_t) + t.log_odds.size();
  return bytes;
}

const options::Schema<AngleGridOptions>& AngleGridOptions::schema() {
  using O = AngleGridOptions;
  static const options::Schema<O> s = [] {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    options::Schema<O> s;
    s.add("bins", &O::bins, {1, 360}, "",
          "Angular bins per cell, evenly dividing 360 degrees (1 = a plain occupancy grid)")
        .add("resolution", &O::resolution, {0.005, 10.0}, "m", "Cell edge")
        .add_real<double>(
            "origin_x", [](auto& o) -> auto& { return o.origin.x(); }, {-1e6, 1e6}, "m",
            "Lattice anchor x in the grid frame (corner of cell 0, 0)")
        .add_real<double>(
            "origin_y", [](auto& o) -> auto& { return o.origin.y(); }, {-1e6, 1e6}, "m",
            "Lattice anchor y in the grid frame (corner of cell 0, 0)")
        .add("tile_size", &O::tile_size, {4, 256}, "",
             "Cells per side of the tiles exchanged with other grids (a power of two)")
        .add("log_odds_hit", &O::log_odds_hit, {.min = 0.0, .max = 20.0, .min_exclusive = true}, "",
             "Log-odds added to the seen bin of a beam's end cell")
        .add("log_odds_miss", &O::log_odds_miss, {.min = -20.0, .max = 0.0, .max_exclusive = true},
             "", "Log-odds added to every bin of a traversed cell")
        .add("log_odds_min", &O::log_odds_min, {.min = -100.0, .max = 0.0, .max_exclusive = true},
             "", "Lower clamp")
        .add("log_odds_max", &O::log_odds_max, {.min = 0.0, .max = 100.0, .min_exclusive = true},
             "", "Upper clamp")
        .add("log_odds_quantum", &O::log_odds_quantum, {1e-4, 1.0}, "",
             "Storage step of log-odds (values are int8 multiples of it)")
        // Unbounded by default (a library user's grid); the mapper bounds both.
        .add("max_range", &O::max_range, {.min = 0.0, .max = kInf, .min_exclusive = true}, "m",
             "Longer readings clear up to it and mark no occupied cell")
        .add("max_clearing_range", &O::max_clearing_range, {0.0, kInf}, "m",
             "A beam without return clears up to it (bounded by the scan's range_max); 0 = none");
    return s;
  }();
  return s;
}

Result<void, AngleGridError> AngleGridOptions::validate() const {
  using E = AngleGridError;
  const AngleGridOptions& o = *this;
  if (auto e = schema().check_fields(o)) {
    return fail(E::kInvalidOptions, "angle grid: {}", *e);
  }
  if (!std::has_single_bit(static_cast<unsigned>(o.tile_size))) {
    return fail(E::kInvalidOptions,
                "angle grid: tile_size must be a power of two in [4, 256], got {}", o.tile_size);
  }
  const double q = o.log_odds_quantum;
  const double limit = 127.0 * q;
  if (o.log_odds_min < -limit - 0.5 * q || o.log_odds_max > limit + 0.5 * q) {
    return fail(E::kInvalidOptions,
                "angle grid: log-odds bounds [{}, {}] exceed +-127 quanta of {} (+-{})",
                o.log_odds_min, o.log_odds_max, q, limit);
  }
  for (const auto& [name, value] :
       {std::pair{"log_odds_hit", o.log_odds_hit}, std::pair{"log_odds_miss", o.log_odds_miss},
        std::pair{"log_odds_min", o.log_odds_min}, std::pair{"log_odds_max", o.log_odds_max}}) {
    if (quantise(value, q) == 0) {
      return fail(E::kInvalidOptions,
                  "angle grid: {} = {} rounds to 0 with log_odds_quantum {}; use a finer quantum",
                  name, value, q);
    }
  }
  if (quantise(o.log_odds_hit, q) > quantise(o.log_odds_max, q) - quantise(o.log_odds_min, q)) {
    return fail(E::kInvalidOptions, "angle grid: log_odds_hit {} exceeds the clamping span",
                o.log_odds_hit);
  }
  if (-quantise(o.log_odds_miss, q) > quantise(o.log_odds_max, q) - quantise(o.log_odds_min, q)) {
    return fail(E::kInvalidOptions, "angle grid: log_odds_miss {} exceeds the clamping span",
                o.log_odds_miss);
  }
  return {};
}

AngleGrid::AngleGrid(const AngleGridOptions& options) : options_(options) {
  lattice_.origin = options.origin;
  lattice_.resolution = options.resolution;
  tile_shift_ = std::countr_zero(static_cast<unsigned>(options.tile_size));
  tile_cells_ = options.tile_size * options.tile_size * options.bins;
  const double q = options.log_odds_quantum;
  hit_ = static_cast<std::int8_t>(std::min(quantise(options.log_odds_hit, q), 127));
  miss_ = static_cast<std::int8_t>(std::max(quantise(options.log_odds_miss, q), -127));
  min_ = static_cast<std::int8_t>(std::max(quantise(options.log_odds_min, q), -127));
  max_ = static_cast<std::int8_t>(std::min(quantise(options.log_odds_max, q), 127));
}

AngleGrid::AngleGrid(AngleGrid&&) noexcept = default;
AngleGrid& AngleGrid::operator=(AngleGrid&&) noexcept = default;
AngleGrid::~AngleGrid() = default;

Result<AngleGrid, AngleGridError> AngleGrid::create(const AngleGridOptions& options) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  return AngleGrid(options);
}

Result<AngleGrid, AngleGridError> AngleGrid::for_layout(const AngleGridLayout& layout) {
  AngleGridOptions o;
  o.bins = layout.bins;
  o.resolution = layout.resolution;
  o.origin = layout.origin;
  o.tile_size = layout.tile_size;
  o.log_odds_quantum = layout.log_odds_quantum;
  if (layout.log_odds_quantum > 0.0) {
    // Keep the default update parameters representable in this quantum.
    const double q = layout.log_odds_quantum;
    o.log_odds_min = std::max(o.log_odds_min, -127.0 * q);
    o.log_odds_max = std::min(o.log_odds_max, 127.0 * q);
    o.log_odds_hit = std::clamp(o.log_odds_hit, q, o.log_odds_max - o.log_odds_min);
    o.log_odds_miss = std::clamp(o.log_odds_miss, o.log_odds_min - o.log_odds_max, -q);
  }
  return create(o);
}

AngleGridLayout AngleGrid::layout() const {
  return {options_.bins, options_.resolution, options_.origin, options_.tile_size,
          options_.log_odds_quantum};
}

void AngleGrid::reserve_tiles(int tx_min, int ty_min, int tx_max, int ty_max) {
  if (tiles_w_ > 0 && tx_min >= tile_x0_ && ty_min >= tile_y0_ && tx_max < tile_x0_ + tiles_w_ &&
      ty_max < tile_y0_ + tiles_h_) {
    return;
  }
  int x0 = tx_min, y0 = ty_min, x1 = tx_max, y1 = ty_max;
  if (tiles_w_ > 0) {
    // Grow by at least half the current extent on each side that grows, so that a robot
    // exploring steadily re-lays the table only a logarithmic number of times.
    const int old_x1 = tile_x0_ + tiles_w_ - 1, old_y1 = tile_y0_ + tiles_h_ - 1;
    if (x0 < tile_x0_) x0 = std::min(x0, tile_x0_ - tiles_w_ / 2);
    if (y0 < tile_y0_) y0 = std::min(y0, tile_y0_ - tiles_h_ / 2);
    if (x1 > old_x1) x1 = std::max(x1, old_x1 + tiles_w_ / 2);
    if (y1 > old_y1) y1 = std::max(y1, old_y1 + tiles_h_ / 2);
    x0 = std::min(x0, tile_x0_);
    y0 = std::min(y0, tile_y0_);
    x1 = std::max(x1, old_x1);
    y1 = std::max(y1, old_y1);
  }
  const int w = x1 - x0 + 1, h = y1 - y0 + 1;
  std::vector<std::unique_ptr<Tile>> table(static_cast<std::size_t>(w) *
                                           static_cast<std::size_t>(h));
  for (auto& tile : tiles_) {
    if (!tile) continue;
    table[static_cast<std::size_t>(tile->y - y0) * static_cast<std::size_t>(w) +
          static_cast<std::size_t>(tile->x - x0)] = std::move(tile);
  }
  tiles_ = std::move(table);
  tile_x0_ = x0;
  tile_y0_ = y0;
  tiles_w_ = w;
  tiles_h_ = h;
}

AngleGrid::Tile& AngleGrid::tile_at(int tx, int ty, bool mark_new) {
  auto& slot = tiles_[static_cast<std::size_t>(ty - tile_y0_) * static_cast<std::size_t>(tiles_w_) +
                      static_cast<std::size_t>(tx - tile_x0_)];
  if (!slot) {
    slot = std::make_unique<Tile>();
    slot->x = tx;
    slot->y = ty;
    slot->data = std::make_unique<std::int8_t[]>(static_cast<std::size_t>(tile_cells_));
    ++tile_count_;
    if (mark_new) mark_changed(*slot);
  }
  return *slot;
}

const AngleGrid::Tile* AngleGrid::find_tile(int tx, int ty) const {
  if (tx < tile_x0_ || ty < tile_y0_ || tx >= tile_x0_ + tiles_w_ || ty >= tile_y0_ + tiles_h_) {
    return nullptr;
  }
  return tiles_[static_cast<std::size_t>(ty - tile_y0_) * static_cast<std::size_t>(tiles_w_) +
                static_cast<std::size_t>(tx - tile_x0_)]
      .get();
}

void AngleGrid::mark_changed(Tile& tile) {
  if (tile.changed) return;
  tile.changed = true;
  changed_.push_back(&tile);
}

ScanInsertStats AngleGrid::insert_scan(const PlanarScan& scan, const Pose2& sensor_pose) {
  ScanInsertStats stats;
  const Eigen::Vector2d from = sensor_pose.translation();
  if (!from.allFinite() || !std::isfinite(sensor_pose.yaw)) return stats;
  const double ray_limit = kMaxRayCells * lattice_.resolution;
  const double max_range = std::min(options_.max_range, ray_limit);
  const double clear_range = std::min(
      {scan.range_max, options_.max_range, options_.max_clearing_range});  // inf: no clearing

  rays_.clear();
  // Cells beyond +-2^20 tiles from the origin are not representable; such rays are dropped.
  const double limit =
      static_cast<double>((kMaxTileIndex - 2) << tile_shift_) * lattice_.resolution;
  const auto representable = [&](const Eigen::Vector2d& p) {
    return std::abs(p.x() - lattice_.origin.x()) < limit &&
           std::abs(p.y() - lattice_.origin.y()) < limit;
  };
  if (!representable(from)) return stats;
  const grid::CellIndex from_cell = lattice_.cell_at(from);
  int x_min = from_cell.x, x_max = from_cell.x, y_min = from_cell.y, y_max = from_cell.y;
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    double length;
    bool hit = false;
    if (scan.is_hit(i)) {
      length = scan.ranges[i];
      hit = length <= max_range;
      if (!hit) length = max_range;
    } else if (scan.is_no_return(i) && clear_range > 0.0 && std::isfinite(clear_range)) {
      length = std::min(clear_range, ray_limit);
    } else {
      continue;
    }
    const double direction = sensor_pose.yaw + scan.angle(i);
    Ray ray;
    ray.end = from + length * Eigen::Vector2d(std::cos(direction), std::sin(direction));
    if (!representable(ray.end)) continue;
    ray.hit = hit;
    ray.bin = DenseAngleGrid::angle_bin(direction, options_.bins);
    const grid::CellIndex c = lattice_.cell_at(ray.end);
    ray.end_cell = c;
    x_min = std::min(x_min, c.x);
    x_max = std::max(x_max, c.x);
    y_min = std::min(y_min, c.y);
    y_max = std::max(y_max, c.y);
    rays_.push_back(ray);
  }
  stats.beams_used = rays_.size();
  if (rays_.empty()) return stats;

  // The scan's window of cells (one cell of margin) and the tiles that cover it.
  const int wx0 = x_min - 1, wy0 = y_min - 1;
  const int ww = x_max - x_min + 3, wh = y_max - y_min + 3;
  reserve_tiles(wx0 >> tile_shift_, wy0 >> tile_shift_, (wx0 + ww - 1) >> tile_shift_,
                (wy0 + wh - 1) >> tile_shift_);
  // Two bit masks over the window, rows padded to whole words: cells traversed by a beam, and
  // cells that end a hit beam.
  const std::size_t row_words = (static_cast<std::size_t>(ww) + 63) / 64;
  const std::size_t words = row_words * static_cast<std::size_t>(wh);
  if (marks_.size() < 2 * words) marks_.resize(2 * words);
  std::fill_n(marks_.begin(), 2 * words, std::uint64_t{0});
  std::uint64_t* const traversed = marks_.data();
  std::uint64_t* const ends = marks_.data() + words;
  const auto bit_index = [&](grid::CellIndex c) -> std::optional<std::size_t> {
    const auto lx = static_cast<unsigned>(c.x - wx0), ly = static_cast<unsigned>(c.y - wy0);
    if (lx >= static_cast<unsigned>(ww) || ly >= static_cast<unsigned>(wh)) return std::nullopt;
    return static_cast<std::size_t>(ly) * row_words * 64 + lx;
  };

  // Pass 1: the end cells of hits (they win over free updates of this scan).
  hits_.clear();
  for (const Ray& ray : rays_) {
    if (!ray.hit) continue;
    const auto w = bit_index(ray.end_cell);
    if (!w) continue;
    ends[*w >> 6] |= std::uint64_t{1} << (*w & 63);
    const Hit h = Hit::of(*w, ray.bin);
    if (hits_.empty() || !(hits_.back() == h)) hits_.push_back(h);  // neighbours often agree
  }

  // Pass 2: every cell every beam traverses.
  for (const Ray& ray : rays_) {
    for (const grid::LineStep& step : grid::GridLine(lattice_, from, ray.end)) {
      const auto lx = static_cast<unsigned>(step.cell.x - wx0);
      const auto ly = static_cast<unsigned>(step.cell.y - wy0);
      if (lx >= static_cast<unsigned>(ww) || ly >= static_cast<unsigned>(wh)) continue;
      const std::size_t w = static_cast<std::size_t>(ly) * row_words * 64 + lx;
      traversed[w >> 6] |= std::uint64_t{1} << (w & 63);
    }
  }

  // Pass 3: free updates, once per traversed cell that ends no hit beam, in row-major order.
  const int mask = options_.tile_size - 1;
  const auto free_row = [&]<int kBins>(int n_bins, int y, std::size_t word_base) {
    Tile* tile = nullptr;
    int cached_tx = std::numeric_limits<int>::min();
    const int ty = y >> tile_shift_;
    const int row_offset = (y & mask) << tile_shift_;
    const int bins_here = kBins > 0 ? kBins : n_bins;
    for (std::size_t k = 0; k < row_words; ++k) {
      std::uint64_t bits = traversed[word_base + k] & ~ends[word_base + k];
      while (bits != 0) {
        const int b = std::countr_zero(bits);
        bits &= bits - 1;
        const int x = wx0 + static_cast<int>(k * 64) + b;
        const int tx = x >> tile_shift_;
        if (tx != cached_tx) {
          tile = &tile_at(tx, ty);
          cached_tx = tx;
        }
        std::int8_t* v = tile->data.get() + static_cast<std::size_t>(row_offset + (x & mask)) *
                                                static_cast<std::size_t>(bins_here);
        int changed = 0;
        for (int i = 0; i < bins_here; ++i) {
          const int updated = std::max(v[i] + miss_, static_cast<int>(min_));
          changed |= updated ^ v[i];
          v[i] = static_cast<std::int8_t>(updated);
        }
        if (changed != 0) mark_changed(*tile);
        ++stats.free_cells;
      }
    }
  };
  for (int ly = 0; ly < wh; ++ly) {
    const int y = wy0 + ly;
    const std::size_t base = static_cast<std::size_t>(ly) * row_words;
    switch (options_.bins) {
      case 1:
        free_row.template operator()<1>(1, y, base);
        break;
      case 4:
        free_row.template operator()<4>(4, y, base);
        break;
      case 8:
        free_row.template operator()<8>(8, y, base);
        break;
      default:
        free_row.template operator()<0>(options_.bins, y, base);
        break;
    }
  }

  // Pass 3: occupied updates, once per (cell, bin).
  std::sort(hits_.begin(), hits_.end());
  hits_.erase(std::unique(hits_.begin(), hits_.end()), hits_.end());
  const int hit = hit_, upper = max_;
  for (std::size_t i = 0; i < hits_.size(); ++i) {
    const Hit& h = hits_[i];
    const std::size_t w = h.window_index();
    if (i == 0 || w != hits_[i - 1].window_index()) ++stats.occupied_cells;
    const int x = wx0 + static_cast<int>(w % (row_words * 64));
    const int y = wy0 + static_cast<int>(w / (row_words * 64));
    Tile& t = tile_at(x >> tile_shift_, y >> tile_shift_);
    std::int8_t& v = t.data[static_cast<std::size_t>(((y & mask) << tile_shift_) + (x & mask)) *
                                static_cast<std::size_t>(options_.bins) +
                            static_cast<std::size_t>(h.bin())];
    const int n = std::min(v + hit, upper);
    if (n != v) {
      v = static_cast<std::int8_t>(n);
      mark_changed(t);
    }
  }
  stats.occupied_bins = hits_.size();
  return stats;
}

void AngleGrid::force_free(const Eigen::Vector2d& center, double radius) {
  if (!center.allFinite() || !(radius >= 0.0) || !std::isfinite(radius)) return;
  const grid::CellIndex lo = lattice_.cell_at(center - Eigen::Vector2d(radius, radius));
  const grid::CellIndex hi = lattice_.cell_at(center + Eigen::Vector2d(radius, radius));
  reserve_tiles(lo.x >> tile_shift_, lo.y >> tile_shift_, hi.x >> tile_shift_, hi.y >> tile_shift_);
  const int mask = options_.tile_size - 1;
  for (int y = lo.y; y <= hi.y; ++y) {
    for (int x = lo.x; x <= hi.x; ++x) {
      if ((lattice_.center({x, y}) - center).norm() > radius) continue;
      Tile& t = tile_at(x >> tile_shift_, y >> tile_shift_);
      std::int8_t* v =
          t.data.get() + static_cast<std::size_t>(((y & mask) << tile_shift_) + (x & mask)) *
                             static_cast<std::size_t>(options_.bins);
      for (int b = 0; b < options_.bins; ++b) {
        if (v[b] != min_) {
          v[b] = min_;
          mark_changed(t);
        }
      }
    }
  }
}

grid::GridGeometry AngleGrid::bounds() const {
  grid::GridGeometry g = lattice_;
  g.width = 0;
  g.height = 0;
  int x0 = std::numeric_limits<int>::max(), y0 = x0, x1 = std::numeric_limits<int>::min(), y1 = x1;
  for (const auto& t : tiles_) {
    if (!t) continue;
    x0 = std::min(x0, t->x);
    y0 = std::min(y0, t->y);
    x1 = std::max(x1, t->x);
    y1 = std::max(y1, t->y);
  }
  if (x0 > x1) return g;
  const int n = options_.tile_size;
  g.origin = lattice_.origin + Eigen::Vector2d(x0 * n, y0 * n) * lattice_.resolution;
  g.width = (x1 - x0 + 1) * n;
  g.height = (y1 - y0 + 1) * n;
  return g;
}

DenseAngleGrid AngleGrid::snapshot() const {
  DenseAngleGrid out;
  out.geometry = bounds();
  out.bins = options_.bins;
  out.log_odds.assign(out.geometry.cell_count() * static_cast<std::size_t>(options_.bins), 0.0f);
  if (out.geometry.width == 0) return out;
  const int n = options_.tile_size;
  const grid::CellIndex base = lattice_.cell_at(out.geometry.center({0, 0}));
  std::array<float, 256> value{};
  for (int q = -128; q < 128; ++q) {
    value[static_cast<std::size_t>(q + 128)] = static_cast<float>(q * options_.log_odds_quantum);
  }
  const std::size_t row_values =
      static_cast<std::size_t>(n) * static_cast<std::size_t>(options_.bins);
  for (const auto& t : tiles_) {
    if (!t) continue;
    const int cx0 = t->x * n - base.x, cy0 = t->y * n - base.y;
    for (int r = 0; r < n; ++r) {
      const std::int8_t* src = t->data.get() + static_cast<std::size_t>(r) * row_values;
      float* dst = out.log_odds.data() +
                   out.geometry.linear({cx0, cy0 + r}) * static_cast<std::size_t>(options_.bins);
      for (std::size_t i = 0; i < row_values; ++i)
        dst[i] = value[static_cast<std::size_t>(src[i] + 128)];
    }
  }
  return out;
}

grid::OccupancyGrid AngleGrid::flatten() const {
  grid::OccupancyGrid out(bounds(), grid::kUnknown);
  if (out.geometry.width == 0) return out;
  // Percent occupancy per quantised log-odds, kept on its side of 50 for non-zero values.
  std::array<std::int8_t, 256> percent{};
  for (int q = -128; q < 128; ++q) {
    const double p = 1.0 / (1.0 + std::exp(-q * options_.log_odds_quantum));
    long v = std::lround(100.0 * p);
    if (q > 0) v = std::max(v, 51L);
    if (q < 0) v = std::min(v, 49L);
    percent[static_cast<std::size_t>(q + 128)] = static_cast<std::int8_t>(v);
  }
  const int n = options_.tile_size;
  const int bins = options_.bins;
  const grid::CellIndex base = lattice_.cell_at(out.geometry.center({0, 0}));
  for (const auto& t : tiles_) {
    if (!t) continue;
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c < n; ++c) {
        const std::int8_t* v =
            t->data.get() + static_cast<std::size_t>(r * n + c) * static_cast<std::size_t>(bins);
        int hi = v[0], lo = v[0];
        for (int b = 1; b < bins; ++b) {
          hi = std::max<int>(hi, v[b]);
          lo = std::min<int>(lo, v[b]);
        }
        std::int8_t cell = grid::kUnknown;
        if (hi > 0) {
          cell = percent[static_cast<std::size_t>(hi + 128)];
        } else if (lo < 0) {
          cell = percent[static_cast<std::size_t>(lo + 128)];
        }
        out.at({t->x * n + c - base.x, t->y * n + r - base.y}) = cell;
      }
    }
  }
  return out;
}

float AngleGrid::log_odds(grid::CellIndex cell, int bin) const {
  const Tile* t = find_tile(cell.x >> tile_shift_, cell.y >> tile_shift_);
  if (t == nullptr || bin < 0 || bin >= options_.bins) return 0.0f;
  const int mask = options_.tile_size - 1;
  const int q =
      t->data[static_cast<std::size_t>(((cell.y & mask) << tile_shift_) + (cell.x & mask)) *
                  static_cast<std::size_t>(options_.bins) +
              static_cast<std::size_t>(bin)];
  return static_cast<float>(q * options_.log_odds_quantum);
}

namespace {

AngleGridTile copy_tile(int x, int y, const std::int8_t* data, int values) {
  AngleGridTile out;
  out.x = x;
  out.y = y;
  out.log_odds.assign(data, data + values);
  return out;
}

void sort_tiles(std::vector<AngleGridTile>& tiles) {
  std::sort(tiles.begin(), tiles.end(), [](const AngleGridTile& a, const AngleGridTile& b) {
    return std::pair(a.y, a.x) < std::pair(b.y, b.x);
  });
}

}  // namespace

AngleGridUpdate AngleGrid::export_changes() {
  AngleGridUpdate out;
  out.layout = layout();
  out.sequence = ++sequence_;
  out.full = false;
  out.tiles.reserve(changed_.size());
  for (Tile* t : changed_) {
    out.tiles.push_back(copy_tile(t->x, t->y, t->data.get(), tile_cells_));
    t->changed = false;
  }
  changed_.clear();
  sort_tiles(out.tiles);
  return out;
}

AngleGridUpdate AngleGrid::export_full() const {
  AngleGridUpdate out;
  out.layout = layout();
  out.sequence = sequence_;
  out.full = true;
  out.tiles.reserve(tile_count_);
  for (const auto& t : tiles_) {
    if (t) out.tiles.push_back(copy_tile(t->x, t->y, t->data.get(), tile_cells_));
  }
  sort_tiles(out.tiles);
  return out;
}

Result<void, AngleGridError> AngleGrid::apply(const AngleGridUpdate& update) {
  using E = AngleGridError;
  const AngleGridLayout mine = layout();
  if (!(update.layout == mine)) {
    return fail(E::kLayoutMismatch,
                "angle grid update: layout (bins {}, resolution {}, origin ({}, {}), tile {}, "
                "quantum {}) differs from this grid's (bins {}, resolution {}, origin ({}, {}), "
                "tile {}, quantum {})",
                update.layout.bins, update.layout.resolution, update.layout.origin.x(),
                update.layout.origin.y(), update.layout.tile_size, update.layout.log_odds_quantum,
                mine.bins, mine.resolution, mine.origin.x(), mine.origin.y(), mine.tile_size,
                mine.log_odds_quantum);
  }
  if (!update.full && update.sequence != sequence_ + 1) {
    return fail(E::kOutOfSequence,
                "angle grid update: incremental update {} does not follow {}; request a full "
                "snapshot",
                update.sequence, sequence_);
  }
  if (update.tiles.empty() && update.full) {
    tiles_.clear();
    tile_x0_ = tile_y0_ = tiles_w_ = tiles_h_ = 0;
    tile_count_ = 0;
    changed_.clear();
    sequence_ = update.sequence;
    return {};
  }
  int x0 = std::numeric_limits<int>::max(), y0 = x0, x1 = std::numeric_limits<int>::min(), y1 = x1;
  for (const AngleGridTile& t : update.tiles) {
    if (t.log_odds.size() != static_cast<std::size_t>(tile_cells_)) {
      return fail(E::kBadTile, "angle grid update {}: tile ({}, {}) has {} values, expected {}",
                  update.sequence, t.x, t.y, t.log_odds.size(), tile_cells_);
    }
    if (std::abs(t.x) >= kMaxTileIndex || std::abs(t.y) >= kMaxTileIndex) {
      return fail(E::kBadTile, "angle grid update {}: tile index ({}, {}) is out of range",
                  update.sequence, t.x, t.y);
    }
    x0 = std::min(x0, t.x);
    y0 = std::min(y0, t.y);
    x1 = std::max(x1, t.x);
    y1 = std::max(y1, t.y);
  }
  if (update.full) {
    tiles_.clear();
    tile_x0_ = tile_y0_ = tiles_w_ = tiles_h_ = 0;
    tile_count_ = 0;
    changed_.clear();
  }
  if (!update.tiles.empty()) reserve_tiles(x0, y0, x1, y1);
  for (const AngleGridTile& t : update.tiles) {
    Tile& tile = tile_at(t.x, t.y, false);
    std::memcpy(tile.data.get(), t.log_odds.data(), t.log_odds.size());
  }
  sequence_ = update.sequence;
  return {};
}

std::size_t AngleGrid::memory_bytes() const {
  return tile_count_ * (sizeof(Tile) + static_cast<std::size_t>(tile_cells_)) +
         tiles_.capacity() * sizeof(std::unique_ptr<Tile>) + changed_.capacity() * sizeof(Tile*) +
         marks_.capacity() * sizeof(std::uint64_t) + rays_.capacity() * sizeof(Ray) +
         hits_.capacity() * sizeof(Hit);
}

}  // namespace vantage::mapping
