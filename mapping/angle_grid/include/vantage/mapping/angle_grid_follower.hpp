#pragma once
// AngleGridFollower: rebuilds a remote angle grid, bit for bit, from the updates its mapper
// sends: full snapshots (AngleGrid::export_full, republished now and then) and numbered
// incremental updates (AngleGrid::export_changes), in whatever order they arrive.
//
// Until the first full snapshot, incremental updates are held (at most max_pending, the oldest
// dropped first). A full snapshot numbered k replaces the grid (a new layout is taken as it
// comes); held updates numbered <= k are dropped, as the snapshot contains them, and k + 1,
// k + 2 ... are applied in order. From then on update last + 1 is applied at once, an update
// numbered <= last is a duplicate and ignored, and one further ahead means some were lost: it is
// held, and the follower waits for the next full snapshot (needs_full()). An incremental update
// of another layout (the mapper restarted with other options) also waits for a full snapshot.

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>

#include <vantage/base/result.hpp>
#include <vantage/mapping/angle_grid.hpp>

namespace vantage::mapping {

struct AngleGridFollowerOptions {
  /// Incremental updates held while waiting for a full snapshot, >= 1.
  std::size_t max_pending = 256;
};

enum class FollowOutcome {
  kApplied,  ///< the update (and any held ones it unblocked) is in the grid
  kHeld,     ///< kept until a full snapshot makes it applicable
  kIgnored,  ///< a duplicate, or older than the grid
};

class AngleGridFollower {
 public:
  static Result<AngleGridFollower, AngleGridError> create(
      const AngleGridFollowerOptions& options = {});

  /// Takes one update. Errors (a layout no grid can have, a malformed tile) leave the follower
  /// as it was.
  Result<FollowOutcome, AngleGridError> receive(AngleGridUpdate update);

  /// The rebuilt grid: nothing before the first full snapshot.
  const AngleGrid* grid() const { return grid_ ? &*grid_ : nullptr; }
  /// A grid exists and no update is known to be missing.
  bool synchronised() const { return grid_.has_value() && !needs_full_; }
  /// Updates were lost (or the layout changed): only a full snapshot brings the grid up to date.
  bool needs_full() const { return !grid_.has_value() || needs_full_; }
  /// Number of the last update in the grid (0 before the first).
  std::uint64_t last_sequence() const { return grid_ ? grid_->last_sequence() : 0; }
  std::size_t pending_count() const { return pending_.size(); }
  /// Held updates discarded because max_pending was reached.
  std::uint64_t dropped_count() const { return dropped_; }

 private:
  explicit AngleGridFollower(const AngleGridFollowerOptions& options) : options_(options) {}
  void hold(AngleGridUpdate update);
  // Applies held updates that follow the grid, drops those it already contains.
  void drain();

  AngleGridFollowerOptions options_;
  std::optional<AngleGrid> grid_;
  std::map<std::uint64_t, AngleGridUpdate> pending_;
  bool needs_full_ = false;
  std::uint64_t dropped_ = 0;
};

}  // namespace vantage::mapping
