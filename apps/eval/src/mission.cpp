#include <array>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <vantage/eval/mission.hpp>

namespace vantage::eval {

namespace {

std::optional<double> parse_number(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

// A scalar node that is a number: plain (not quoted) and numeric.
std::optional<double> number_of(const YAML::Node& node) {
  if (!node || !node.IsScalar() || node.Tag() == "!") return std::nullopt;
  return parse_number(node.Scalar());
}

double number_or(const YAML::Node& node, double fallback) {
  return number_of(node).value_or(fallback);
}

}  // namespace

std::string run_name(const MissionKey& key) {
  std::string world = std::filesystem::path(key.world).filename().string();
  if (world.empty()) world = std::filesystem::path(key.world).parent_path().filename().string();
  std::string name =
      fmt::format("{}_{}_t{}_b{}_s{}", world, key.planner, key.trial, key.bins, key.seed);
  for (char& c : name) {
    const bool kept =
        std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
    if (!kept) c = '_';
  }
  return name;
}

const ScalarField* Summary::find(std::string_view key) const {
  for (const auto& f : scalars) {
    if (f.key == key) return &f;
  }
  return nullptr;
}

std::optional<double> Summary::number(std::string_view key) const {
  const ScalarField* f = find(key);
  if (f == nullptr || !f->number) return std::nullopt;
  return parse_number(f->text);
}

std::string Summary::text(std::string_view key) const {
  const ScalarField* f = find(key);
  return f == nullptr ? std::string() : f->text;
}

EvalResult<Summary> parse_summary(const std::string& json) {
  YAML::Node root;
  try {
    root = YAML::Load(json);
  } catch (const YAML::Exception& e) {
    return fail(EvalError::kParse, "not JSON: {}", e.what());
  }
  if (!root.IsMap()) return fail(EvalError::kParse, "not a JSON object");
  Summary s;
  try {
    for (const auto& entry : root) {
      const std::string key = entry.first.as<std::string>();
      const YAML::Node& value = entry.second;
      if (value.IsNull()) {
        s.scalars.push_back({key, "", false, true});
      } else if (value.IsScalar()) {
        s.scalars.push_back({key, value.Scalar(), number_of(value).has_value(), false});
      }
    }
    if (const YAML::Node captures = root["captures"]; captures && captures.IsSequence()) {
      for (const auto& c : captures) {
        Capture capture;
        capture.id = static_cast<std::int64_t>(number_or(c["id"], 0.0));
        capture.x = number_or(c["x"], 0.0);
        capture.y = number_or(c["y"], 0.0);
        capture.yaw = number_or(c["yaw"], 0.0);
        capture.time_s = number_or(c["time_s"], 0.0);
        s.captures.push_back(capture);
      }
    }
    if (const YAML::Node objects = root["objects"]; objects && objects.IsSequence()) {
      for (const auto& o : objects) {
        ObjectOutcome outcome;
        if (o["id"] && o["id"].IsScalar()) outcome.id = o["id"].Scalar();
        if (o["class"] && o["class"].IsScalar()) outcome.class_name = o["class"].Scalar();
        outcome.found = o["found"] && o["found"].IsScalar() && o["found"].as<bool>(false);
        if (auto iou = number_of(o["iou"])) outcome.iou = *iou;
        if (const YAML::Node views = o["panoramas"]; views && views.IsSequence()) {
          for (const auto& v : views) {
            if (auto id = number_of(v)) outcome.panoramas.push_back(static_cast<std::int64_t>(*id));
          }
        }
        s.objects.push_back(std::move(outcome));
      }
    }
    if (const YAML::Node timeline = root["timeline"]; timeline && timeline.IsSequence()) {
      for (const auto& point : timeline) {
        if (!point.IsMap()) continue;
        const auto t = number_of(point["time_s"]);
        if (!t) continue;
        for (const auto& field : point) {
          const std::string name = field.first.as<std::string>();
          if (name == "time_s") continue;
          if (auto v = number_of(field.second)) s.timeline[name].push_back({*t, *v});
        }
      }
      for (auto& [name, points] : s.timeline) {
        std::stable_sort(points.begin(), points.end(), [](const TimePoint& a, const TimePoint& b) {
          return a.time_s < b.time_s;
        });
      }
    }
  } catch (const YAML::Exception& e) {
    return fail(EvalError::kParse, "unexpected structure: {}", e.what());
  }
  return s;
}

EvalResult<Summary> read_summary(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(EvalError::kRead, "cannot read {}", path.string());
  std::ostringstream text;
  text << in.rdbuf();
  auto s = parse_summary(text.str());
  if (!s) return fail(EvalError::kParse, "{}: {}", path.string(), s.error().message);
  return s;
}

std::string figure_at_key(std::string_view field, double time_s) {
  return fmt::format("{}_at_{:.0f}s", field, time_s);
}

std::span<const std::string_view> figures_at_fields() {
  static constexpr std::array<std::string_view, 4> kFields = {
      "objects_detected", "objects_detected_iou", "panoramas", "explored_area_m2"};
  return kFields;
}

void add_figures_at(Summary& s, double time_s) {
  for (const std::string_view field : figures_at_fields()) {
    const auto series = s.timeline.find(std::string(field));
    if (series == s.timeline.end()) continue;
    double value = 0.0;
    for (const TimePoint& p : series->second) {
      if (p.time_s > time_s) break;
      value = p.value;
    }
    const std::string key = figure_at_key(field, time_s);
    std::erase_if(s.scalars, [&](const ScalarField& f) { return f.key == key; });
    s.scalars.push_back({key, fmt::format("{}", value), true, false});
  }
}

std::vector<TimePoint> panoramas_over_time(const Summary& s) {
  std::vector<double> times;
  for (const auto& c : s.captures) times.push_back(c.time_s);
  std::sort(times.begin(), times.end());
  std::vector<TimePoint> steps;
  for (std::size_t i = 0; i < times.size(); ++i) {
    steps.push_back({times[i], static_cast<double>(i + 1)});
  }
  return steps;
}

std::vector<TimePoint> objects_found_over_time(const Summary& s) {
  const double end = s.number("sim_time_s").value_or(0.0);
  std::vector<double> times;
  for (const auto& o : s.objects) {
    if (!o.found) continue;
    double first = std::numeric_limits<double>::infinity();
    for (const std::int64_t view : o.panoramas) {
      for (const auto& c : s.captures) {
        if (c.id == view) first = std::min(first, c.time_s);
      }
    }
    times.push_back(std::isfinite(first) ? first : end);
  }
  std::sort(times.begin(), times.end());
  std::vector<TimePoint> steps;
  for (std::size_t i = 0; i < times.size(); ++i) {
    steps.push_back({times[i], static_cast<double>(i + 1)});
  }
  return steps;
}

}  // namespace vantage::eval
