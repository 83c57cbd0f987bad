#include <bit>
#include <cmath>

#include <vantage/convert/geometry.hpp>
#include <vantage/mapping/convert/angle_grid.hpp>

namespace vantage::convert {

vantage_msgs::msg::AngleGrid to_message(mapping::AngleGridUpdate update, Time stamp,
                                        const std::string& frame_id) {
  vantage_msgs::msg::AngleGrid m;
  m.header().stamp(to_time_msg(stamp));
  m.header().frame_id(frame_id);
  m.update_number(update.sequence);
  m.full(update.full);
  m.bins(static_cast<std::uint16_t>(update.layout.bins));
  m.resolution(update.layout.resolution);
  m.origin_x(update.layout.origin.x());
  m.origin_y(update.layout.origin.y());
  m.tile_size(static_cast<std::uint16_t>(update.layout.tile_size));
  m.log_odds_quantum(update.layout.log_odds_quantum);
  m.tiles().resize(update.tiles.size());
  for (std::size_t i = 0; i < update.tiles.size(); ++i) {
    mapping::AngleGridTile& t = update.tiles[i];
    auto& out = m.tiles()[i];
    out.x(t.x);
    out.y(t.y);
    out.log_odds(std::move(t.log_odds));
  }
  return m;
}

Result<mapping::AngleGridUpdate, AngleGridMessageError> from_message(
    const vantage_msgs::msg::AngleGrid& msg) {
  using E = AngleGridMessageError;
  const int bins = msg.bins();
  const int tile_size = msg.tile_size();
  if (bins < 1 || bins > 360 || tile_size < 4 || tile_size > 256 ||
      !std::has_single_bit(static_cast<unsigned>(tile_size)) || !(msg.resolution() > 0.0) ||
      !std::isfinite(msg.resolution()) || !std::isfinite(msg.origin_x()) ||
      !std::isfinite(msg.origin_y()) || !(msg.log_odds_quantum() > 0.0) ||
      !std::isfinite(msg.log_odds_quantum())) {
    return fail(E::kBadLayout,
                "angle grid message {}: bad layout (bins {}, resolution {}, origin ({}, {}), tile "
                "size {}, quantum {})",
                msg.update_number(), bins, msg.resolution(), msg.origin_x(), msg.origin_y(),
                tile_size, msg.log_odds_quantum());
  }
  mapping::AngleGridUpdate u;
  u.layout = {
      bins, msg.resolution(), {msg.origin_x(), msg.origin_y()}, tile_size, msg.log_odds_quantum()};
  u.sequence = msg.update_number();
  u.full = msg.full();
  const std::size_t values = static_cast<std::size_t>(tile_size) *
                             static_cast<std::size_t>(tile_size) * static_cast<std::size_t>(bins);
  u.tiles.reserve(msg.tiles().size());
  for (const auto& t : msg.tiles()) {
    if (t.log_odds().size() != values) {
      return fail(E::kBadTile, "angle grid message {}: tile ({}, {}) has {} values, expected {}",
                  msg.update_number(), t.x(), t.y(), t.log_odds().size(), values);
    }
    mapping::AngleGridTile tile;
    tile.x = t.x();
    tile.y = t.y();
    tile.log_odds.assign(t.log_odds().begin(), t.log_odds().end());
    u.tiles.push_back(std::move(tile));
  }
  return u;
}

}  // namespace vantage::convert
