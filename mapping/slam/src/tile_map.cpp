#include <algorithm>
#include <climits>
#include <cmath>
#include <unordered_set>

#include <vantage/slam/tile_map.hpp>

namespace vantage::slam {
namespace {

// Blocks added on each side when the directory grows (GMapping enlarges by 10 m).
constexpr int kGrowMarginBlocks = 2;

int floor_div(int v, int bits) {
  return v >> bits;
}

}  // namespace

void Cell::add_hit(const Eigen::Vector2d& offset) {
  if (visits == UINT8_MAX) halve();
  ++visits;
  ++hits;
  const auto quantize = [](double v) {
    return static_cast<int>(std::clamp<long>(std::lround(v * kMeanScale), -127, 127));
  };
  const double n = hits;
  mean_x = static_cast<std::int8_t>(mean_x + std::lround((quantize(offset.x()) - mean_x) / n));
  mean_y = static_cast<std::int8_t>(mean_y + std::lround((quantize(offset.y()) - mean_y) / n));
}

TileMap::TileMap(double resolution, const Eigen::Vector2d& min, const Eigen::Vector2d& max,
                 double occupied_threshold)
    : resolution_(resolution),
      origin_(min),
      occupied_threshold_(occupied_threshold),
      threshold_f_(static_cast<float>(occupied_threshold)) {
  const int cells_x = std::max(1, static_cast<int>(std::ceil((max.x() - min.x()) / resolution)));
  const int cells_y = std::max(1, static_cast<int>(std::ceil((max.y() - min.y()) / resolution)));
  block_x0_ = 0;
  block_y0_ = 0;
  blocks_w_ = floor_div(cells_x - 1, kBlockCellBits) + 1;
  blocks_h_ = floor_div(cells_y - 1, kBlockCellBits) + 1;
  directory_.resize(static_cast<std::size_t>(blocks_w_) * static_cast<std::size_t>(blocks_h_));
}

void TileMap::grow_to(int bx_min, int by_min, int bx_max, int by_max) {
  const int nx0 = std::min(block_x0_, bx_min);
  const int ny0 = std::min(block_y0_, by_min);
  const int nx1 = std::max(block_x0_ + blocks_w_, bx_max + 1);
  const int ny1 = std::max(block_y0_ + blocks_h_, by_max + 1);
  if (nx0 == block_x0_ && ny0 == block_y0_ && nx1 == block_x0_ + blocks_w_ &&
      ny1 == block_y0_ + blocks_h_) {
    return;
  }
  // Grow with a margin on the sides that need it, so that a robot driving off the edge does not
  // reallocate the directory at every scan.
  const int gx0 = nx0 < block_x0_ ? nx0 - kGrowMarginBlocks : nx0;
  const int gy0 = ny0 < block_y0_ ? ny0 - kGrowMarginBlocks : ny0;
  const int gx1 = nx1 > block_x0_ + blocks_w_ ? nx1 + kGrowMarginBlocks : nx1;
  const int gy1 = ny1 > block_y0_ + blocks_h_ ? ny1 + kGrowMarginBlocks : ny1;
  const int w = gx1 - gx0;
  const int h = gy1 - gy0;
  std::vector<std::shared_ptr<Block>> grown(static_cast<std::size_t>(w) *
                                            static_cast<std::size_t>(h));
  for (int y = 0; y < blocks_h_; ++y) {
    for (int x = 0; x < blocks_w_; ++x) {
      const int gx = x + block_x0_ - gx0;
      const int gy = y + block_y0_ - gy0;
      grown[static_cast<std::size_t>(gy * w + gx)] =
          std::move(directory_[static_cast<std::size_t>(y * blocks_w_ + x)]);
    }
  }
  directory_ = std::move(grown);
  block_x0_ = gx0;
  block_y0_ = gy0;
  blocks_w_ = w;
  blocks_h_ = h;
}

void TileMap::reserve(const CellBox& box) {
  if (box.empty()) return;
  grow_to(floor_div(box.min.x, kBlockCellBits), floor_div(box.min.y, kBlockCellBits),
          floor_div(box.max.x - 1, kBlockCellBits), floor_div(box.max.y - 1, kBlockCellBits));
}

TileMap::Tile& TileMap::mutable_tile(int tx, int ty) {
  const int bx = tx >> kBlockBits;
  const int by = ty >> kBlockBits;
  if (bx < block_x0_ || by < block_y0_ || bx >= block_x0_ + blocks_w_ ||
      by >= block_y0_ + blocks_h_) {
    grow_to(bx, by, bx, by);
  }
  std::shared_ptr<Block>& block =
      directory_[static_cast<std::size_t>((by - block_y0_) * blocks_w_ + (bx - block_x0_))];
  if (!block) {
    block = std::make_shared<Block>();
  } else if (block.use_count() > 1) {
    block = std::make_shared<Block>(*block);
  }
  std::shared_ptr<Tile>& tile = block->tiles[static_cast<std::size_t>(
      ((ty & (kBlockTiles - 1)) << kBlockBits) | (tx & (kBlockTiles - 1)))];
  if (!tile) {
    tile = std::make_shared<Tile>();
  } else if (tile.use_count() > 1) {
    tile = std::make_shared<Tile>(*tile);
  }
  return *tile;
}

void TileMap::add_hit(grid::CellIndex c, const Eigen::Vector2d& offset) {
  Tile& t = mutable_tile(c.x >> kTileBits, c.y >> kTileBits);
  t.cells[local_index(c.x, c.y)].add_hit(offset);
  update_bit(t, c.x, c.y);
}

void TileMap::add_miss(grid::CellIndex c) {
  Tile& t = mutable_tile(c.x >> kTileBits, c.y >> kTileBits);
  t.cells[local_index(c.x, c.y)].add_miss();
  update_bit(t, c.x, c.y);
}

void TileMap::set_cell(grid::CellIndex c, const Cell& value) {
  Tile& t = mutable_tile(c.x >> kTileBits, c.y >> kTileBits);
  t.cells[local_index(c.x, c.y)] = value;
  update_bit(t, c.x, c.y);
}

CellBox TileMap::known_bounds() const {
  CellBox box{{INT_MAX, INT_MAX}, {INT_MIN, INT_MIN}};
  for (int by = 0; by < blocks_h_; ++by) {
    for (int bx = 0; bx < blocks_w_; ++bx) {
      const Block* block = directory_[static_cast<std::size_t>(by * blocks_w_ + bx)].get();
      if (!block) continue;
      for (int t = 0; t < kBlockTiles * kBlockTiles; ++t) {
        const Tile* tile = block->tiles[static_cast<std::size_t>(t)].get();
        if (!tile) continue;
        const int tx = ((bx + block_x0_) << kBlockBits) + (t & (kBlockTiles - 1));
        const int ty = ((by + block_y0_) << kBlockBits) + (t >> kBlockBits);
        for (int i = 0; i < kTileSize * kTileSize; ++i) {
          if (!tile->cells[static_cast<std::size_t>(i)].known()) continue;
          const int x = (tx << kTileBits) + (i & (kTileSize - 1));
          const int y = (ty << kTileBits) + (i >> kTileBits);
          box.min.x = std::min(box.min.x, x);
          box.min.y = std::min(box.min.y, y);
          box.max.x = std::max(box.max.x, x + 1);
          box.max.y = std::max(box.max.y, y + 1);
        }
      }
    }
  }
  if (box.min.x == INT_MAX) return CellBox{};
  return box;
}

grid::OccupancyGrid TileMap::to_occupancy_grid(double occupied_threshold) const {
  const CellBox box = known_bounds();
  grid::GridGeometry g;
  g.resolution = resolution_;
  g.origin = origin_ + resolution_ * Eigen::Vector2d(box.min.x, box.min.y);
  g.width = box.empty() ? 0 : box.width();
  g.height = box.empty() ? 0 : box.height();
  grid::OccupancyGrid out(g, grid::kUnknown);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const Cell& c = cell({box.min.x + x, box.min.y + y});
      if (!c.known()) continue;
      out.at({x, y}) = c.occupancy() > occupied_threshold ? grid::kOccupied : grid::kFree;
    }
  }
  return out;
}

std::size_t TileMap::tile_count() const {
  std::size_t n = 0;
  for (const auto& block : directory_) {
    if (!block) continue;
    for (const auto& tile : block->tiles) n += tile ? 1 : 0;
  }
  return n;
}

std::size_t TileMap::storage_bytes() const {
  std::size_t blocks = 0;
  for (const auto& block : directory_) blocks += block ? 1 : 0;
  return tile_count() * sizeof(Tile) + blocks * sizeof(Block) +
         directory_.size() * sizeof(std::shared_ptr<Block>);
}

std::size_t TileMap::shared_storage_bytes(const std::vector<const TileMap*>& maps) {
  std::unordered_set<const void*> seen;
  std::size_t bytes = 0;
  for (const TileMap* map : maps) {
    bytes += map->directory_.size() * sizeof(std::shared_ptr<Block>);
    for (const auto& block : map->directory_) {
      if (!block || !seen.insert(block.get()).second) continue;
      bytes += sizeof(Block);
      for (const auto& tile : block->tiles) {
        if (tile && seen.insert(tile.get()).second) bytes += sizeof(Tile);
      }
    }
  }
  return bytes;
}

const void* TileMap::tile_identity(grid::CellIndex c) const {
  return tile(c.x >> kTileBits, c.y >> kTileBits);
}

long TileMap::tile_use_count(grid::CellIndex c) const {
  const int tx = c.x >> kTileBits;
  const int ty = c.y >> kTileBits;
  const int bx = (tx >> kBlockBits) - block_x0_;
  const int by = (ty >> kBlockBits) - block_y0_;
  if (bx < 0 || by < 0 || bx >= blocks_w_ || by >= blocks_h_) return 0;
  const Block* block = directory_[static_cast<std::size_t>(by * blocks_w_ + bx)].get();
  if (!block) return 0;
  return block
      ->tiles[static_cast<std::size_t>(((ty & (kBlockTiles - 1)) << kBlockBits) |
                                       (tx & (kBlockTiles - 1)))]
      .use_count();
}

TileMap tile_map_from_occupancy_grid(const grid::OccupancyGrid& grid) {
  const grid::GridGeometry& g = grid.geometry;
  TileMap map(g.resolution, g.origin, g.max_corner());
  constexpr int kVisits = 100;
  TileMap::Writer writer(map);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const std::int8_t v = grid.at({x, y});
      if (v < 0) continue;
      Cell c;
      c.visits = kVisits;
      c.hits = static_cast<std::uint8_t>(std::clamp<int>(v, 0, 100) * kVisits / 100);
      writer.set_cell({x, y}, c);
    }
  }
  return map;
}

}  // namespace vantage::slam
