#include <utility>

#include <vantage/mapping/angle_grid_follower.hpp>

namespace vantage::mapping {

Result<AngleGridFollower, AngleGridError> AngleGridFollower::create(
    const AngleGridFollowerOptions& options) {
  if (options.max_pending < 1) {
    return fail(AngleGridError::kInvalidOptions, "angle grid follower: max_pending must be >= 1");
  }
  return AngleGridFollower(options);
}

void AngleGridFollower::hold(AngleGridUpdate update) {
  const std::uint64_t n = update.sequence;
  pending_.insert_or_assign(n, std::move(update));
  while (pending_.size() > options_.max_pending) {
    pending_.erase(pending_.begin());
    ++dropped_;
  }
}

void AngleGridFollower::drain() {
  while (!pending_.empty()) {
    auto it = pending_.begin();
    if (it->first <= grid_->last_sequence()) {
      pending_.erase(it);
      continue;
    }
    if (it->first != grid_->last_sequence() + 1) {
      needs_full_ = true;  // a gap: the missing updates only come back in a snapshot
      return;
    }
    if (!grid_->apply(it->second)) {
      needs_full_ = true;  // another layout, or a malformed tile
      pending_.erase(it);
      return;
    }
    pending_.erase(it);
  }
}

Result<FollowOutcome, AngleGridError> AngleGridFollower::receive(AngleGridUpdate update) {
  if (update.full) {
    if (!grid_ || !(grid_->layout() == update.layout)) {
      auto fresh = AngleGrid::for_layout(update.layout);
      if (!fresh) return std::unexpected(fresh.error());
      if (auto ok = fresh->apply(update); !ok) return std::unexpected(ok.error());
      grid_ = std::move(*fresh);
    } else {
      // apply() checks every tile before it touches the grid.
      if (auto ok = grid_->apply(update); !ok) return std::unexpected(ok.error());
    }
    needs_full_ = false;
    drain();
    return FollowOutcome::kApplied;
  }
  if (!grid_ || needs_full_) {
    if (grid_ && grid_->layout() == update.layout && update.sequence <= grid_->last_sequence()) {
      return FollowOutcome::kIgnored;
    }
    hold(std::move(update));
    return FollowOutcome::kHeld;
  }
  if (!(grid_->layout() == update.layout)) {
    needs_full_ = true;
    hold(std::move(update));
    return FollowOutcome::kHeld;
  }
  if (update.sequence <= grid_->last_sequence()) return FollowOutcome::kIgnored;
  if (update.sequence != grid_->last_sequence() + 1) {
    needs_full_ = true;
    hold(std::move(update));
    return FollowOutcome::kHeld;
  }
  if (auto ok = grid_->apply(update); !ok) return std::unexpected(ok.error());
  drain();
  return FollowOutcome::kApplied;
}

}  // namespace vantage::mapping
