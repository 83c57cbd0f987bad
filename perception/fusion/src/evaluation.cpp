#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Core>

#include <vantage/perception/evaluation.hpp>

namespace vantage::perception {
namespace {

using Polygon = std::vector<Eigen::Vector2d>;

// Counter-clockwise corners of a box's footprint.
Polygon footprint(const Box3& b) {
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  const double hx = 0.5 * b.size.x(), hy = 0.5 * b.size.y();
  Polygon p;
  for (const auto& [x, y] : {std::pair{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}}) {
    p.emplace_back(b.center.x() + c * x - s * y, b.center.y() + s * x + c * y);
  }
  return p;
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

double area(const Polygon& p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) a += cross(p[i], p[(i + 1) % p.size()]);
  return 0.5 * std::abs(a);
}

// Sutherland-Hodgman: `subject` clipped by the convex counter-clockwise polygon `clip`.
Polygon clip_convex(Polygon subject, const Polygon& clip) {
  for (std::size_t i = 0; i < clip.size() && !subject.empty(); ++i) {
    const Eigen::Vector2d a = clip[i];
    const Eigen::Vector2d edge = clip[(i + 1) % clip.size()] - a;
    const auto side = [&](const Eigen::Vector2d& p) { return cross(edge, p - a); };
    Polygon out;
    for (std::size_t j = 0; j < subject.size(); ++j) {
      const Eigen::Vector2d p = subject[j];
      const Eigen::Vector2d q = subject[(j + 1) % subject.size()];
      const double sp = side(p), sq = side(q);
      if (sp >= 0.0) out.push_back(p);
      if ((sp >= 0.0) != (sq >= 0.0)) out.push_back(p + (q - p) * (sp / (sp - sq)));
    }
    subject = std::move(out);
  }
  return subject;
}

}  // namespace

double box_iou(const Box3& a, const Box3& b) {
  const double va = a.volume(), vb = b.volume();
  if (va <= 0.0 || vb <= 0.0) return 0.0;
  const double z0 = std::max(a.center.z() - 0.5 * a.size.z(), b.center.z() - 0.5 * b.size.z());
  const double z1 = std::min(a.center.z() + 0.5 * a.size.z(), b.center.z() + 0.5 * b.size.z());
  if (z1 <= z0) return 0.0;
  const Polygon overlap = clip_convex(footprint(a), footprint(b));
  const double inter = overlap.size() < 3 ? 0.0 : area(overlap) * (z1 - z0);
  const double uni = va + vb - inter;
  return uni > 0.0 ? inter / uni : 0.0;
}

bool center_within(const Eigen::Vector3d& point, const Box3& box, double margin) {
  const Eigen::Vector3d d = point - box.center;
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  const Eigen::Vector3d local(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  return (local.cwiseAbs() - box.size / 2.0).maxCoeff() <= margin;
}

EvaluationResult evaluate_objects(std::span<const FusedObject> fused,
                                  std::span<const GroundTruthObject> truth,
                                  const EvaluationOptions& options) {
  EvaluationResult r;
  std::vector<std::size_t> order(fused.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return fused[a].confidence > fused[b].confidence;
  });
  std::vector<bool> taken(truth.size(), false);
  std::vector<bool> matched(fused.size(), false);
  for (const std::size_t f : order) {
    double best = -1.0;
    std::size_t best_t = 0;
    for (std::size_t t = 0; t < truth.size(); ++t) {
      if (taken[t]) continue;
      if (options.match_class && fused[f].class_name != truth[t].class_name) continue;
      const double iou = box_iou(fused[f].box, truth[t].box);
      const bool overlaps = iou >= options.iou_threshold ||
                            (options.center_margin > 0.0 &&
                             center_within(fused[f].box.center, truth[t].box, options.center_margin));
      if (overlaps && iou > best) {
        best = iou;
        best_t = t;
      }
    }
    if (best >= 0.0) {
      taken[best_t] = true;
      matched[f] = true;
      r.matches.push_back({f, best_t, best});
    }
  }
  for (std::size_t f = 0; f < fused.size(); ++f) {
    if (!matched[f]) r.unmatched_fused.push_back(f);
  }
  for (std::size_t t = 0; t < truth.size(); ++t) {
    if (!taken[t]) r.unmatched_truth.push_back(t);
  }
  r.true_positives = r.matches.size();
  r.false_positives = r.unmatched_fused.size();
  r.false_negatives = r.unmatched_truth.size();
  const auto ratio = [](std::size_t num, std::size_t den) {
    return den == 0 ? 0.0 : static_cast<double>(num) / static_cast<double>(den);
  };
  r.precision = ratio(r.true_positives, r.true_positives + r.false_positives);
  r.recall = ratio(r.true_positives, r.true_positives + r.false_negatives);
  r.f1 =
      r.precision + r.recall > 0.0 ? 2.0 * r.precision * r.recall / (r.precision + r.recall) : 0.0;
  return r;
}

}  // namespace vantage::perception
