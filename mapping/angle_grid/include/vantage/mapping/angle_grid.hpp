#pragma once
// The angle-enhanced occupancy grid of Mox et al.: a 2D grid in a planar frame (usually `map`)
// whose every cell holds `bins` log-odds values, one per slice of ray directions (the bin
// convention of DenseAngleGrid: bin b covers directions [b, b + 1) * 2pi / bins of a ray
// travelling from the sensor towards the cell, counter-clockwise from +x).
//
// Update rule per scan: every cell a beam traverses becomes more free in ALL bins; the cell where
// a beam ends becomes more occupied only in the bin of that beam's direction. Each cell is
// updated at most once per scan (once per bin for hits), and a cell that ends any beam of the
// scan gets no free update from that scan in any bin (occupied takes precedence).
//
// The grid is unbounded: cells form a lattice anchored at `origin` (cell (0, 0) has its lower-left
// corner there; indices may be negative) and are stored in square tiles allocated as the robot
// explores. Log-odds are stored quantised (int8 multiples of `log_odds_quantum`), so that the
// tiles exchanged with another grid (a base station) reproduce it bit for bit.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include <vantage/base/options_fwd.hpp>
#include <vantage/base/planar_scan.hpp>
#include <vantage/base/pose2.hpp>
#include <vantage/base/result.hpp>
#include <vantage/grid/grid_geometry.hpp>
#include <vantage/grid/occupancy_grid.hpp>
#include <vantage/mapping/dense_angle_grid.hpp>

namespace vantage::mapping {

enum class AngleGridError {
  kInvalidOptions,  ///< an option is out of range or inconsistent with another
  kLayoutMismatch,  ///< an update was made by a grid with another layout (bins, resolution ...)
  kBadTile,         ///< a tile of an update has the wrong size or an impossible index
  kOutOfSequence,   ///< an incremental update does not follow the last one applied
};

struct AngleGridOptions {
  int bins = 4;                      ///< angular bins per cell, [1, 360]; 1 = a plain grid
  double resolution = 0.1;           ///< metres per cell
  Eigen::Vector2d origin{0.0, 0.0};  ///< metres, grid frame: lower-left corner of cell (0, 0)
  int tile_size = 32;                ///< cells per tile side, a power of two in [4, 256]
  double log_odds_hit = 0.85;        ///< added to the bin of a beam's end cell, > 0
  double log_odds_miss = -0.5;       ///< added to every bin of a traversed cell, < 0
  double log_odds_min = -2.0;        ///< clamping bounds; min < 0 < max
  double log_odds_max = 3.5;
  /// Storage step of log-odds; hit, miss and the bounds are rounded to multiples of it and the
  /// bounds must lie within +-127 steps.
  double log_odds_quantum = 0.05;
  /// Metres. Readings beyond it are truncated: free up to max_range, no occupied end cell.
  /// Rays are also limited to 8192 cells, whatever this says.
  double max_range = std::numeric_limits<double>::infinity();
  /// Metres. A beam with no return (+inf) clears up to min(scan.range_max, max_range, this)
  /// (nothing when that is infinite); 0 disables clearing by no-return beams.
  double max_clearing_range = std::numeric_limits<double>::infinity();

  /// Ranges (schema()), then a power-of-two tile size and log-odds bounds that the quantum
  /// represents.
  Result<void, AngleGridError> validate() const;
  /// Each option with its range, unit and description (origin as origin_x and origin_y).
  static const options::Schema<AngleGridOptions>& schema();
};

/// What a receiver must share with the source grid to apply its tiles.
struct AngleGridLayout {
  int bins = 0;
  double resolution = 0.0;
  Eigen::Vector2d origin{0.0, 0.0};
  int tile_size = 0;
  double log_odds_quantum = 0.0;
  bool operator==(const AngleGridLayout&) const = default;
};

/// One tile: cells [x * tile_size, (x + 1) * tile_size) x [y * tile_size, (y + 1) * tile_size) of
/// the lattice. log_odds has tile_size * tile_size * bins values, index
/// (row * tile_size + column) * bins + bin, each a multiple of the layout's quantum.
struct AngleGridTile {
  int x = 0;
  int y = 0;
  std::vector<std::int8_t> log_odds;
  bool operator==(const AngleGridTile&) const = default;
};

/// The tiles of a grid that changed since the previous update (or all of them when `full`),
/// with their complete contents. Updates are numbered: incremental update n must be applied on
/// a grid that applied update n - 1 (or a full snapshot with sequence n - 1).
struct AngleGridUpdate {
  AngleGridLayout layout;
  std::uint64_t sequence = 0;
  bool full = false;
  std::vector<AngleGridTile> tiles;

  /// Bytes of tile contents and indices (what a message carries beyond its fixed header).
  std::size_t payload_bytes() const;
};

/// What one scan did to the grid.
struct ScanInsertStats {
  std::size_t beams_used = 0;      ///< beams that updated the grid (hits, truncated, no-return)
  std::size_t free_cells = 0;      ///< cells updated as free (all bins each)
  std::size_t occupied_bins = 0;   ///< (cell, bin) pairs updated as occupied
  std::size_t occupied_cells = 0;  ///< distinct cells among them
  std::size_t cell_updates() const { return free_cells + occupied_cells; }
};

class AngleGrid {
 public:
  static Result<AngleGrid, AngleGridError> create(const AngleGridOptions& options);
  /// A receiver for updates of a grid with `layout` (update parameters at their defaults).
  static Result<AngleGrid, AngleGridError> for_layout(const AngleGridLayout& layout);

  AngleGrid(AngleGrid&&) noexcept;
  AngleGrid& operator=(AngleGrid&&) noexcept;
  ~AngleGrid();

  /// Inserts a scan taken by a sensor at `sensor_pose` (grid frame; beam angles are relative to
  /// its yaw). Hits end in an occupied cell; +inf beams clear (see AngleGridOptions); NaN,
  /// -inf and finite readings outside [range_min, range_max] are ignored.
  ScanInsertStats insert_scan(const PlanarScan& scan, const Pose2& sensor_pose);

  /// Sets every bin of the cells whose centres lie within `radius` metres of `center` to the
  /// free bound (the robot's own footprint is free).
  void force_free(const Eigen::Vector2d& center, double radius);

  /// Dense copy of all allocated tiles: geometry = the bounding box of the tiles, unallocated
  /// cells inside it are 0 (unknown).
  DenseAngleGrid snapshot() const;

  /// Plain occupancy grid over snapshot().geometry. Rule (that of the seed's flattening), with
  /// p the probability of a bin: if any bin has p > 0.5 the cell is round(100 * max p); else if
  /// any bin has p < 0.5 it is round(100 * min p); else (no bin observed) it is -1 (unknown).
  /// So a surface seen from any side is an obstacle, and a cell is free only when every observed
  /// bin says free. Occupied-side values are at least 51 and free-side values at most 49, so
  /// thresholds at 50 never confuse them; a bin whose log-odds came back to exactly 0 counts as
  /// unobserved.
  grid::OccupancyGrid flatten() const;

  /// Tiles changed since the previous call (and tiles created since), numbered sequence + 1;
  /// clears the change set.
  AngleGridUpdate export_changes();
  /// Every tile, numbered with the sequence of the last export_changes() (for late joiners).
  /// Does not touch the change set.
  AngleGridUpdate export_full() const;
  /// Applies an update made by export_changes() / export_full() of a grid with the same layout.
  /// A full update replaces the whole content; an incremental one must carry sequence
  /// last_sequence() + 1 and is rejected (kOutOfSequence, nothing applied) otherwise. Applied
  /// tiles are not local changes; a full update also empties the change set.
  Result<void, AngleGridError> apply(const AngleGridUpdate& update);
  /// Sequence of the last update exported or applied (0 = none).
  std::uint64_t last_sequence() const { return sequence_; }

  /// Log-odds of one bin of a lattice cell; 0 for cells never allocated.
  float log_odds(grid::CellIndex cell, int bin) const;
  /// The lattice cell containing a point (metres, grid frame).
  grid::CellIndex cell_at(const Eigen::Vector2d& p) const { return lattice_.cell_at(p); }
  /// Geometry of the allocated region (as in snapshot()).
  grid::GridGeometry bounds() const;

  const AngleGridOptions& options() const { return options_; }
  AngleGridLayout layout() const;
  std::size_t tile_count() const { return tile_count_; }
  std::size_t changed_tile_count() const { return changed_.size(); }
  /// Heap bytes held: tiles, the tile index and scratch buffers.
  std::size_t memory_bytes() const;

 private:
  struct Tile;
  explicit AngleGrid(const AngleGridOptions& options);

  void reserve_tiles(int tx_min, int ty_min, int tx_max, int ty_max);
  // The tile at a tile index inside the table, allocated (and marked changed) on first use.
  Tile& tile_at(int tx, int ty, bool mark_new = true);
  const Tile* find_tile(int tx, int ty) const;
  void mark_changed(Tile& tile);

  AngleGridOptions options_;
  grid::GridGeometry lattice_;  // origin and resolution of the unbounded lattice
  int tile_shift_ = 5;
  int tile_cells_ = 0;  // values per tile: tile_size^2 * bins
  std::int8_t hit_ = 0, miss_ = 0, min_ = 0, max_ = 0;

  // Tile index: a dense table over tiles [tile_x0_, tile_x0_ + tiles_w_) x [tile_y0_, ...).
  std::vector<std::unique_ptr<Tile>> tiles_;
  int tile_x0_ = 0, tile_y0_ = 0, tiles_w_ = 0, tiles_h_ = 0;
  std::size_t tile_count_ = 0;
  std::vector<Tile*> changed_;
  std::uint64_t sequence_ = 0;

  // Per-scan scratch: a bit per cell of the scan's bounding window (updated by this scan),
  // the rays and the occupied (cell, bin) pairs.
  struct Ray;
  struct Hit;
  std::vector<std::uint64_t> marks_;
  std::vector<Ray> rays_;
  std::vector<Hit> hits_;
};

}  // namespace vantage::mapping
