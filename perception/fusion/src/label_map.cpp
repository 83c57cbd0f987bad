#include <algorithm>
#include <cmath>
#include <unordered_map>

#include <vantage/base/options.hpp>
#include <vantage/perception/label_map.hpp>

namespace vantage::perception {

std::string_view to_string(FusionError code) {
  switch (code) {
    case FusionError::kInvalidOptions:
      return "invalid options";
    case FusionError::kInvalidInput:
      return "invalid input";
    case FusionError::kWrite:
      return "write failed";
  }
  return "unknown";
}

float VoxelLabels::confidence(LabelId label) const {
  for (const LabelConfidence& e : entries()) {
    if (e.label == label) return e.confidence;
  }
  return 0.0f;
}

const options::Schema<FusionOptions>& FusionOptions::schema() {
  using O = FusionOptions;
  static const options::Schema<O> s = [] {
    options::Schema<O> o;
    o.add("voxel_size", &O::voxel_size, {0.005, 1.0}, "m", "Voxel edge")
        .add("new_label_max_labelled", &O::new_label_max_labelled, {0.0, 1.0}, "",
             "Labelled fraction of a proposal below which it gets a new label (seed: 5%)")
        .add("initial_confidence", &O::initial_confidence, {0.0, 1.0}, "",
             "Confidence of a newly given label")
        .add("confidence_increment", &O::confidence_increment, {0.0, 1.0, true}, "",
             "Gain of a voxel's absorbing label")
        .add("confidence_decrement", &O::confidence_decrement, {0.0, 1.0, true}, "",
             "Loss of the other labels in those voxels")
        .add("deletion_threshold", &O::deletion_threshold, {0.0, 1.0}, "",
             "A voxel's label below this confidence is deleted")
        .add("max_confidence", &O::max_confidence, {0.0, 1.0}, "", "Confidence ceiling")
        .add("min_proposal_voxels", &O::min_proposal_voxels, {1, 1000000}, "",
             "Proposals with fewer voxels are ignored")
        .add("observed_min_z", &O::observed_min_z, {-10.0, 10.0}, "m",
             "Lowest depth point that marks its column seen")
        .add("observed_max_z", &O::observed_max_z, {-10.0, 10.0}, "m",
             "Highest depth point that marks its column seen");
    return o;
  }();
  return s;
}

FusionResult<void> FusionOptions::validate() const {
  if (auto e = schema().check_fields(*this)) {
    return fail(FusionError::kInvalidOptions, "fusion.{}", *e);
  }
  if (!(deletion_threshold < initial_confidence && initial_confidence <= max_confidence)) {
    return fail(FusionError::kInvalidOptions,
                "fusion: need 0 <= deletion_threshold ({}) < initial_confidence ({}) <= "
                "max_confidence ({})",
                deletion_threshold, initial_confidence, max_confidence);
  }
  if (!(observed_min_z < observed_max_z)) {
    return fail(FusionError::kInvalidOptions,
                "fusion: need observed_min_z ({}) < observed_max_z ({})", observed_min_z,
                observed_max_z);
  }
  return {};
}

FusionResult<LabelMap> LabelMap::create(const FusionOptions& options) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  return LabelMap(options);
}

VoxelKey LabelMap::key_of(const Eigen::Vector3d& p) const {
  const double s = options_.voxel_size;
  return {static_cast<std::int32_t>(std::floor(p.x() / s)),
          static_cast<std::int32_t>(std::floor(p.y() / s)),
          static_cast<std::int32_t>(std::floor(p.z() / s))};
}

Eigen::Vector3d LabelMap::center_of(const VoxelKey& k) const {
  const double s = options_.voxel_size;
  return {(k.x + 0.5) * s, (k.y + 0.5) * s, (k.z + 0.5) * s};
}

const VoxelLabels* LabelMap::find(const VoxelKey& k) const {
  const auto it = voxels_.find(k);
  return it == voxels_.end() ? nullptr : &it->second;
}

const LabelInfo* LabelMap::label(LabelId id) const {
  const auto it = labels_.find(id);
  return it == labels_.end() ? nullptr : &it->second;
}

bool LabelMap::column_observed(std::int32_t x, std::int32_t y) const {
  return observed_.contains(pack_column(x, y));
}

void LabelMap::mark_observed(const VoxelKey& k) {
  const double z = (k.z + 0.5) * options_.voxel_size;
  if (z >= options_.observed_min_z && z <= options_.observed_max_z) {
    observed_.insert(pack_column(k.x, k.y));
  }
}

void LabelMap::observe(std::span<const Eigen::Vector3d> points) {
  for (const Eigen::Vector3d& p : points) {
    if (!p.allFinite() || p.z() < options_.observed_min_z || p.z() > options_.observed_max_z) {
      continue;
    }
    const VoxelKey k = key_of(p);
    observed_.insert(pack_column(k.x, k.y));
  }
}

// One voxel fewer for `label`; the label disappears with its last voxel.
void LabelMap::release(LabelId label, IntegrationResult& result) {
  const auto it = labels_.find(label);
  if (it == labels_.end()) return;
  if (--it->second.voxels == 0) {
    labels_.erase(it);
    result.labels_deleted.push_back(label);
  }
}

void LabelMap::add_entry(VoxelLabels& voxel, LabelId label, float confidence,
                         IntegrationResult& result) {
  if (voxel.size_ == VoxelLabels::kCapacity) {
    auto weakest = std::min_element(voxel.entries_.begin(), voxel.entries_.end(),
                                    [](const LabelConfidence& a, const LabelConfidence& b) {
                                      return a.confidence < b.confidence;
                                    });
    release(weakest->label, result);
    *weakest = {label, confidence};
  } else {
    voxel.entries_[voxel.size_++] = {label, confidence};
  }
  ++labels_[label].voxels;
}

IntegrationResult LabelMap::integrate(const Proposal& proposal) {
  std::vector<VoxelKey> keys;
  keys.reserve(proposal.points.size());
  for (const Eigen::Vector3d& p : proposal.points) {
    if (!p.allFinite()) continue;
    // Neighbouring pixels mostly fall in the same voxel: drop repeats before sorting.
    const VoxelKey k = key_of(p);
    if (keys.empty() || keys.back() != k) keys.push_back(k);
  }
  return integrate_voxels(proposal.view_id, proposal.class_name, proposal.score, keys);
}

IntegrationResult LabelMap::integrate_voxels(std::int64_t view_id, std::string_view class_name,
                                             double score, std::span<const VoxelKey> voxels) {
  std::vector<VoxelKey> keys(voxels.begin(), voxels.end());
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());

  IntegrationResult result;
  result.voxels = keys.size();
  if (keys.size() < static_cast<std::size_t>(options_.min_proposal_voxels)) return result;

  // Count, per existing label, the proposal's voxels that carry it.
  struct Vote {
    std::size_t voxels = 0;
    double confidence = 0.0;
  };
  std::unordered_map<LabelId, Vote> votes;
  for (const VoxelKey& k : keys) {
    const VoxelLabels* v = find(k);
    if (v == nullptr || v->empty()) continue;
    ++result.labelled_voxels;
    for (const LabelConfidence& e : v->entries()) {
      Vote& vote = votes[e.label];
      ++vote.voxels;
      vote.confidence += e.confidence;
    }
  }

  const auto initial = static_cast<float>(options_.initial_confidence);
  const double labelled_fraction =
      static_cast<double>(result.labelled_voxels) / static_cast<double>(keys.size());
  LabelId target = 0;
  if (votes.empty() || labelled_fraction < options_.new_label_max_labelled) {
    result.rule = FusionRule::kNewLabel;
    target = next_label_++;
    labels_[target].id = target;
    for (const VoxelKey& k : keys) {
      add_entry(voxels_[k], target, initial, result);
      mark_observed(k);
    }
  } else {
    result.rule = FusionRule::kAbsorbed;
    // Most voxels first, then the larger summed confidence, then the older label.
    auto best = votes.begin();
    for (auto it = votes.begin(); it != votes.end(); ++it) {
      const Vote& a = it->second;
      const Vote& b = best->second;
      if (a.voxels > b.voxels || (a.voxels == b.voxels && a.confidence > b.confidence) ||
          (a.voxels == b.voxels && a.confidence == b.confidence && it->first < best->first)) {
        best = it;
      }
    }
    target = best->first;
    const auto increment = static_cast<float>(options_.confidence_increment);
    const auto decrement = static_cast<float>(options_.confidence_decrement);
    const auto ceiling = static_cast<float>(options_.max_confidence);
    const auto floor = static_cast<float>(options_.deletion_threshold);
    for (const VoxelKey& k : keys) {
      VoxelLabels& v = voxels_[k];
      // Weaken and delete the other labels first, so a full voxel has room for the target.
      std::size_t kept = 0;
      bool has_target = false;
      for (std::size_t i = 0; i < v.size_; ++i) {
        LabelConfidence e = v.entries_[i];
        if (e.label == target) {
          e.confidence = std::min(ceiling, e.confidence + increment);
          has_target = true;
        } else {
          e.confidence -= decrement;
          if (e.confidence < floor) {
            ++result.entries_deleted;
            release(e.label, result);
            continue;
          }
        }
        v.entries_[kept++] = e;
      }
      v.size_ = kept;
      if (!has_target) add_entry(v, target, initial, result);
      mark_observed(k);
    }
  }

  result.label = target;
  LabelInfo& info = labels_[target];
  info.id = target;
  info.views.insert(view_id);
  info.class_scores[std::string(class_name)] += score;
  ++info.detections;
  return result;
}

}  // namespace vantage::perception
