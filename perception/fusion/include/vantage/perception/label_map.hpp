#pragma once
// Voxel label fusion of object proposals (object-discovery seed, Section 3.3).
//
// Space (frame `map`, metres) is cut into cubic voxels of `voxel_size`, kept in a hash map; a
// voxel carries the labels of the proposals that covered it, each with a confidence. A proposal
// is the set of voxels its 3D points fall in. For a new proposal:
//   - if less than `new_label_max_labelled` (5%) of its voxels carry any label, all its voxels
//     get a new label with `initial_confidence`;
//   - otherwise the label l that occurs in most of its voxels absorbs it: voxels of the proposal
//     that carry l gain `confidence_increment` (up to `max_confidence`), the others get l with
//     `initial_confidence`; in every voxel of the proposal each label other than l loses
//     `confidence_decrement` and is deleted from the voxel below `deletion_threshold`. A label
//     left in no voxel is deleted.
// Each label also keeps the views (view ids) and detections that supported it and the scores
// of the classes they named.
//
// The map also records which voxel columns (x, y) the camera has seen (any depth point with z in
// [observed_min_z, observed_max_z]): the label-uncertainty map treats never-seen columns as
// maximally uncertain.

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include <Eigen/Core>

#include <vantage/base/options_fwd.hpp>
#include <vantage/base/result.hpp>

namespace vantage::perception {

enum class FusionError {
  kInvalidOptions,  ///< an option is out of range or inconsistent
  kInvalidInput,    ///< images of the wrong type or size
  kWrite,           ///< an output file cannot be written
};

std::string_view to_string(FusionError code);

template <typename T>
using FusionResult = Result<T, FusionError>;

struct VoxelKey {
  std::int32_t x = 0;
  std::int32_t y = 0;
  std::int32_t z = 0;
  constexpr auto operator<=>(const VoxelKey&) const = default;
};

struct VoxelKeyHash {
  std::size_t operator()(const VoxelKey& k) const {
    // Large odd multipliers (Teschner et al. 2003) mix the three coordinates.
    return (static_cast<std::size_t>(static_cast<std::uint32_t>(k.x)) * 73856093u) ^
           (static_cast<std::size_t>(static_cast<std::uint32_t>(k.y)) * 19349663u) ^
           (static_cast<std::size_t>(static_cast<std::uint32_t>(k.z)) * 83492791u);
  }
};

using LabelId = std::uint32_t;

struct LabelConfidence {
  LabelId label = 0;
  float confidence = 0.0f;
};

/// The labels of one voxel. At most kCapacity labels: adding one to a full voxel replaces its
/// least confident label.
class VoxelLabels {
 public:
  static constexpr std::size_t kCapacity = 4;

  std::span<const LabelConfidence> entries() const { return {entries_.data(), size_}; }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  /// The confidence of a label in this voxel, or 0 when it does not carry it.
  float confidence(LabelId label) const;

 private:
  friend class LabelMap;
  std::array<LabelConfidence, kCapacity> entries_{};
  std::size_t size_ = 0;
};

struct FusionOptions {
  double voxel_size = 0.05;              ///< metres
  double new_label_max_labelled = 0.05;  ///< labelled fraction below which a label is new
  double initial_confidence = 0.3;
  double confidence_increment = 0.2;
  double confidence_decrement = 0.2;
  double deletion_threshold = 0.1;  ///< a voxel's label below this confidence is deleted
  double max_confidence = 1.0;
  int min_proposal_voxels = 3;   ///< proposals with fewer voxels are ignored
  double observed_min_z = -0.1;  ///< metres, band of depth points that mark columns seen
  double observed_max_z = 2.0;

  /// The ranges of schema(), then deletion_threshold < initial_confidence <= max_confidence
  /// and observed_min_z < observed_max_z.
  FusionResult<void> validate() const;
  /// Names, ranges, units and descriptions of the options (parameters "fusion.*").
  static const options::Schema<FusionOptions>& schema();
};

/// One 2D detection brought into 3D: its points in the map frame.
struct Proposal {
  std::int64_t view_id = 0;  ///< frame or panorama it came from
  std::string class_name;
  double score = 1.0;
  std::vector<Eigen::Vector3d> points;  ///< metres, frame `map`
};

enum class FusionRule {
  kNewLabel,  ///< too little of it was labelled: a new label
  kAbsorbed,  ///< the most frequent existing label took it
  kRejected,  ///< fewer than min_proposal_voxels voxels: ignored
};

struct IntegrationResult {
  FusionRule rule = FusionRule::kRejected;
  LabelId label = 0;                    ///< the new or absorbing label (0 when rejected)
  std::size_t voxels = 0;               ///< distinct voxels of the proposal
  std::size_t labelled_voxels = 0;      ///< of them, voxels that already carried a label
  std::size_t entries_deleted = 0;      ///< (voxel, label) entries deleted below the threshold
  std::vector<LabelId> labels_deleted;  ///< labels that no longer exist afterwards
};

/// What the map knows about one label besides its voxels.
struct LabelInfo {
  LabelId id = 0;
  std::size_t voxels = 0;                      ///< voxels carrying the label
  std::map<std::string, double> class_scores;  ///< summed detection scores per class name
  std::set<std::int64_t> views;                ///< views that supported it
  int detections = 0;                          ///< proposals it was created from or absorbed
};

class LabelMap {
 public:
  using VoxelTable = std::unordered_map<VoxelKey, VoxelLabels, VoxelKeyHash>;

  static FusionResult<LabelMap> create(const FusionOptions& options);

  /// Fuses one proposal (the rule above). Points with a non-finite coordinate are ignored.
  IntegrationResult integrate(const Proposal& proposal);
  /// The same for a proposal given as voxels (duplicates are ignored).
  IntegrationResult integrate_voxels(std::int64_t view_id, std::string_view class_name,
                                     double score, std::span<const VoxelKey> voxels);
  /// Marks the columns of depth points (map frame) as seen by the camera.
  void observe(std::span<const Eigen::Vector3d> points);

  VoxelKey key_of(const Eigen::Vector3d& p) const;
  Eigen::Vector3d center_of(const VoxelKey& k) const;
  /// The labels of a voxel, or nullptr for a voxel without any.
  const VoxelLabels* find(const VoxelKey& k) const;
  const LabelInfo* label(LabelId id) const;
  /// Whether the camera has seen the voxel column (x, y).
  bool column_observed(std::int32_t x, std::int32_t y) const;

  const VoxelTable& voxels() const { return voxels_; }
  const std::map<LabelId, LabelInfo>& labels() const { return labels_; }
  /// Seen columns, packed as (x << 32) | (uint32) y; see column_observed().
  const std::unordered_set<std::int64_t>& observed_columns() const { return observed_; }
  const FusionOptions& options() const { return options_; }

  static std::int64_t pack_column(std::int32_t x, std::int32_t y) {
    return (static_cast<std::int64_t>(x) << 32) |
           static_cast<std::int64_t>(static_cast<std::uint32_t>(y));
  }

 private:
  explicit LabelMap(const FusionOptions& options) : options_(options) {}
  void add_entry(VoxelLabels& voxel, LabelId label, float confidence, IntegrationResult& result);
  void release(LabelId label, IntegrationResult& result);
  void mark_observed(const VoxelKey& k);

  FusionOptions options_;
  VoxelTable voxels_;
  std::map<LabelId, LabelInfo> labels_;
  std::unordered_set<std::int64_t> observed_;
  LabelId next_label_ = 1;
};

}  // namespace vantage::perception
