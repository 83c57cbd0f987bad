#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include <vantage/slam/relations.hpp>

namespace vantage::slam {
namespace {

std::optional<double> to_double(std::string_view s) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

// Index of the element of sorted `times` nearest to t, if within tolerance.
std::optional<std::size_t> nearest(std::span<const double> times, double t, double tolerance) {
  const auto it = std::lower_bound(times.begin(), times.end(), t);
  std::optional<std::size_t> best;
  double best_d = tolerance;
  for (auto c : {it, it == times.begin() ? times.end() : std::prev(it)}) {
    if (c == times.end()) continue;
    const double d = std::abs(*c - t);
    if (d <= best_d) {
      best_d = d;
      best = static_cast<std::size_t>(c - times.begin());
    }
  }
  return best;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

std::string_view to_string(RelationsError code) {
  switch (code) {
    case RelationsError::kFile:
      return "file";
    case RelationsError::kMalformed:
      return "malformed line";
    case RelationsError::kNoOverlap:
      return "no overlap";
  }
  return "unknown";
}

RelationsResult<std::vector<Relation>> parse_relations(std::string_view text,
                                                       std::string_view origin) {
  std::vector<Relation> out;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    std::vector<std::string_view> tokens;
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
      const std::size_t start = i;
      while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
      if (i > start) tokens.push_back(line.substr(start, i - start));
    }
    if (tokens.empty() || tokens[0].front() == '#') continue;
    if (tokens.size() != 8) {
      return fail(RelationsError::kMalformed,
                  "{}:{}: a relation has 8 fields (t1 t2 x y z roll pitch yaw), got {}", origin,
                  line_no, tokens.size());
    }
    double v[8];
    for (std::size_t k = 0; k < 8; ++k) {
      const auto d = to_double(tokens[k]);
      if (!d || !std::isfinite(*d)) {
        return fail(RelationsError::kMalformed, "{}:{}: field {} is not a finite number: '{}'",
                    origin, line_no, k + 1, tokens[k]);
      }
      v[k] = *d;
    }
    out.push_back({v[0], v[1], Pose2{v[2], v[3], v[7]}, line_no});
  }
  return out;
}

RelationsResult<std::vector<Relation>> read_relations(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return fail(RelationsError::kFile, "{}: cannot open the relations file", path.string());
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return fail(RelationsError::kFile, "{}: read error", path.string());
  return parse_relations(text.str(), path.string());
}

std::optional<double> estimate_time_offset(std::span<const Relation> relations,
                                           std::span<const double> trajectory_times,
                                           double tolerance) {
  if (relations.empty() || trajectory_times.empty() || !(tolerance > 0.0)) return std::nullopt;
  std::vector<double> rel;
  rel.reserve(2 * relations.size());
  for (const Relation& r : relations) {
    rel.push_back(r.t1);
    rel.push_back(r.t2);
  }
  std::sort(rel.begin(), rel.end());
  rel.erase(std::unique(rel.begin(), rel.end()), rel.end());
  const auto [tmin, tmax] = std::minmax_element(trajectory_times.begin(), trajectory_times.end());
  const double dmin = rel.front() - *tmax;
  const double dmax = rel.back() - *tmin;
  // Histogram of all differences (relation time - trajectory time) in bins of one tolerance;
  // the best window of two bins holds the offset.
  const auto bins = static_cast<std::size_t>(std::floor((dmax - dmin) / tolerance)) + 2;
  if (bins > 100'000'000) return std::nullopt;
  std::vector<std::uint32_t> histogram(bins, 0);
  for (double r : rel) {
    for (double t : trajectory_times) {
      const auto b = static_cast<std::size_t>(std::floor((r - t - dmin) / tolerance));
      ++histogram[std::min(b, bins - 1)];
    }
  }
  std::size_t best = 0;
  std::uint32_t best_count = 0;
  for (std::size_t b = 0; b + 1 < bins; ++b) {
    const std::uint32_t c = histogram[b] + histogram[b + 1];
    if (c > best_count) {
      best_count = c;
      best = b;
    }
  }
  if (best_count == 0) return std::nullopt;
  const double coarse = dmin + static_cast<double>(best + 1) * tolerance;
  std::vector<double> residuals;
  for (double t : trajectory_times) {
    if (const auto i = nearest(rel, t + coarse, tolerance))
      residuals.push_back(rel[*i] - t - coarse);
  }
  if (residuals.empty()) return coarse;
  return coarse + median(std::move(residuals));
}

RelationsResult<RelationsReport> evaluate_relations(std::span<const Relation> relations,
                                                    std::span<const TimedPose> trajectory,
                                                    const RelationsOptions& options) {
  RelationsReport report;
  report.relations_total = relations.size();
  std::vector<TimedPose> sorted(trajectory.begin(), trajectory.end());
  std::sort(sorted.begin(), sorted.end(),
            [](const TimedPose& a, const TimedPose& b) { return a.timestamp < b.timestamp; });
  std::vector<double> times;
  times.reserve(sorted.size());
  for (const TimedPose& p : sorted) times.push_back(p.timestamp);

  std::optional<double> offset = options.time_offset;
  if (!offset) offset = estimate_time_offset(relations, times, options.tolerance);
  if (!offset) {
    return fail(RelationsError::kNoOverlap,
                "no trajectory timestamp lies within {} s of a relation timestamp for any time "
                "offset",
                options.tolerance);
  }
  report.time_offset = *offset;

  std::vector<double> trans, rot;
  for (const Relation& r : relations) {
    const auto i = nearest(times, r.t1 - *offset, options.tolerance);
    const auto j = nearest(times, r.t2 - *offset, options.tolerance);
    if (!i || !j) continue;
    if (*i == *j) {
      // Both ends on one pose: the relation cannot be measured on this trajectory.
      ++report.relations_same_pose;
      continue;
    }
    const Pose2 estimated = relative(sorted[*i].pose, sorted[*j].pose);
    trans.push_back(std::hypot(estimated.x - r.delta.x, estimated.y - r.delta.y));
    rot.push_back(std::abs(angle_diff(estimated.yaw, r.delta.yaw)) * 180.0 / std::numbers::pi);
  }
  if (trans.empty()) {
    return fail(RelationsError::kNoOverlap,
                "none of the {} relations has both ends within {} s of a trajectory pose (time "
                "offset {:.6f} s)",
                relations.size(), options.tolerance, *offset);
  }
  const auto mean_std = [](const std::vector<double>& v, double& mean, double& sd, double& max) {
    double sum = 0.0;
    for (double x : v) sum += x;
    mean = sum / static_cast<double>(v.size());
    double var = 0.0;
    for (double x : v) var += (x - mean) * (x - mean);
    sd = std::sqrt(var / static_cast<double>(v.size()));
    max = *std::max_element(v.begin(), v.end());
  };
  report.relations_used = trans.size();
  mean_std(trans, report.trans_mean, report.trans_std, report.trans_max);
  mean_std(rot, report.rot_mean_deg, report.rot_std_deg, report.rot_max_deg);
  double sq = 0.0;
  for (double x : trans) sq += x * x;
  report.trans_sq_mean = sq / static_cast<double>(trans.size());
  return report;
}

}  // namespace vantage::slam
