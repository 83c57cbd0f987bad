#pragma once
// What an exploration mission did, and the files `vantage explore` writes from it:
//   summary.json          the figures of the run (see write_mission_report)
//   angle_grid.pgm/.yaml  the flattened angle grid in map_server format
//   map.png               the flattened angle grid (what the camera saw) over the world's map
//                         in light colours, with the robot's path, the capture points, the
//                         ground-truth objects (green: found, red: missed) and the fused
//                         objects (orange: matched, magenta: false), and a legend
//   objects.json          the fused objects (perception::objects_to_json)
//   path.txt              the ground-truth path, a pose "x y yaw" per line
// Positions in metres, frame `map` (the simulated world's frame); times in seconds.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <vantage/base/pose2.hpp>
#include <vantage/base/result.hpp>
#include <vantage/grid/occupancy_grid.hpp>
#include <vantage/perception/evaluation.hpp>
#include <vantage/perception/objects.hpp>

namespace vantage::cli {

struct MissionSettings {
  std::string world;
  int trial = 1;
  std::string planner;
  int bins = 0;
  std::uint64_t seed = 0;
  std::string detector;
};

struct MissionCapture {
  std::uint64_t id = 0;
  Pose2 pose;
  double time_s = 0.0;  ///< simulated time of the capture's end
};

/// The mission's figures at one moment of simulated time.
struct TimelineSample {
  double time_s = 0.0;
  double explored_area_m2 = 0.0;
  double path_length_m = 0.0;
  std::size_t panoramas = 0;
  std::size_t objects_detected = 0;      ///< by the lenient rule of the summary
  std::size_t objects_detected_iou = 0;  ///< by 3D IoU >= 0.25 alone
};

struct MissionRecord {
  MissionSettings settings;
  std::vector<Pose2> path;  ///< ground-truth poses, in time order
  double path_length_m = 0.0;
  std::vector<MissionCapture> captures;
  std::uint32_t collisions = 0;
  std::string stop_reason;  ///< the exploration manager's, or the tool's own limit
  std::string stop_detail;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  grid::OccupancyGrid map;  ///< the last flattened angle grid (empty when none arrived)
  /// The world's own map (ground truth, drawn lightly under what was seen); may be empty.
  grid::OccupancyGrid world_map;
  std::vector<perception::FusedObject> fused;
  std::vector<perception::GroundTruthObject> truth;
  double budget_s = 0.0;                 ///< the mission's time budget, simulated seconds
  std::vector<TimelineSample> timeline;  ///< every 10 s and at each capture's end
  /// SLAM's pose of base_link in `map` against the ground truth, once a second of simulated
  /// time: translation error (metres) and absolute yaw error (radians).
  std::vector<double> localization_errors_m;
  std::vector<double> localization_yaw_errors_rad;
};

/// The record's figures now (explored area of its map, objects found among its fused objects).
TimelineSample sample_now(const MissionRecord& record, double time_s);

/// Appends a ground-truth pose and adds the distance from the previous one to path_length_m.
void add_path_pose(MissionRecord& record, const Pose2& pose);

/// Known area of the map: cells that are free or occupied, in square metres.
double explored_area_m2(const grid::OccupancyGrid& map);

enum class ReportError { kWrite };

/// Writes summary.json, angle_grid.pgm/.yaml, map.png, path.txt and objects.json into `folder`
/// (created if missing). summary.json: world, trial, planner, bins, seed, detector, panoramas,
/// path_length_m, explored_area_m2, sim_time_s, wall_time_s, budget_s, stop_reason, stop_detail,
/// collisions, localization_samples, localization_rms_m, localization_max_m,
/// localization_rms_yaw_rad (SLAM against the ground truth), captures [{id, x, y, yaw, time_s}], objects_in_world, objects_detected (fused
/// objects matching a ground-truth object: the same class, and 3D IoU >= 0.25 or the fused
/// centre within 0.25 m of the ground-truth box; one-to-one), matching, false_objects
/// (fused objects matching none), precision, recall, the same by 3D IoU >= 0.25 alone
/// (objects_detected_iou, precision_iou, recall_iou), and per ground-truth object {id, class,
/// found, fused_id, iou, panoramas}, and the timeline [{time_s, explored_area_m2, path_length_m,
/// panoramas, objects_detected, objects_detected_iou}]. Returns the evaluation it wrote.
Result<perception::EvaluationResult, ReportError> write_mission_report(
    const MissionRecord& record, const std::filesystem::path& folder);

}  // namespace vantage::cli
