#pragma once
// TransformBuffer: the transforms between the named frames of the robot (map -> odom ->
// base_link -> laser, camera_link -> camera_rgb_optical_frame ...), as a tree in which every
// frame has at most one parent.
//
// An edge parent -> child holds parent_T_child: it maps coordinates in the child frame into the
// parent frame (metres, radians; a point p_child becomes parent_T_child * p_child). A dynamic
// edge keeps a time-ordered history (cache_duration long, counted back from its newest stamp);
// a static edge keeps its latest value for all time. A lookup walks the tree through the common
// ancestor, interpolating each dynamic edge between the samples that bracket the requested time
// (linear in translation, slerp in rotation).
//
// Thread safe: every method may be called from any thread. One mutex guards the buffer (a lookup
// holds it for about a microsecond), so a writer is never starved by a stream of lookups.

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include <vantage/base/pose2.hpp>
#include <vantage/base/result.hpp>
#include <vantage/base/time.hpp>

namespace vantage::tf {

enum class TfError {
  kInvalidOptions,       ///< an options struct failed validation
  kInvalidFrame,         ///< empty frame name, a name starting with '/', parent == child
  kInvalidTransform,     ///< non-finite values, or a rotation that is not orthonormal
  kUnknownFrame,         ///< a lookup names a frame the buffer has never seen
  kNotConnected,         ///< the frames are in two different trees
  kExtrapolationPast,    ///< the requested time is older than the data of an edge
  kExtrapolationFuture,  ///< the requested time is newer than the data of an edge
  kLoop,                 ///< the new edge would make a frame its own ancestor
  kSecondParent,         ///< the child already has another parent
  kStaticMismatch,       ///< an edge set static is now set dynamic, or the reverse
  kOldData,              ///< a dynamic sample older than the cache window of its edge
};

std::string_view to_string(TfError code);

struct TransformBufferOptions {
  /// History kept per dynamic edge, counted back from that edge's newest stamp.
  Duration cache_duration = std::chrono::seconds(10);
  /// Largest |R^T R - I| (Frobenius) accepted from set_transform as a rotation.
  double rotation_tolerance = 1e-6;

  Result<void, TfError> validate() const;
};

/// A lookup result: target_T_source at `stamp` (the resolved time of a Time() lookup).
struct StampedTransform {
  std::string target_frame;
  std::string source_frame;
  Time stamp;
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
};

class TransformBuffer {
 public:
  /// A buffer with the default options.
  TransformBuffer();
  static Result<std::unique_ptr<TransformBuffer>, TfError> create(
      const TransformBufferOptions& options);
  ~TransformBuffer();
  TransformBuffer(const TransformBuffer&) = delete;
  TransformBuffer& operator=(const TransformBuffer&) = delete;

  /// Adds parent_T_child at `stamp` (the edge parent -> child). `authority` names the sender
  /// (node name) for the debug views and error messages. A sample with a stamp already in the
  /// history replaces it. Rejected: invalid names or values, a second parent for `child`, a
  /// loop, a change of static/dynamic kind, dynamic data older than the cache window.
  Result<void, TfError> set_transform(std::string_view parent, std::string_view child, Time stamp,
                                      const Eigen::Isometry3d& parent_T_child, bool is_static,
                                      std::string_view authority = "default_authority");

  /// target_T_source at `time`: maps coordinates in `source_frame` into `target_frame`.
  /// Time() (zero) means the latest time common to every dynamic edge on the path; a path of
  /// static edges only is valid at any time.
  Result<Eigen::Isometry3d, TfError> lookup(std::string_view target_frame,
                                            std::string_view source_frame, Time time) const;
  /// The same, with the frames and the resolved time.
  Result<StampedTransform, TfError> lookup_stamped(std::string_view target_frame,
                                                   std::string_view source_frame, Time time) const;
  /// Time travel: target_T_source where the source is taken at `source_time` and the target at
  /// `target_time`, both through `fixed_frame` (a frame that does not move between the two
  /// times, e.g. odom or map). Each time follows the Time() rule on its own path.
  Result<Eigen::Isometry3d, TfError> lookup(std::string_view target_frame, Time target_time,
                                            std::string_view source_frame, Time source_time,
                                            std::string_view fixed_frame) const;
  /// The planar part of lookup(): x, y (metres) and the yaw of the rotation's x axis.
  Result<Pose2, TfError> lookup_pose2(std::string_view target_frame, std::string_view source_frame,
                                      Time time) const;

  /// The latest time at which every dynamic edge between the two frames has data; Time() when
  /// the path has no dynamic edge.
  Result<Time, TfError> latest_common_time(std::string_view target_frame,
                                           std::string_view source_frame) const;

  /// Whether lookup() would succeed; on failure `error` (if given) receives the message.
  bool can_transform(std::string_view target_frame, std::string_view source_frame, Time time,
                     std::string* error = nullptr) const;
  bool can_transform(std::string_view target_frame, Time target_time, std::string_view source_frame,
                     Time source_time, std::string_view fixed_frame,
                     std::string* error = nullptr) const;

  bool has_frame(std::string_view frame) const;
  /// The parent of `frame`; nullopt for a root or an unknown frame.
  std::optional<std::string> parent_of(std::string_view frame) const;
  /// Every known frame (parents and children), sorted by name.
  std::vector<std::string> frames() const;
  /// "Frame laser exists with parent base_link.\n" per frame that has a parent (sorted).
  std::string all_frames_as_string() const;
  /// Per child frame: parent, broadcaster, rate (Hz), most_recent_transform, oldest_transform
  /// (seconds) and buffer_length (seconds), in YAML (static edges: rate 10000, times 0).
  std::string all_frames_as_yaml() const;

  /// Drops every dynamic edge (history and parent link) and keeps the static ones, as tf2 does
  /// when time jumps backwards. Frames stay known.
  void clear();

  const TransformBufferOptions& options() const { return options_; }

 private:
  struct Sample {
    Time stamp;
    Eigen::Quaterniond rotation;
    Eigen::Vector3d translation;
  };
  struct Frame {
    std::string name;
    std::optional<std::size_t> parent;
    bool is_static = false;
    std::string authority;
    std::deque<Sample> history;  // oldest first; exactly one sample for a static edge
  };
  struct Path;

  explicit TransformBuffer(const TransformBufferOptions& options);

  std::optional<std::size_t> find(std::string_view name) const;
  std::size_t find_or_add(std::string_view name);
  Result<std::size_t, TfError> require(std::string_view name, std::string_view role) const;
  Result<Path, TfError> path(std::size_t target, std::size_t source) const;
  Time latest_common_time(const Path& path) const;
  Result<Eigen::Isometry3d, TfError> evaluate(const Path& path, Time time) const;
  Result<Eigen::Isometry3d, TfError> edge_at(const Frame& child, Time time, const Path& path) const;
  Result<StampedTransform, TfError> lookup_locked(std::string_view target_frame,
                                                  std::string_view source_frame, Time time) const;

  TransformBufferOptions options_;
  mutable std::mutex mutex_;
  std::vector<Frame> frames_;
  std::map<std::string, std::size_t, std::less<>> index_;
};

}  // namespace vantage::tf
