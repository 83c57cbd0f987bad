#include "vantage/tf/transform_buffer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <mutex>

#include <fmt/format.h>

namespace vantage::tf {

namespace {

void check_invariant(bool condition, const char* what) {
  if (condition) return;
  std::fprintf(stderr, "vantage::tf invariant violated: %s\n", what);
  std::abort();
}

std::string format_duration(Duration d) {
  return fmt::format("{:.9f}", to_seconds(d));
}

Result<void, TfError> validate_frame_name(std::string_view name, std::string_view role) {
  if (name.empty()) return fail(TfError::kInvalidFrame, "{} frame name is empty", role);
  if (name.front() == '/') {
    return fail(TfError::kInvalidFrame, "{} frame '{}' starts with '/' (tf frame ids never do)",
                role, name);
  }
  return {};
}

Eigen::Isometry3d make_isometry(const Eigen::Quaterniond& rotation,
                                const Eigen::Vector3d& translation) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = rotation.toRotationMatrix();
  t.translation() = translation;
  return t;
}

}  // namespace

std::string_view to_string(TfError code) {
  switch (code) {
    case TfError::kInvalidOptions:
      return "invalid options";
    case TfError::kInvalidFrame:
      return "invalid frame";
    case TfError::kInvalidTransform:
      return "invalid transform";
    case TfError::kUnknownFrame:
      return "unknown frame";
    case TfError::kNotConnected:
      return "frames not connected";
    case TfError::kExtrapolationPast:
      return "extrapolation into the past";
    case TfError::kExtrapolationFuture:
      return "extrapolation into the future";
    case TfError::kLoop:
      return "loop";
    case TfError::kSecondParent:
      return "second parent";
    case TfError::kStaticMismatch:
      return "static/dynamic mismatch";
    case TfError::kOldData:
      return "old data";
  }
  return "unknown error";
}

Result<void, TfError> TransformBufferOptions::validate() const {
  if (cache_duration <= Duration::zero()) {
    return fail(TfError::kInvalidOptions, "cache_duration must be positive, got {} s",
                format_duration(cache_duration));
  }
  if (!(rotation_tolerance > 0.0) || !std::isfinite(rotation_tolerance)) {
    return fail(TfError::kInvalidOptions, "rotation_tolerance must be positive and finite, got {}",
                rotation_tolerance);
  }
  return {};
}

// The edges between two frames: source_edges are the child frames from the source up to (not
// including) the common ancestor, target_edges the same from the target.
struct TransformBuffer::Path {
  std::string_view target_name;
  std::string_view source_name;
  std::size_t ancestor = 0;
  std::vector<std::size_t> source_edges;
  std::vector<std::size_t> target_edges;
};

TransformBuffer::TransformBuffer() : TransformBuffer(TransformBufferOptions{}) {}

TransformBuffer::TransformBuffer(const TransformBufferOptions& options) : options_(options) {}

TransformBuffer::~TransformBuffer() = default;

Result<std::unique_ptr<TransformBuffer>, TfError> TransformBuffer::create(
    const TransformBufferOptions& options) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  return std::unique_ptr<TransformBuffer>(new TransformBuffer(options));
}

std::optional<std::size_t> TransformBuffer::find(std::string_view name) const {
  const auto it = index_.find(name);
  if (it == index_.end()) return std::nullopt;
  return it->second;
}

std::size_t TransformBuffer::find_or_add(std::string_view name) {
  if (auto id = find(name)) return *id;
  const std::size_t id = frames_.size();
  Frame frame;
  frame.name = std::string(name);
  frames_.push_back(std::move(frame));
  index_.emplace(std::string(name), id);
  return id;
}

Result<std::size_t, TfError> TransformBuffer::require(std::string_view name,
                                                      std::string_view role) const {
  if (auto ok = validate_frame_name(name, role); !ok) return std::unexpected(ok.error());
  if (auto id = find(name)) return *id;
  return fail(TfError::kUnknownFrame, "{} frame '{}' does not exist", role, name);
}

Result<void, TfError> TransformBuffer::set_transform(std::string_view parent,
                                                     std::string_view child, Time stamp,
                                                     const Eigen::Isometry3d& parent_T_child,
                                                     bool is_static, std::string_view authority) {
  if (auto ok = validate_frame_name(parent, "parent"); !ok) return ok;
  if (auto ok = validate_frame_name(child, "child"); !ok) return ok;
  if (parent == child) {
    return fail(TfError::kInvalidFrame, "transform from '{}' to itself (authority '{}')", child,
                authority);
  }
  const Eigen::Matrix3d rotation = parent_T_child.linear();
  const Eigen::Vector3d translation = parent_T_child.translation();
  if (!rotation.allFinite() || !translation.allFinite()) {
    return fail(TfError::kInvalidTransform,
                "transform {} -> {} at {} (authority '{}') has non-finite values", parent, child,
                stamp.to_string(), authority);
  }
  const double orthonormal_error =
      (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).norm();
  if (orthonormal_error > options_.rotation_tolerance || rotation.determinant() <= 0.0) {
    return fail(
        TfError::kInvalidTransform,
        "transform {} -> {} at {} (authority '{}') is not a rotation: |R^T R - I| = {:.3g}, "
        "det R = {:.6f}",
        parent, child, stamp.to_string(), authority, orthonormal_error, rotation.determinant());
  }

  std::lock_guard lock(mutex_);
  const std::optional<std::size_t> existing_child = find(child);
  const std::optional<std::size_t> existing_parent = find(parent);
  if (existing_child && frames_[*existing_child].parent) {
    const Frame& c = frames_[*existing_child];
    const Frame& p = frames_[*c.parent];
    if (p.name != parent) {
      return fail(TfError::kSecondParent,
                  "frame '{}' already has parent '{}' (authority '{}'); rejected the second "
                  "parent '{}' (authority '{}')",
                  child, p.name, c.authority, parent, authority);
    }
    if (c.is_static != is_static) {
      return fail(TfError::kStaticMismatch,
                  "edge {} -> {} is {} (authority '{}'); rejected a {} transform (authority '{}')",
                  parent, child, c.is_static ? "static" : "dynamic", c.authority,
                  is_static ? "static" : "dynamic", authority);
    }
    if (!is_static && stamp < c.history.back().stamp - options_.cache_duration) {
      return fail(TfError::kOldData,
                  "transform {} -> {} at {} (authority '{}') is {} s older than the newest ({}), "
                  "beyond the cache of {} s",
                  parent, child, stamp.to_string(), authority,
                  format_duration(c.history.back().stamp - stamp),
                  c.history.back().stamp.to_string(), format_duration(options_.cache_duration));
    }
  } else if (existing_child && existing_parent) {
    // A new edge between two known frames closes a loop when the child is an ancestor of the
    // parent.
    std::vector<std::size_t> chain{*existing_parent};
    while (frames_[chain.back()].parent && chain.back() != *existing_child) {
      chain.push_back(*frames_[chain.back()].parent);
      check_invariant(chain.size() <= frames_.size(), "the frame tree has a loop");
    }
    if (chain.back() == *existing_child) {
      std::string route;
      for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
        if (!route.empty()) route += " -> ";
        route += frames_[*it].name;
      }
      return fail(TfError::kLoop,
                  "edge {} -> {} (authority '{}') would close a loop: '{}' is already an "
                  "ancestor of '{}' ({})",
                  parent, child, authority, child, parent, route);
    }
  }

  const std::size_t parent_id = find_or_add(parent);
  const std::size_t child_id = find_or_add(child);
  Frame& frame = frames_[child_id];
  const Sample sample{stamp, Eigen::Quaterniond(rotation).normalized(), translation};
  if (!frame.parent) {
    frame.parent = parent_id;
    frame.is_static = is_static;
    frame.history.clear();
  }
  frame.authority = std::string(authority);
  auto& history = frame.history;
  if (is_static) {
    history.assign(1, sample);
    return {};
  }
  if (history.empty() || history.back().stamp < stamp) {
    history.push_back(sample);
  } else {
    const auto it = std::lower_bound(history.begin(), history.end(), stamp,
                                     [](const Sample& s, Time t) { return s.stamp < t; });
    if (it != history.end() && it->stamp == stamp) {
      *it = sample;
    } else {
      history.insert(it, sample);
    }
  }
  const Time oldest_kept = history.back().stamp - options_.cache_duration;
  while (history.front().stamp < oldest_kept) history.pop_front();
  return {};
}

Result<TransformBuffer::Path, TfError> TransformBuffer::path(std::size_t target,
                                                             std::size_t source) const {
  auto chain = [&](std::size_t frame) {
    std::vector<std::size_t> c{frame};
    while (frames_[c.back()].parent) {
      c.push_back(*frames_[c.back()].parent);
      check_invariant(c.size() <= frames_.size(), "the frame tree has a loop");
    }
    return c;
  };
  const std::vector<std::size_t> s = chain(source);
  const std::vector<std::size_t> t = chain(target);
  Path p;
  p.target_name = frames_[target].name;
  p.source_name = frames_[source].name;
  if (s.back() != t.back()) {
    return fail(TfError::kNotConnected,
                "frames '{}' and '{}' are not connected: '{}' is in the tree rooted at '{}', "
                "'{}' in the tree rooted at '{}'",
                p.target_name, p.source_name, p.target_name, frames_[t.back()].name, p.source_name,
                frames_[s.back()].name);
  }
  std::size_t i = s.size() - 1;
  std::size_t j = t.size() - 1;
  while (i > 0 && j > 0 && s[i - 1] == t[j - 1]) {
    --i;
    --j;
  }
  p.ancestor = s[i];
  p.source_edges.assign(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(i));
  p.target_edges.assign(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(j));
  return p;
}

Time TransformBuffer::latest_common_time(const Path& path) const {
  std::optional<Time> common;
  for (const auto* edges : {&path.source_edges, &path.target_edges}) {
    for (std::size_t id : *edges) {
      const Frame& f = frames_[id];
      if (f.is_static) continue;
      const Time newest = f.history.back().stamp;
      if (!common || newest < *common) common = newest;
    }
  }
  return common.value_or(Time());
}

Result<Eigen::Isometry3d, TfError> TransformBuffer::edge_at(const Frame& child, Time time,
                                                            const Path& path) const {
  const auto& history = child.history;
  check_invariant(!history.empty() && child.parent.has_value(), "edge without data");
  if (child.is_static) return make_isometry(history.front().rotation, history.front().translation);
  const Sample& oldest = history.front();
  const Sample& newest = history.back();
  const std::string_view parent_name = frames_[*child.parent].name;
  if (time < oldest.stamp) {
    return fail(TfError::kExtrapolationPast,
                "lookup of '{}' <- '{}' at {} would require extrapolation {} s into the past: "
                "edge {} -> {} has data from {} to {}",
                path.target_name, path.source_name, time.to_string(),
                format_duration(oldest.stamp - time), parent_name, child.name,
                oldest.stamp.to_string(), newest.stamp.to_string());
  }
  if (time > newest.stamp) {
    return fail(TfError::kExtrapolationFuture,
                "lookup of '{}' <- '{}' at {} would require extrapolation {} s into the future: "
                "edge {} -> {} has data from {} to {}",
                path.target_name, path.source_name, time.to_string(),
                format_duration(time - newest.stamp), parent_name, child.name,
                oldest.stamp.to_string(), newest.stamp.to_string());
  }
  const auto after = std::upper_bound(history.begin(), history.end(), time,
                                      [](Time t, const Sample& s) { return t < s.stamp; });
  const Sample& a = *std::prev(after);
  if (a.stamp == time || after == history.end()) return make_isometry(a.rotation, a.translation);
  const Sample& b = *after;
  const double ratio = static_cast<double>((time - a.stamp).count()) /
                       static_cast<double>((b.stamp - a.stamp).count());
  return make_isometry(a.rotation.slerp(ratio, b.rotation),
                       a.translation + ratio * (b.translation - a.translation));
}

Result<Eigen::Isometry3d, TfError> TransformBuffer::evaluate(const Path& path, Time time) const {
  auto to_ancestor =
      [&](const std::vector<std::size_t>& edges) -> Result<Eigen::Isometry3d, TfError> {
    Eigen::Isometry3d ancestor_T_frame = Eigen::Isometry3d::Identity();
    for (std::size_t id : edges) {
      auto edge = edge_at(frames_[id], time, path);
      if (!edge) return std::unexpected(edge.error());
      ancestor_T_frame = *edge * ancestor_T_frame;
    }
    return ancestor_T_frame;
  };
  auto ancestor_T_source = to_ancestor(path.source_edges);
  if (!ancestor_T_source) return ancestor_T_source;
  auto ancestor_T_target = to_ancestor(path.target_edges);
  if (!ancestor_T_target) return ancestor_T_target;
  return ancestor_T_target->inverse(Eigen::Isometry) * *ancestor_T_source;
}

Result<StampedTransform, TfError> TransformBuffer::lookup_locked(std::string_view target_frame,
                                                                 std::string_view source_frame,
                                                                 Time time) const {
  auto target = require(target_frame, "target");
  if (!target) return std::unexpected(target.error());
  auto source = require(source_frame, "source");
  if (!source) return std::unexpected(source.error());
  auto p = path(*target, *source);
  if (!p) return std::unexpected(p.error());
  const Time resolved = time.is_zero() ? latest_common_time(*p) : time;
  auto transform = evaluate(*p, resolved);
  if (!transform) return std::unexpected(transform.error());
  return StampedTransform{std::string(target_frame), std::string(source_frame), resolved,
                          *transform};
}

Result<StampedTransform, TfError> TransformBuffer::lookup_stamped(std::string_view target_frame,
                                                                  std::string_view source_frame,
                                                                  Time time) const {
  std::lock_guard lock(mutex_);
  return lookup_locked(target_frame, source_frame, time);
}

Result<Eigen::Isometry3d, TfError> TransformBuffer::lookup(std::string_view target_frame,
                                                           std::string_view source_frame,
                                                           Time time) const {
  auto stamped = lookup_stamped(target_frame, source_frame, time);
  if (!stamped) return std::unexpected(stamped.error());
  return stamped->transform;
}

Result<Eigen::Isometry3d, TfError> TransformBuffer::lookup(std::string_view target_frame,
                                                           Time target_time,
                                                           std::string_view source_frame,
                                                           Time source_time,
                                                           std::string_view fixed_frame) const {
  std::lock_guard lock(mutex_);
  auto fixed_T_source = lookup_locked(fixed_frame, source_frame, source_time);
  if (!fixed_T_source) return std::unexpected(fixed_T_source.error());
  auto fixed_T_target = lookup_locked(fixed_frame, target_frame, target_time);
  if (!fixed_T_target) return std::unexpected(fixed_T_target.error());
  return fixed_T_target->transform.inverse(Eigen::Isometry) * fixed_T_source->transform;
}

Result<Pose2, TfError> TransformBuffer::lookup_pose2(std::string_view target_frame,
                                                     std::string_view source_frame,
                                                     Time time) const {
  auto transform = lookup(target_frame, source_frame, time);
  if (!transform) return std::unexpected(transform.error());
  return Pose2::from_isometry3(*transform);
}

Result<Time, TfError> TransformBuffer::latest_common_time(std::string_view target_frame,
                                                          std::string_view source_frame) const {
  std::lock_guard lock(mutex_);
  auto target = require(target_frame, "target");
  if (!target) return std::unexpected(target.error());
  auto source = require(source_frame, "source");
  if (!source) return std::unexpected(source.error());
  auto p = path(*target, *source);
  if (!p) return std::unexpected(p.error());
  return latest_common_time(*p);
}

bool TransformBuffer::can_transform(std::string_view target_frame, std::string_view source_frame,
                                    Time time, std::string* error) const {
  auto result = lookup_stamped(target_frame, source_frame, time);
  if (!result && error) *error = result.error().message;
  return result.has_value();
}

bool TransformBuffer::can_transform(std::string_view target_frame, Time target_time,
                                    std::string_view source_frame, Time source_time,
                                    std::string_view fixed_frame, std::string* error) const {
  auto result = lookup(target_frame, target_time, source_frame, source_time, fixed_frame);
  if (!result && error) *error = result.error().message;
  return result.has_value();
}

bool TransformBuffer::has_frame(std::string_view frame) const {
  std::lock_guard lock(mutex_);
  return find(frame).has_value();
}

std::optional<std::string> TransformBuffer::parent_of(std::string_view frame) const {
  std::lock_guard lock(mutex_);
  const auto id = find(frame);
  if (!id || !frames_[*id].parent) return std::nullopt;
  return frames_[*frames_[*id].parent].name;
}

std::vector<std::string> TransformBuffer::frames() const {
  std::lock_guard lock(mutex_);
  std::vector<std::string> names;
  names.reserve(index_.size());
  for (const auto& [name, id] : index_) names.push_back(name);
  return names;
}

std::string TransformBuffer::all_frames_as_string() const {
  std::lock_guard lock(mutex_);
  std::string out;
  for (const auto& [name, id] : index_) {
    const Frame& f = frames_[id];
    if (f.parent)
      out += fmt::format("Frame {} exists with parent {}.\n", name, frames_[*f.parent].name);
  }
  return out;
}

std::string TransformBuffer::all_frames_as_yaml() const {
  std::lock_guard lock(mutex_);
  std::string out;
  for (const auto& [name, id] : index_) {
    const Frame& f = frames_[id];
    if (!f.parent) continue;
    double rate = 10000.0;
    double newest = 0.0;
    double oldest = 0.0;
    if (!f.is_static) {
      newest = f.history.back().stamp.seconds();
      oldest = f.history.front().stamp.seconds();
      rate = newest > oldest ? static_cast<double>(f.history.size() - 1) / (newest - oldest) : 0.0;
    }
    out += fmt::format(
        "{}:\n  parent: '{}'\n  broadcaster: '{}'\n  rate: {:.3f}\n  most_recent_transform: "
        "{:.6f}\n  oldest_transform: {:.6f}\n  buffer_length: {:.3f}\n",
        name, frames_[*f.parent].name, f.authority, rate, newest, oldest, newest - oldest);
  }
  return out;
}

void TransformBuffer::clear() {
  std::lock_guard lock(mutex_);
  for (Frame& f : frames_) {
    if (f.parent && !f.is_static) {
      f.parent.reset();
      f.history.clear();
      f.authority.clear();
    }
  }
}

}  // namespace vantage::tf
