#pragma once
// Object-level evaluation of fused objects against the ground-truth objects of a world.
//
// A fused object matches a ground-truth object when their 3D IoU is at least `iou_threshold`
// (0.25), or with `center_margin` when the fused centre lies in the grown ground-truth box, and,
// with `match_class`, they have the same class. Matching is one-to-one and greedy:
// fused objects in decreasing confidence each take the unmatched ground-truth object of highest
// IoU. precision = TP / (TP + FP), recall = TP / (TP + FN), F1 their harmonic mean; each is 0
// when its denominator is 0.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include <vantage/perception/objects.hpp>

namespace vantage::perception {

struct GroundTruthObject {
  std::string id;
  std::string class_name;
  Box3 box;  ///< map frame, may be rotated about z
};

/// 3D intersection over union of two boxes rotated about z (exact: the footprints are
/// intersected as convex polygons, the heights as intervals).
double box_iou(const Box3& a, const Box3& b);

struct EvaluationOptions {
  double iou_threshold = 0.25;
  bool match_class = true;
  /// Metres; > 0: a fused object whose centre lies inside the ground-truth box grown by this
  /// margin on every side also matches, whatever its IoU (thin objects, a TV or a racket, have
  /// a low IoU with any box a few voxels thick). 0: IoU only.
  double center_margin = 0.0;
};

/// True when `point` lies inside `box` grown by `margin` metres on every side.
bool center_within(const Eigen::Vector3d& point, const Box3& box, double margin);

struct ObjectMatch {
  std::size_t fused = 0;  ///< index into the fused objects
  std::size_t truth = 0;  ///< index into the ground truth
  double iou = 0.0;
};

struct EvaluationResult {
  std::size_t true_positives = 0;
  std::size_t false_positives = 0;
  std::size_t false_negatives = 0;
  double precision = 0.0;
  double recall = 0.0;
  double f1 = 0.0;
  std::vector<ObjectMatch> matches;
  std::vector<std::size_t> unmatched_fused;
  std::vector<std::size_t> unmatched_truth;
};

EvaluationResult evaluate_objects(std::span<const FusedObject> fused,
                                  std::span<const GroundTruthObject> truth,
                                  const EvaluationOptions& options);

}  // namespace vantage::perception
