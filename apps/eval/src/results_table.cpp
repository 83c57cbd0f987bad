#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>

#include <fmt/format.h>

#include <vantage/eval/results_table.hpp>

namespace vantage::eval {

namespace {

constexpr std::array<Metric, 8> kMetrics = {{
    {"panoramas", "panoramas", 1},
    {"objects_detected", "objects found (lenient)", 2},
    {"objects_detected_iou", "objects found (strict)", 2},
    {"recall", "recall", 2},
    {"precision", "precision", 2},
    {"path_length_m", "distance (m)", 1},
    {"explored_area_m2", "explored (m²)", 0},
    {"sim_time_s", "time to stop (s)", 0},
}};

constexpr std::array<std::string_view, 5> kSettingKeys = {"world", "trial", "planner", "bins",
                                                          "seed"};

std::string setting_text(const MissionKey& key, std::string_view field) {
  if (field == "world") return key.world;
  if (field == "trial") return std::to_string(key.trial);
  if (field == "planner") return key.planner;
  if (field == "bins") return std::to_string(key.bins);
  return std::to_string(key.seed);
}

template <typename T>
void add_unique(std::vector<T>& list, const T& value) {
  if (std::find(list.begin(), list.end(), value) == list.end()) list.push_back(value);
}

// The distinct values of a setting over the missions, in order of first appearance.
std::vector<std::string> worlds_of(std::span<const MissionResult> missions) {
  std::vector<std::string> out;
  for (const auto& m : missions) add_unique(out, m.key.world);
  return out;
}

std::vector<int> bins_of(std::span<const MissionResult> missions) {
  std::vector<int> out;
  for (const auto& m : missions) add_unique(out, m.key.bins);
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<int> trials_of(std::span<const MissionResult> missions, const std::string& world) {
  std::vector<int> out;
  for (const auto& m : missions) {
    if (m.key.world == world) add_unique(out, m.key.trial);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The missions that are ok and match; a trial of 0 matches every trial.
std::vector<const MissionResult*> select(std::span<const MissionResult> missions,
                                         const std::string& world, int trial,
                                         const std::string& planner, std::optional<int> bins) {
  std::vector<const MissionResult*> out;
  for (const auto& m : missions) {
    if (!m.ok || m.key.world != world || m.key.planner != planner) continue;
    if (trial != 0 && m.key.trial != trial) continue;
    if (bins && m.key.bins != *bins) continue;
    out.push_back(&m);
  }
  return out;
}

std::string stop_reasons(std::span<const MissionResult* const> missions) {
  std::map<std::string, int> counts;
  for (const MissionResult* m : missions) {
    const std::string reason = m->summary.text("stop_reason");
    ++counts[reason.empty() ? "?" : reason];
  }
  std::string out;
  for (const auto& [reason, count] : counts) {
    out += fmt::format("{}{} {}", out.empty() ? "" : ", ", reason, count);
  }
  return out;
}

std::string method_label(const std::string& planner, int bins, bool several_bins) {
  return several_bins ? fmt::format("{} ({} bins)", planner, bins) : planner;
}

struct TableMetric {
  std::string key;
  std::string label;
  int decimals;
};

// The table's metrics: the final figures, then those at the comparison time.
std::vector<TableMetric> metrics_of(const TableContext& context) {
  std::vector<TableMetric> out;
  for (const Metric& m : kMetrics) out.push_back({std::string(m.key), std::string(m.label), m.decimals});
  if (context.compare_at_s) {
    const double t = *context.compare_at_s;
    out.push_back({figure_at_key("panoramas", t), fmt::format("panoramas at {:.0f} s", t), 1});
    out.push_back({figure_at_key("objects_detected", t),
                   fmt::format("found at {:.0f} s (lenient)", t), 2});
    out.push_back({figure_at_key("objects_detected_iou", t),
                   fmt::format("found at {:.0f} s (strict)", t), 2});
  }
  return out;
}

// The metrics the planners are compared on, with the rule and time of each.
std::vector<TableMetric> compared_metrics(const TableContext& context) {
  std::vector<TableMetric> out = {{"objects_detected", "lenient, at the end", 0},
                                  {"objects_detected_iou", "strict, at the end", 0}};
  if (context.compare_at_s) {
    const double t = *context.compare_at_s;
    out.push_back({figure_at_key("objects_detected", t), fmt::format("lenient, at {:.0f} s", t), 0});
    out.push_back(
        {figure_at_key("objects_detected_iou", t), fmt::format("strict, at {:.0f} s", t), 0});
  }
  return out;
}

void paper_section(std::string& out, std::span<const MissionResult> missions) {
  out += "## The seed paper beside ours\n\n";
  out +=
      "Mox, Cowley, Hsieh and Taylor, \"Evaluating the Effectiveness of Perspective Aware "
      "Planning with Panoramas\" (section IV): a real Scarab robot in the PERCH building, four "
      "trials with five COCO objects placed anew for each, faster_rcnn_resnet50_coco run on "
      "the imagery.\n\n";
  out +=
      "- **Table I** (panoramas captured per trial): CSQMI 8, 9, 8, 8; frontier 5, 6, 6, 6. "
      "Teleoperation logged images at regular intervals and captured no panoramas.\n";
  out +=
      "- **Fig. 3** (objects detected per method and trial) is a bar chart whose values the "
      "paper's text does not give; the text says that the teleoperated run detected the most, "
      "then CSQMI, then frontier (\"As expected, the ground truth run performed the best "
      "followed by our perspective aware planning approach and the near frontier method\").\n\n";
  const std::string world(kPaperWorld);
  bool any = false;
  for (const auto& m : missions) any = any || m.key.world == world;
  if (!any) {
    out += fmt::format("This evaluation ran no mission on {}, the world modelled on PERCH.\n\n",
                       world);
    return;
  }
  const std::vector<int> bins = bins_of(missions);
  const bool several_bins = bins.size() > 1;
  out += fmt::format(
      "Ours: world {} (modelled on PERCH; its placements are the trials), the trials of this "
      "evaluation, mean [95% CI] over the seeds; objects found by the lenient and the strict "
      "rule (see above).\n\n",
      world);
  out +=
      "| trial | method | paper: panoramas | ours: panoramas | paper: objects detected | "
      "ours: found (lenient) | ours: found (strict) | n |\n";
  out += "|---|---|---|---|---|---|---|---|\n";
  const std::vector<int> trials = trials_of(missions, world);
  for (const PaperTrial& paper : kPaperTableI) {
    if (std::find(trials.begin(), trials.end(), paper.trial) == trials.end()) continue;
    const auto rows = [&](const std::string& planner, std::string_view paper_name,
                          const std::string& paper_panoramas, std::string_view paper_objects) {
      for (const int b : bins) {
        const auto sel = select(missions, world, paper.trial, planner, b);
        const std::string ours_label = method_label(planner, b, several_bins);
        if (sel.empty()) {
          out += fmt::format("| {} | {} / {} | {} | not run | {} | not run | not run | 0 |\n",
                             paper.trial, paper_name, ours_label, paper_panoramas, paper_objects);
          continue;
        }
        out += fmt::format(
            "| {} | {} / {} | {} | {} | {} | {} | {} | {} |\n", paper.trial, paper_name, ours_label,
            paper_panoramas, format_mean_interval(mean_interval(values_of(sel, "panoramas")), 1),
            paper_objects,
            format_mean_interval(mean_interval(values_of(sel, "objects_detected")), 2),
            format_mean_interval(mean_interval(values_of(sel, "objects_detected_iou")), 2),
            sel.size());
      }
    };
    rows("csqmi", "CSQMI", std::to_string(paper.csqmi_panoramas), "in Fig. 3 only");
    rows("frontier", "frontier", std::to_string(paper.frontier_panoramas), "in Fig. 3 only");
    // Our teleop follows a route over the building's map with a panorama at each waypoint;
    // the paper's teleoperation logged single images at regular intervals.
    rows("teleop", "teleoperation", "no panoramas", "in Fig. 3 only (the most)");
  }
  out += "\n";
}

void ours_section(std::string& out, std::span<const MissionResult> missions,
                  const TableContext& context) {
  const std::vector<TableMetric> metrics = metrics_of(context);
  const std::vector<int> bins = bins_of(missions);
  const bool several_bins = bins.size() > 1;
  const std::vector<std::string> planners = planners_of(missions);
  out += "## Ours: per world, trial and planner\n\n";
  out +=
      "Mean [95% CI, Student t] over the seeds of the missions that finished; \"all\" pools "
      "the trials.\n\n";
  out += "| world | trial | planner |";
  if (several_bins) out += " bins |";
  out += " n |";
  for (const TableMetric& m : metrics) out += fmt::format(" {} |", m.label);
  out += " stop reasons |\n|";
  const std::size_t columns = 4 + (several_bins ? 1 : 0) + metrics.size() + 1;
  for (std::size_t i = 0; i < columns; ++i) out += "---|";
  out += "\n";
  for (const std::string& world : worlds_of(missions)) {
    std::vector<int> trials = trials_of(missions, world);
    if (trials.size() > 1) trials.push_back(0);
    for (const int trial : trials) {
      for (const std::string& planner : planners) {
        for (const int b : bins) {
          const auto sel = select(missions, world, trial, planner, b);
          bool planned = false;
          for (const auto& m : missions) {
            planned = planned || (m.key.world == world && m.key.planner == planner &&
                                  m.key.bins == b && (trial == 0 || m.key.trial == trial));
          }
          if (!planned) continue;
          out += fmt::format("| {} | {} | {} |", world, trial == 0 ? "all" : std::to_string(trial),
                             planner);
          if (several_bins) out += fmt::format(" {} |", b);
          out += fmt::format(" {} |", sel.size());
          for (const TableMetric& m : metrics) {
            out += fmt::format(
                " {} |", format_mean_interval(mean_interval(values_of(sel, m.key)), m.decimals));
          }
          out += fmt::format(" {} |\n", stop_reasons(sel));
        }
      }
    }
  }
  out += "\n";
}

void comparison_section(std::string& out, std::span<const MissionResult> missions,
                        const TableContext& context) {
  const auto planners = planners_of(missions);
  const auto pairs = planner_pairs(planners);
  out += "## Paired comparisons\n\n";
  if (pairs.empty()) {
    out += "One planner only: nothing to compare.\n\n";
    return;
  }
  out +=
      "Missions paired by world, trial, seed and bins; both must have finished. Difference = "
      "first planner − second. Paired t-test and Wilcoxon signed-rank test, two-sided; the "
      "Wilcoxon test drops zero differences and is exact below 50 non-zero pairs (normal "
      "approximation with tie and continuity correction above). n/a: fewer than two pairs, or "
      "differences all equal (no t statistic).\n\n";
  for (const auto& [a, b] : pairs) {
    out += fmt::format("### {} vs {}\n\n", a, b);
    out += fmt::format(
        "| world | bins | trial | objects found | pairs | mean {} − {} [95% CI] | paired t p | "
        "Wilcoxon p |\n",
        a, b);
    out += "|---|---|---|---|---|---|---|---|\n";
    bool any = false;
    for (const TableMetric& metric : compared_metrics(context)) {
      for (const Comparison& c : compare_planners(missions, a, b, metric.key)) {
        if (c.t.n == 0) continue;
        any = true;
        const std::string interval =
            c.t.n >= 2
                ? fmt::format("{:.2f} [{:.2f}, {:.2f}]", c.t.mean_difference, c.t.low, c.t.high)
                : fmt::format("{:.2f}", c.t.mean_difference);
        out += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {}{} |\n", c.world, c.bins,
                           c.trial ? std::to_string(*c.trial) : "all", metric.label, c.t.n,
                           interval, format_p(c.t.p), format_p(c.wilcoxon.p),
                           c.wilcoxon.n == 0  ? " (no non-zero difference)"
                           : c.wilcoxon.exact ? " (exact)"
                                              : " (normal)");
      }
    }
    if (!any) out += "| no pair of finished missions | | | | | | | |\n";
    out += "\n";
  }
}

}  // namespace

std::string csv_field(std::string_view text) {
  const bool quote = text.find_first_of(",\"\r\n") != std::string_view::npos ||
                     (!text.empty() && (std::isspace(static_cast<unsigned char>(text.front())) ||
                                        std::isspace(static_cast<unsigned char>(text.back()))));
  if (!quote) return std::string(text);
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

std::string results_csv(std::span<const MissionResult> missions) {
  std::vector<std::string> keys;
  for (const auto& m : missions) {
    if (!m.ok) continue;
    for (const auto& f : m.summary.scalars) add_unique(keys, f.key);
  }
  // The settings come first when no summary names them.
  for (auto it = kSettingKeys.rbegin(); it != kSettingKeys.rend(); ++it) {
    if (std::find(keys.begin(), keys.end(), *it) == keys.end()) {
      keys.insert(keys.begin(), std::string(*it));
    }
  }
  std::string out = "name,status";
  for (const auto& k : keys) out += "," + csv_field(k);
  out += fmt::format(",{},failure,log\n", kDetectionsPerMetre);
  for (const auto& m : missions) {
    out += csv_field(m.name) + (m.ok ? ",ok" : ",failed");
    for (const auto& k : keys) {
      const ScalarField* f = m.ok ? m.summary.find(k) : nullptr;
      std::string text;
      if (f != nullptr) {
        text = f->text;
      } else if (std::find(kSettingKeys.begin(), kSettingKeys.end(), k) != kSettingKeys.end()) {
        text = setting_text(m.key, k);
      }
      out += "," + csv_field(text);
    }
    std::string per_metre;
    if (m.ok) {
      const auto found = m.summary.number("objects_detected");
      const auto path = m.summary.number("path_length_m");
      if (found && path && *path > 0.0) per_metre = fmt::format("{:.6g}", *found / *path);
    }
    out += "," + per_metre + "," + csv_field(m.failure) + "," + csv_field(m.log.string()) + "\n";
  }
  return out;
}

std::span<const Metric> table_metrics() {
  return kMetrics;
}

std::vector<double> values_of(std::span<const MissionResult* const> missions,
                              std::string_view key) {
  std::vector<double> out;
  for (const MissionResult* m : missions) {
    if (!m->ok) continue;
    if (auto v = m->summary.number(key)) out.push_back(*v);
  }
  return out;
}

std::vector<std::string> planners_of(std::span<const MissionResult> missions) {
  std::vector<std::string> out;
  for (const auto& m : missions) add_unique(out, m.key.planner);
  return out;
}

std::vector<std::pair<std::string, std::string>> planner_pairs(
    std::span<const std::string> planners) {
  std::vector<std::pair<std::string, std::string>> pairs;
  const bool headline = std::find(planners.begin(), planners.end(), "csqmi") != planners.end() &&
                        std::find(planners.begin(), planners.end(), "frontier") != planners.end();
  if (headline) pairs.emplace_back("csqmi", "frontier");
  for (std::size_t i = 0; i < planners.size(); ++i) {
    for (std::size_t j = i + 1; j < planners.size(); ++j) {
      const bool is_headline = (planners[i] == "csqmi" && planners[j] == "frontier") ||
                               (planners[i] == "frontier" && planners[j] == "csqmi");
      if (!is_headline) pairs.emplace_back(planners[i], planners[j]);
    }
  }
  return pairs;
}

std::vector<Comparison> compare_planners(std::span<const MissionResult> missions,
                                         const std::string& a, const std::string& b,
                                         std::string_view metric) {
  std::vector<Comparison> out;
  for (const std::string& world : worlds_of(missions)) {
    for (const int bins : bins_of(missions)) {
      std::vector<int> trials = trials_of(missions, world);
      std::vector<std::optional<int>> scopes(trials.begin(), trials.end());
      if (trials.size() > 1) scopes.push_back(std::nullopt);
      for (const auto& trial : scopes) {
        Comparison c;
        c.world = world;
        c.bins = bins;
        c.trial = trial;
        c.a = a;
        c.b = b;
        c.metric = std::string(metric);
        // Pairs in order of (trial, seed).
        std::map<std::pair<int, std::uint64_t>,
                 std::pair<std::optional<double>, std::optional<double>>>
            pairs;
        for (const auto& m : missions) {
          if (!m.ok || m.key.world != world || m.key.bins != bins) continue;
          if (trial && m.key.trial != *trial) continue;
          if (m.key.planner != a && m.key.planner != b) continue;
          auto& slot = pairs[{m.key.trial, m.key.seed}];
          (m.key.planner == a ? slot.first : slot.second) = m.summary.number(metric);
        }
        for (const auto& [where, values] : pairs) {
          if (!values.first || !values.second) continue;
          c.a_values.push_back(*values.first);
          c.b_values.push_back(*values.second);
        }
        c.t = paired_t_test(c.a_values, c.b_values);
        c.wilcoxon = wilcoxon_signed_rank(c.a_values, c.b_values);
        out.push_back(std::move(c));
      }
    }
  }
  return out;
}

std::string table_markdown(std::span<const MissionResult> missions, const TableContext& context) {
  std::size_t ok = 0;
  std::set<std::string> detectors;
  for (const auto& m : missions) {
    ok += m.ok ? 1 : 0;
    if (m.ok && !m.summary.text("detector").empty()) detectors.insert(m.summary.text("detector"));
  }
  std::string out = "# Evaluation of the exploration planners\n\n";
  out += fmt::format("{} missions: {} finished, {} failed.", missions.size(), ok,
                     missions.size() - ok);
  if (!detectors.empty()) {
    std::string list;
    for (const auto& d : detectors) list += (list.empty() ? "" : ", ") + d;
    out += fmt::format(" Detector: {}.", list);
  }
  out += "\n\n";
  if (!context.command.empty()) out += fmt::format("```\n{}\n```\n\n", context.command);
  out +=
      "Objects found: fused objects matched one-to-one to ground-truth objects of the same "
      "class; *lenient* (summary.json's objects_detected): 3D IoU >= 0.25 or the fused centre "
      "within 0.25 m of the ground-truth box; *strict* (objects_detected_iou): 3D IoU >= 0.25 "
      "alone. Every figure per mission is in results.csv.\n\n";
  paper_section(out, missions);
  if (context.compare_at_s) {
    out += fmt::format(
        "Each mission runs until it ends by itself (or its budget); the figures \"at {:.0f} s\" "
        "are those it had at that simulated time (from its summary's timeline), a comparison "
        "at equal mission time.\n\n",
        *context.compare_at_s);
  }
  ours_section(out, missions, context);
  comparison_section(out, missions, context);
  if (ok < missions.size()) {
    out += "## Failed missions\n\n";
    for (const auto& m : missions) {
      if (m.ok) continue;
      out += fmt::format("- {}: {}", m.name, m.failure);
      out += m.log.empty() ? "\n" : fmt::format(" (log: {})\n", m.log.string());
    }
    out += "\n";
  }
  if (!context.plots.empty()) {
    out += "## Plots\n\n";
    for (const auto& p : context.plots) out += fmt::format("![{}]({})\n\n", p, p);
  }
  return out;
}

std::string format_mean_interval(const MeanInterval& m, int decimals) {
  if (m.n == 0 || !std::isfinite(m.mean)) return "n/a";
  if (m.n < 2 || !std::isfinite(m.low)) return fmt::format("{:.{}f}", m.mean, decimals);
  return fmt::format("{:.{}f} [{:.{}f}, {:.{}f}]", m.mean, decimals, m.low, decimals, m.high,
                     decimals);
}

std::string format_p(double p) {
  if (!std::isfinite(p)) return "n/a";
  if (p < 1e-6) return "< 1e-6";
  return fmt::format("{:.3g}", p);
}

}  // namespace vantage::eval
