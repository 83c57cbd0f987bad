#pragma once
// One mission of an evaluation: its settings, its name, and what its summary.json (written by
// `vantage explore`, see apps/vantage/mission_report.hpp) says. The summary is read
// generically: every scalar field is kept in file order, so that fields added to summary.json
// later reach results.csv without a change here; captures, objects and an optional timeline
// are read for the curves over time.

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <vantage/base/result.hpp>

namespace vantage::eval {

enum class EvalError { kParse, kRead, kWrite };
template <typename T>
using EvalResult = Result<T, EvalError>;

/// What a mission of the grid is run with (the rest is common to the evaluation).
struct MissionKey {
  std::string world;  ///< a shipped world's name or a world folder
  int trial = 1;
  std::string planner;
  int bins = 8;
  std::uint64_t seed = 1;

  auto operator<=>(const MissionKey&) const = default;
};

/// `<world>_<planner>_t<trial>_b<bins>_s<seed>`, with the world's folder name for a path and
/// characters other than letters, digits, '-', '_' and '.' replaced by '_'.
std::string run_name(const MissionKey& key);

/// A scalar of summary.json: its text as written (strings unquoted), and what it is.
struct ScalarField {
  std::string key;
  std::string text;
  bool number = false;  ///< parses as a finite number
  bool null = false;    ///< JSON null (text empty)
};

struct Capture {
  std::int64_t id = 0;
  double x = 0.0, y = 0.0, yaw = 0.0;
  double time_s = 0.0;
};

/// A ground-truth object and whether the mission found it.
struct ObjectOutcome {
  std::string id;
  std::string class_name;
  bool found = false;                   ///< by the lenient rule (objects_detected)
  std::optional<double> iou;            ///< of the fused object matched to it
  std::vector<std::int64_t> panoramas;  ///< capture ids of the views of its fused object
};

struct TimePoint {
  double time_s = 0.0;
  double value = 0.0;
};

struct Summary {
  std::vector<ScalarField> scalars;  ///< every top-level scalar, in file order
  std::vector<Capture> captures;
  std::vector<ObjectOutcome> objects;
  /// From an optional "timeline": [{time_s, <field>: number, ...}]: each numeric field's
  /// values against time_s, in time order.
  std::map<std::string, std::vector<TimePoint>> timeline;

  const ScalarField* find(std::string_view key) const;
  /// The number of `key`, when it is there and numeric.
  std::optional<double> number(std::string_view key) const;
  /// The text of `key`, empty when absent.
  std::string text(std::string_view key) const;
};

/// Parses summary.json text. kParse names what is malformed.
EvalResult<Summary> parse_summary(const std::string& json);
/// Reads and parses a summary.json file.
EvalResult<Summary> read_summary(const std::filesystem::path& path);

/// The key under which add_figures_at puts `field`'s value at `time_s`:
/// "<field>_at_<time_s in whole seconds>s", e.g. objects_detected_at_900s.
std::string figure_at_key(std::string_view field, double time_s);
/// The fields of the timeline that add_figures_at reads: objects_detected,
/// objects_detected_iou, panoramas, explored_area_m2.
std::span<const std::string_view> figures_at_fields();
/// Adds, for each of figures_at_fields() the timeline has, the value of its last sample at or
/// before `time_s` (simulated seconds) as a numeric scalar under figure_at_key(field, time_s):
/// the mission's figures at a common time, whenever it stopped (a mission that stopped earlier
/// gives its last figures). A field with no sample by then counts 0.
void add_figures_at(Summary& s, double time_s);

/// The number of captures done by each capture's time: steps (time_s, 1), (time_s, 2), ...
std::vector<TimePoint> panoramas_over_time(const Summary& s);
/// The number of objects found (lenient rule), each counted from the end of the first
/// panorama that saw its fused object (the earliest capture time among its panoramas; the
/// mission's sim_time_s when none of them is a known capture): steps, in time order. An
/// approximation from below: fusion may confirm the object only after later views.
std::vector<TimePoint> objects_found_over_time(const Summary& s);

/// A mission of the evaluation and how it went.
struct MissionResult {
  MissionKey key;
  std::string name;           ///< run_name(key)
  bool ok = false;            ///< the mission finished and its summary.json was read
  bool resumed = false;       ///< an earlier run's summary.json was taken
  std::string failure;        ///< why it failed, when it did
  std::filesystem::path log;  ///< the mission's log.txt
  Summary summary;            ///< when ok
};

}  // namespace vantage::eval
