#pragma once
// The occupancy map each SLAM particle carries: per cell the counts of laser hits and visits and
// the mean position of the hits inside the cell (GMapping's PointAccumulator, in four bytes).
//
// Storage is a two-level tree of reference-counted nodes shared copy-on-write between maps:
// a directory of blocks (8 x 8 tiles), each tile 16 x 16 cells. Copying a map copies only the
// directory of block pointers; writing a cell copies the one block and the one tile it lies in
// if another map still shares them. Memory therefore grows with what particles wrote since they
// parted, not with particles x map size.
//
// Frame: the `map` frame. Cell (0, 0) has its lower-left corner at origin(); cell indices may be
// negative (the map grows in every direction), x along +x, y along +y, square cells of
// resolution() metres.

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include <vantage/grid/grid_geometry.hpp>
#include <vantage/grid/occupancy_grid.hpp>

namespace vantage::slam {

/// One map cell. hits <= visits; both are halved together when visits would overflow, which
/// keeps their ratio (the occupancy). The mean hit point is stored as an offset from the cell
/// centre in units of resolution / kMeanScale.
struct Cell {
  static constexpr int kMeanScale = 254;
  std::uint8_t hits = 0;
  std::uint8_t visits = 0;
  std::int8_t mean_x = 0;
  std::int8_t mean_y = 0;

  bool known() const { return visits > 0; }
  /// hits / visits in [0, 1], or -1 for a cell never observed.
  double occupancy() const { return visits ? static_cast<double>(hits) / visits : -1.0; }
  /// True when hits / visits > threshold (never for an unobserved cell).
  bool occupied(double threshold) const {
    return hits > 0 &&
           static_cast<float>(hits) > static_cast<float>(threshold) * static_cast<float>(visits);
  }
  /// Mean hit offset from the cell centre, in cells (each component in [-0.5, 0.5]).
  Eigen::Vector2d mean_offset() const {
    return {static_cast<double>(mean_x) / kMeanScale, static_cast<double>(mean_y) / kMeanScale};
  }

  /// A beam ended in this cell at `offset` (cells, from the cell centre).
  void add_hit(const Eigen::Vector2d& offset);
  /// A beam passed through this cell.
  void add_miss() {
    if (visits == UINT8_MAX) halve();
    ++visits;
  }
  /// Halves hits and visits (rounding up), keeping their ratio.
  void halve() {
    visits = static_cast<std::uint8_t>((visits + 1) / 2);
    hits = static_cast<std::uint8_t>((hits + 1) / 2);
  }
  bool operator==(const Cell&) const = default;
};
static_assert(sizeof(Cell) == 4);

/// Axis-aligned box of cells, max exclusive. Empty when min >= max on an axis.
struct CellBox {
  grid::CellIndex min{0, 0};
  grid::CellIndex max{0, 0};
  bool empty() const { return min.x >= max.x || min.y >= max.y; }
  int width() const { return max.x - min.x; }
  int height() const { return max.y - min.y; }
};

class TileMap {
 public:
  static constexpr int kTileBits = 4;  ///< a tile is 16 x 16 cells
  static constexpr int kTileSize = 1 << kTileBits;
  static constexpr int kBlockBits = 3;  ///< a block is 8 x 8 tiles
  static constexpr int kBlockTiles = 1 << kBlockBits;
  static constexpr int kBlockCellBits = kTileBits + kBlockBits;
  /// GMapping's fullness threshold: a cell with occupancy above it is occupied for matching.
  static constexpr double kDefaultOccupiedThreshold = 0.1;

  struct Tile {
    std::array<Cell, kTileSize * kTileSize> cells{};
    /// Bit x of row y is set when cells[y * kTileSize + x] is occupied (map's threshold).
    std::array<std::uint16_t, kTileSize> occupied_rows{};

    bool occupied(int lx, int ly) const { return (occupied_rows[ly] >> lx) & 1U; }
  };
  struct Block {
    std::array<std::shared_ptr<Tile>, kBlockTiles * kBlockTiles> tiles{};
  };

  /// An empty map of `resolution` metres per cell whose directory initially covers the
  /// rectangle [min, max] (metres, map frame); cell (0, 0) has its corner at `min`. Cells with
  /// occupancy above `occupied_threshold` count as occupied for matching.
  TileMap(double resolution, const Eigen::Vector2d& min, const Eigen::Vector2d& max,
          double occupied_threshold = kDefaultOccupiedThreshold);

  double resolution() const { return resolution_; }
  const Eigen::Vector2d& origin() const { return origin_; }
  double occupied_threshold() const { return occupied_threshold_; }

  grid::CellIndex cell_at(const Eigen::Vector2d& p) const {
    return {floor_int((p.x() - origin_.x()) / resolution_),
            floor_int((p.y() - origin_.y()) / resolution_)};
  }
  Eigen::Vector2d center(grid::CellIndex c) const {
    return {origin_.x() + (c.x + 0.5) * resolution_, origin_.y() + (c.y + 0.5) * resolution_};
  }

  /// The cell at index c; an unobserved cell outside the allocated area.
  const Cell& cell(grid::CellIndex c) const {
    const Tile* t = tile(c.x >> kTileBits, c.y >> kTileBits);
    return t ? t->cells[local_index(c.x, c.y)] : kUnknownCell;
  }
  bool occupied(grid::CellIndex c) const {
    const Tile* t = tile(c.x >> kTileBits, c.y >> kTileBits);
    return t && t->occupied(c.x & (kTileSize - 1), c.y & (kTileSize - 1));
  }

  /// Writes (each grows the directory and unshares the block and tile of the cell).
  void add_hit(grid::CellIndex c, const Eigen::Vector2d& offset);
  void add_miss(grid::CellIndex c);
  void set_cell(grid::CellIndex c, const Cell& value);

  /// Writes a sequence of cells through the tile of the previous write (cheap for rays). The
  /// writer must not outlive a copy, growth or assignment of its map.
  class Writer {
   public:
    explicit Writer(TileMap& map) : map_(map) {}
    void add_hit(grid::CellIndex c, const Eigen::Vector2d& offset) {
      Tile& t = tile_of(c);
      t.cells[local_index(c.x, c.y)].add_hit(offset);
      map_.update_bit(t, c.x, c.y);
    }
    void add_miss(grid::CellIndex c) {
      Tile& t = tile_of(c);
      t.cells[local_index(c.x, c.y)].add_miss();
      map_.update_bit(t, c.x, c.y);
    }
    void set_cell(grid::CellIndex c, const Cell& value) {
      Tile& t = tile_of(c);
      t.cells[local_index(c.x, c.y)] = value;
      map_.update_bit(t, c.x, c.y);
    }

   private:
    Tile& tile_of(grid::CellIndex c) {
      const int tx = c.x >> kTileBits;
      const int ty = c.y >> kTileBits;
      if (!tile_ || tx != tx_ || ty != ty_) {
        tx_ = tx;
        ty_ = ty;
        tile_ = &map_.mutable_tile(tx, ty);
      }
      return *tile_;
    }
    TileMap& map_;
    int tx_ = 0;
    int ty_ = 0;
    Tile* tile_ = nullptr;
  };

  /// The tile at tile coordinates (tx, ty) = (cell.x >> kTileBits, cell.y >> kTileBits), or
  /// nullptr where nothing has been written.
  const Tile* tile(int tx, int ty) const {
    const unsigned bx = static_cast<unsigned>((tx >> kBlockBits) - block_x0_);
    const unsigned by = static_cast<unsigned>((ty >> kBlockBits) - block_y0_);
    if (bx >= static_cast<unsigned>(blocks_w_) || by >= static_cast<unsigned>(blocks_h_)) {
      return nullptr;
    }
    const Block* b = directory_[by * static_cast<unsigned>(blocks_w_) + bx].get();
    if (!b) return nullptr;
    return b
        ->tiles[static_cast<std::size_t>(((ty & (kBlockTiles - 1)) << kBlockBits) |
                                         (tx & (kBlockTiles - 1)))]
        .get();
  }
  static std::size_t local_index(int x, int y) {
    return static_cast<std::size_t>(((y & (kTileSize - 1)) << kTileBits) | (x & (kTileSize - 1)));
  }

  /// Makes the directory cover the cells of `box` (it grows by whole blocks plus a margin).
  void reserve(const CellBox& box);

  /// Bounding box of the observed cells (visits > 0); empty for an empty map.
  CellBox known_bounds() const;
  /// The best estimate as an OccupancyGrid over known_bounds() (or an empty grid): -1 never
  /// observed, 100 where occupancy > occupied_threshold, 0 otherwise.
  grid::OccupancyGrid to_occupancy_grid(double occupied_threshold) const;

  /// Number of tiles this map references.
  std::size_t tile_count() const;
  /// Bytes of tile and block storage this map references (shared storage counted in full).
  std::size_t storage_bytes() const;
  /// The storage identity of the tile holding cell c (nullptr when none) and how many blocks
  /// share it; for tests and memory accounting.
  const void* tile_identity(grid::CellIndex c) const;
  long tile_use_count(grid::CellIndex c) const;

  /// Bytes of tile and block storage referenced by `maps`, storage shared between them
  /// counted once.
  static std::size_t shared_storage_bytes(const std::vector<const TileMap*>& maps);

  static constexpr Cell kUnknownCell{};

 private:
  static int floor_int(double v) { return static_cast<int>(std::floor(v)); }
  void grow_to(int bx_min, int by_min, int bx_max, int by_max);
  /// The tile at (tx, ty) for writing: grows the directory, allocates the tile or copies it
  /// (and its block) if another map shares it.
  Tile& mutable_tile(int tx, int ty);
  void update_bit(Tile& tile, int x, int y) const {
    const Cell& c = tile.cells[local_index(x, y)];
    const auto bit = static_cast<std::uint16_t>(1U << (x & (kTileSize - 1)));
    std::uint16_t& row = tile.occupied_rows[static_cast<std::size_t>(y & (kTileSize - 1))];
    if (c.hits > 0 && static_cast<float>(c.hits) > threshold_f_ * static_cast<float>(c.visits)) {
      row = static_cast<std::uint16_t>(row | bit);
    } else {
      row = static_cast<std::uint16_t>(row & ~bit);
    }
  }

  double resolution_;
  Eigen::Vector2d origin_;
  double occupied_threshold_;
  float threshold_f_;
  int block_x0_ = 0;  ///< block coordinates of directory_[0]
  int block_y0_ = 0;
  int blocks_w_ = 0;
  int blocks_h_ = 0;
  std::vector<std::shared_ptr<Block>> directory_;
};

/// Converts a fixed map (e.g. loaded with vantage::grid::load_map) to a TileMap for matching:
/// unknown cells stay unobserved, a value v in 0..100 becomes occupancy v / 100 with the hit
/// mean at the cell centre.
TileMap tile_map_from_occupancy_grid(const grid::OccupancyGrid& grid);

}  // namespace vantage::slam
