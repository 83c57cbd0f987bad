#include "mission_report.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <system_error>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <vantage/base/json.hpp>
#include <vantage/grid/map_io.hpp>

namespace vantage::cli {

namespace {

// A fused object whose centre is within this distance (metres) of a ground-truth box counts as
// that object even when their IoU is below 0.25 (thin objects).
constexpr double kCenterMargin = 0.25;

// map.png: each grid cell is drawn as kScale x kScale pixels, north up.
constexpr int kScale = 4;

std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  return fmt::format("{:.6g}", v);
}

Result<void, ReportError> write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) return fail(ReportError::kWrite, "cannot write {}", path.string());
  return {};
}

cv::Point2f to_pixel(const grid::GridGeometry& g, double x, double y) {
  const double col = (x - g.origin.x()) / g.resolution;
  const double row = (y - g.origin.y()) / g.resolution;
  return {static_cast<float>(col * kScale),
          static_cast<float>((static_cast<double>(g.height) - row) * kScale)};
}

void draw_box(cv::Mat& image, const grid::GridGeometry& g, const perception::Box3& box,
              const cv::Scalar& colour, int thickness) {
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  const double hx = box.size.x() / 2.0, hy = box.size.y() / 2.0;
  std::vector<cv::Point> corners;
  for (const auto& [u, v] : {std::pair{hx, hy}, {-hx, hy}, {-hx, -hy}, {hx, -hy}}) {
    corners.push_back(to_pixel(g, box.center.x() + c * u - s * v, box.center.y() + s * u + c * v));
  }
  cv::polylines(image, corners, true, colour, thickness, cv::LINE_AA);
}

// Colours (B, G, R).
const cv::Scalar kUnseenWall(232, 200, 160);  // the world's walls, light blue
const cv::Scalar kUnseenFree(236, 236, 236);  // the world's free space, light grey
const cv::Scalar kUnknown(214, 214, 214);     // outside the world's map
const cv::Scalar kPath(60, 60, 230);
const cv::Scalar kCapture(200, 80, 20);
const cv::Scalar kFound(40, 170, 40);
const cv::Scalar kMissed(40, 40, 220);
const cv::Scalar kFusedMatched(0, 140, 255);
const cv::Scalar kFusedFalse(200, 0, 200);

// The canvas: the angle grid's cells, grown to cover the world's map.
grid::GridGeometry canvas_geometry(const MissionRecord& r) {
  grid::GridGeometry g = r.map.geometry;
  const grid::GridGeometry& w = r.world_map.geometry;
  if (g.cell_count() == 0) return w;
  if (w.cell_count() == 0) return g;
  const double res = g.resolution;
  const double x0 = std::min(g.origin.x(), w.origin.x());
  const double y0 = std::min(g.origin.y(), w.origin.y());
  const double x1 = std::max(g.origin.x() + g.width * res, w.origin.x() + w.width * w.resolution);
  const double y1 = std::max(g.origin.y() + g.height * res, w.origin.y() + w.height * w.resolution);
  // Keep the angle grid's lattice: whole cells left of and below its origin.
  const int left = static_cast<int>(std::ceil((g.origin.x() - x0) / res - 1e-9));
  const int below = static_cast<int>(std::ceil((g.origin.y() - y0) / res - 1e-9));
  g.origin -= Eigen::Vector2d(left * res, below * res);
  g.width = static_cast<int>(std::ceil((x1 - g.origin.x()) / res - 1e-9));
  g.height = static_cast<int>(std::ceil((y1 - g.origin.y()) / res - 1e-9));
  return g;
}

void draw_legend(cv::Mat& image) {
  struct Entry {
    const char* text;
    cv::Scalar colour;
    int kind;  // 0 line, 1 circle, 2 box, 3 filled square
  };
  const Entry entries[] = {
      {"path", kPath, 0},
      {"panorama (number: order)", kCapture, 1},
      {"object found", kFound, 2},
      {"object missed", kMissed, 2},
      {"fused object", kFusedMatched, 2},
      {"false object", kFusedFalse, 2},
      {"seen by the camera: free / wall", cv::Scalar(255, 255, 255), 3},
      {"world not seen: free / wall", kUnseenWall, 3},
  };
  const int line = 16, width = 250;
  const int height = line * static_cast<int>(std::size(entries)) + 8;
  if (image.cols < width + 8 || image.rows < height + 8) return;
  const cv::Rect box(4, 4, width, height);
  image(box).setTo(cv::Scalar(255, 255, 255));
  cv::rectangle(image, box, cv::Scalar(120, 120, 120), 1);
  int y = 4 + line;
  for (const Entry& e : entries) {
    const cv::Point a(12, y - 5);
    switch (e.kind) {
      case 0:
        cv::line(image, a, a + cv::Point(18, 0), e.colour, 2, cv::LINE_AA);
        break;
      case 1:
        cv::circle(image, a + cv::Point(9, 0), 5, e.colour, 2, cv::LINE_AA);
        break;
      case 2:
        cv::rectangle(image, a + cv::Point(2, -5), a + cv::Point(16, 5), e.colour, 2);
        break;
      default:
        cv::rectangle(image, a + cv::Point(0, -5), a + cv::Point(8, 5),
                      e.kind == 3 && e.colour == kUnseenWall ? kUnseenFree : e.colour, cv::FILLED);
        cv::rectangle(image, a + cv::Point(10, -5), a + cv::Point(18, 5),
                      e.colour == kUnseenWall ? kUnseenWall : cv::Scalar(30, 30, 30), cv::FILLED);
        cv::rectangle(image, a + cv::Point(0, -5), a + cv::Point(18, 5), cv::Scalar(150, 150, 150),
                      1);
        break;
    }
    cv::putText(image, e.text, cv::Point(38, y - 1), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
    y += line;
  }
}

cv::Mat render_map(const MissionRecord& r, const perception::EvaluationResult& eval) {
  const grid::GridGeometry g = canvas_geometry(r);
  cv::Mat image(g.height * kScale, g.width * kScale, CV_8UC3, kUnknown);
  const grid::GridGeometry& wg = r.world_map.geometry;
  const grid::GridGeometry& mg = r.map.geometry;
  for (int row = 0; row < g.height; ++row) {
    for (int col = 0; col < g.width; ++col) {
      const Eigen::Vector2d centre = g.center({col, row});
      cv::Scalar colour = kUnknown;
      if (wg.cell_count() > 0) {
        const std::int8_t w = r.world_map.value_or(wg.cell_at(centre), grid::kUnknown);
        if (w >= 65) {
          colour = kUnseenWall;
        } else if (w >= 0) {
          colour = kUnseenFree;
        }
      }
      if (mg.cell_count() > 0) {
        const std::int8_t v = r.map.value_or(mg.cell_at(centre), grid::kUnknown);
        if (v >= 0) {
          const double grey = 254 - (254 * v) / 100;
          colour = cv::Scalar(grey, grey, grey);
        }
      }
      const cv::Rect cell(col * kScale, (g.height - 1 - row) * kScale, kScale, kScale);
      image(cell).setTo(colour);
    }
  }
  std::vector<bool> found(r.truth.size(), false);
  std::vector<bool> matched(r.fused.size(), false);
  for (const auto& m : eval.matches) {
    found[m.truth] = true;
    matched[m.fused] = true;
  }
  for (std::size_t i = 0; i < r.truth.size(); ++i) {
    draw_box(image, g, r.truth[i].box, found[i] ? kFound : kMissed, 2);
  }
  for (std::size_t i = 0; i < r.fused.size(); ++i) {
    const auto& f = r.fused[i];
    const cv::Scalar colour = matched[i] ? kFusedMatched : kFusedFalse;
    draw_box(image, g, f.box, colour, 1);
    const cv::Point2f p = to_pixel(g, f.box.center.x(), f.box.center.y());
    cv::putText(image, f.class_name, p + cv::Point2f(6, -6), cv::FONT_HERSHEY_SIMPLEX, 0.4, colour,
                1, cv::LINE_AA);
  }
  std::vector<cv::Point> path;
  for (const auto& p : r.path) path.push_back(to_pixel(g, p.x, p.y));
  if (path.size() > 1) cv::polylines(image, path, false, kPath, 1, cv::LINE_AA);
  for (std::size_t i = 0; i < r.captures.size(); ++i) {
    const cv::Point2f p = to_pixel(g, r.captures[i].pose.x, r.captures[i].pose.y);
    cv::circle(image, p, 6, kCapture, 2, cv::LINE_AA);
    cv::putText(image, std::to_string(i + 1), p + cv::Point2f(7, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                kCapture, 1, cv::LINE_AA);
  }
  draw_legend(image);
  return image;
}

std::string summary_json(const MissionRecord& r, const perception::EvaluationResult& eval,
                         const perception::EvaluationResult& strict) {
  const MissionSettings& s = r.settings;
  std::string out = "{\n";
  out += fmt::format("  \"world\": {},\n  \"trial\": {},\n  \"planner\": {},\n  \"bins\": {},\n",
                     json_quote(s.world), s.trial, json_quote(s.planner), s.bins);
  out += fmt::format("  \"seed\": {},\n  \"detector\": {},\n", s.seed, json_quote(s.detector));
  out += fmt::format("  \"panoramas\": {},\n  \"path_length_m\": {},\n", r.captures.size(),
                     number(r.path_length_m));
  out += fmt::format("  \"explored_area_m2\": {},\n  \"sim_time_s\": {},\n  \"wall_time_s\": {},\n",
                     number(explored_area_m2(r.map)), number(r.sim_time_s), number(r.wall_time_s));
  out += fmt::format("  \"budget_s\": {},\n", number(r.budget_s));
  out += fmt::format("  \"stop_reason\": {},\n  \"stop_detail\": {},\n  \"collisions\": {},\n",
                     json_quote(r.stop_reason), json_quote(r.stop_detail), r.collisions);
  const auto rms = [](const std::vector<double>& v) {
    double sum = 0.0;
    for (const double x : v) sum += x * x;
    return v.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(v.size()));
  };
  const auto max = [](const std::vector<double>& v) {
    return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
  };
  out += fmt::format(
      "  \"localization_samples\": {},\n  \"localization_rms_m\": {},\n  "
      "\"localization_max_m\": {},\n  \"localization_rms_yaw_rad\": {},\n",
      r.localization_errors_m.size(), number(rms(r.localization_errors_m)),
      number(max(r.localization_errors_m)), number(rms(r.localization_yaw_errors_rad)));
  out += "  \"captures\": [";
  for (std::size_t i = 0; i < r.captures.size(); ++i) {
    const MissionCapture& c = r.captures[i];
    out += fmt::format("{}\n    {{\"id\": {}, \"x\": {}, \"y\": {}, \"yaw\": {}, \"time_s\": {}}}",
                       i ? "," : "", c.id, number(c.pose.x), number(c.pose.y), number(c.pose.yaw),
                       number(c.time_s));
  }
  out += r.captures.empty() ? "],\n" : "\n  ],\n";
  out += "  \"timeline\": [";
  for (std::size_t i = 0; i < r.timeline.size(); ++i) {
    const TimelineSample& t = r.timeline[i];
    out += fmt::format(
        "{}\n    {{\"time_s\": {}, \"explored_area_m2\": {}, \"path_length_m\": {}, "
        "\"panoramas\": {}, \"objects_detected\": {}, \"objects_detected_iou\": {}}}",
        i ? "," : "", number(t.time_s), number(t.explored_area_m2), number(t.path_length_m),
        t.panoramas, t.objects_detected, t.objects_detected_iou);
  }
  out += r.timeline.empty() ? "],\n" : "\n  ],\n";
  out += fmt::format("  \"objects_in_world\": {},\n  \"objects_detected\": {},\n", r.truth.size(),
                     eval.true_positives);
  out += fmt::format("  \"matching\": {},\n",
                     json_quote(fmt::format("same class and 3D IoU >= 0.25, or the centre within "
                                            "{} m of the ground-truth box",
                                            kCenterMargin)));
  out += fmt::format("  \"false_objects\": {},\n  \"precision\": {},\n  \"recall\": {},\n",
                     eval.false_positives, number(eval.precision), number(eval.recall));
  out += fmt::format(
      "  \"objects_detected_iou\": {},\n  \"precision_iou\": {},\n  \"recall_iou\": {},\n",
      strict.true_positives, number(strict.precision), number(strict.recall));
  out += "  \"objects\": [";
  for (std::size_t t = 0; t < r.truth.size(); ++t) {
    const perception::ObjectMatch* match = nullptr;
    for (const auto& m : eval.matches) {
      if (m.truth == t) match = &m;
    }
    std::string fused_id = "null", iou = "null", panoramas;
    if (match != nullptr) {
      const perception::FusedObject& f = r.fused[match->fused];
      fused_id = std::to_string(f.id);
      iou = number(match->iou);
      for (std::size_t v = 0; v < f.view_ids.size(); ++v) {
        panoramas += fmt::format("{}{}", v ? ", " : "", f.view_ids[v]);
      }
    }
    out += fmt::format(
        "{}\n    {{\"id\": {}, \"class\": {}, \"found\": {}, \"fused_id\": {}, \"iou\": {}, "
        "\"panoramas\": [{}]}}",
        t ? "," : "", json_quote(r.truth[t].id), json_quote(r.truth[t].class_name),
        match ? "true" : "false", fused_id, iou, panoramas);
  }
  out += r.truth.empty() ? "]\n" : "\n  ]\n";
  out += "}\n";
  return out;
}

}  // namespace

void add_path_pose(MissionRecord& record, const Pose2& pose) {
  if (!record.path.empty()) {
    record.path_length_m += (pose.translation() - record.path.back().translation()).norm();
  }
  record.path.push_back(pose);
}

double explored_area_m2(const grid::OccupancyGrid& map) {
  std::size_t known = 0;
  for (const std::int8_t v : map.cells) known += v >= 0 ? 1 : 0;
  return static_cast<double>(known) * map.geometry.resolution * map.geometry.resolution;
}

perception::EvaluationOptions lenient_matching() {
  perception::EvaluationOptions matching;
  matching.center_margin = kCenterMargin;
  return matching;
}

TimelineSample sample_now(const MissionRecord& record, double time_s) {
  TimelineSample s;
  s.time_s = time_s;
  s.explored_area_m2 = explored_area_m2(record.map);
  s.path_length_m = record.path_length_m;
  s.panoramas = record.captures.size();
  if (!record.fused.empty() && !record.truth.empty()) {
    s.objects_detected =
        perception::evaluate_objects(record.fused, record.truth, lenient_matching()).true_positives;
    s.objects_detected_iou =
        perception::evaluate_objects(record.fused, record.truth, perception::EvaluationOptions{})
            .true_positives;
  }
  return s;
}

Result<perception::EvaluationResult, ReportError> write_mission_report(
    const MissionRecord& record, const std::filesystem::path& folder) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) return fail(ReportError::kWrite, "cannot create {}: {}", folder.string(), ec.message());
  const perception::EvaluationResult eval =
      perception::evaluate_objects(record.fused, record.truth, lenient_matching());
  const perception::EvaluationResult strict =
      perception::evaluate_objects(record.fused, record.truth, perception::EvaluationOptions{});
  if (auto w = write_text(folder / "summary.json", summary_json(record, eval, strict)); !w) {
    return std::unexpected(w.error());
  }
  std::string path = "# x y yaw: the robot's ground-truth path (metres, radians; frame map)\n";
  for (const Pose2& p : record.path) path += fmt::format("{:.4f} {:.4f} {:.4f}\n", p.x, p.y, p.yaw);
  if (auto w = write_text(folder / "path.txt", path); !w) return std::unexpected(w.error());
  if (auto w = write_text(folder / "objects.json", perception::objects_to_json(record.fused)); !w) {
    return std::unexpected(w.error());
  }
  if (!record.map.cells.empty()) {
    if (auto saved = grid::save_map(record.map, folder / "angle_grid"); !saved) {
      return fail(ReportError::kWrite, "{}", saved.error().message);
    }
    const std::filesystem::path png = folder / "map.png";
    if (!cv::imwrite(png.string(), render_map(record, eval))) {
      return fail(ReportError::kWrite, "cannot write {}", png.string());
    }
  }
  return eval;
}

}  // namespace vantage::cli
