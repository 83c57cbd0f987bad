#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <system_error>
#include <tuple>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <vantage/eval/plots.hpp>
#include <vantage/eval/results_table.hpp>
#include <vantage/eval/statistics.hpp>

namespace vantage::eval {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kGrid(225, 225, 225);

// Margins of the plot area, pixels.
// Margins of the plot area, pixels; the legend stands right of it, outside.
constexpr int kLeft = 90, kRight = 30, kTop = 70, kBottom = 70;
constexpr double kLegendScale = 0.5;
constexpr int kLegendRow = 22, kLegendSample = 28;

cv::Scalar faded(const cv::Scalar& c) {
  return {c[0] + (255 - c[0]) * 0.6, c[1] + (255 - c[1]) * 0.6, c[2] + (255 - c[2]) * 0.6};
}

cv::Size text_size(const std::string& text, double scale, int thickness = 1) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, scale, thickness, &baseline);
}

void put(cv::Mat& image, const std::string& text, cv::Point at, double scale,
         const cv::Scalar& colour = kBlack, int thickness = 1) {
  cv::putText(image, text, at, kFont, scale, colour, thickness, cv::LINE_AA);
}

std::string tick_label(double v, double step) {
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  if (std::abs(v) < step * 1e-6) v = 0.0;
  return fmt::format("{:.{}f}", v, decimals);
}

// Data range of the figure along x and y.
struct Range {
  double low = std::numeric_limits<double>::infinity();
  double high = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    low = std::min(low, v);
    high = std::max(high, v);
  }
  bool empty() const { return !(low <= high); }
};

int bar_series_count(const Figure& f) {
  int n = 0;
  for (const auto& s : f.series) n += s.kind == SeriesKind::kBars ? 1 : 0;
  return std::max(n, 1);
}

// The x offset of a series within a category's group of bars, in category units.
double slot_offset(const Figure& f, std::size_t index) {
  const int count = bar_series_count(f);
  int slot = f.series[index].slot;
  if (slot < 0) {
    slot = 0;
    for (std::size_t i = 0; i < index; ++i) slot += f.series[i].kind == SeriesKind::kBars ? 1 : 0;
  }
  const double width = 0.8 / count;
  return (slot - (count - 1) / 2.0) * width;
}

class Canvas {
 public:
  Canvas(cv::Mat& image, int right, double x0, double x1, double y0, double y1)
      : image_(image), right_(right), x0_(x0), x1_(x1), y0_(y0), y1_(y1) {}
  cv::Point2d at(double x, double y) const {
    const double w = image_.cols - kLeft - right_, h = image_.rows - kTop - kBottom;
    return {kLeft + (x - x0_) / (x1_ - x0_) * w, kTop + h - (y - y0_) / (y1_ - y0_) * h};
  }
  double y_low() const { return y0_; }
  double y_high() const { return y1_; }
  cv::Point pixel(double x, double y) const {
    const cv::Point2d p = at(x, y);
    return {static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))};
  }

 private:
  cv::Mat& image_;
  int right_;
  double x0_, x1_, y0_, y1_;
};

void draw_whisker(cv::Mat& image, const Canvas& c, double x, double low, double high,
                  const cv::Scalar& colour) {
  if (!std::isfinite(low) || !std::isfinite(high)) return;
  // An end beyond the axis is cut there, without its cap.
  const cv::Point a = c.pixel(x, std::max(low, c.y_low())),
                  b = c.pixel(x, std::min(high, c.y_high()));
  cv::line(image, a, b, colour, 1, cv::LINE_AA);
  if (low >= c.y_low())
    cv::line(image, a - cv::Point(5, 0), a + cv::Point(5, 0), colour, 1, cv::LINE_AA);
  if (high <= c.y_high())
    cv::line(image, b - cv::Point(5, 0), b + cv::Point(5, 0), colour, 1, cv::LINE_AA);
}

void draw_diamond(cv::Mat& image, cv::Point p, const cv::Scalar& colour, int r = 7) {
  const std::vector<cv::Point> corners = {p + cv::Point(0, -r), p + cv::Point(r, 0),
                                          p + cv::Point(0, r), p + cv::Point(-r, 0)};
  cv::polylines(image, corners, true, colour, 2, cv::LINE_AA);
}

void draw_series(cv::Mat& image, const Canvas& c, const Figure& f, std::size_t index) {
  const Series& s = f.series[index];
  const cv::Scalar colour = s.faint ? faded(palette(s.colour)) : palette(s.colour);
  const int thickness = s.faint ? 1 : 2;
  const bool categorical = !f.categories.empty();
  const double offset = categorical ? slot_offset(f, index) : 0.0;
  const std::size_t n = std::min(s.x.size(), s.y.size());
  auto whisker = [&](std::size_t i, double x) {
    if (i < s.low.size() && i < s.high.size())
      draw_whisker(image, c, x, s.low[i], s.high[i], kBlack);
  };
  switch (s.kind) {
    case SeriesKind::kBars: {
      const double half = 0.4 / bar_series_count(f) * 0.9;
      for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(s.y[i])) continue;
        const double x = s.x[i] + offset;
        cv::rectangle(image, c.pixel(x - half, 0.0), c.pixel(x + half, s.y[i]), colour, cv::FILLED);
        whisker(i, x);
      }
      break;
    }
    case SeriesKind::kPoints:
      for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
        cv::circle(image, c.pixel(s.x[i] + offset, s.y[i]), 5, colour, cv::FILLED, cv::LINE_AA);
        whisker(i, s.x[i] + offset);
      }
      break;
    case SeriesKind::kMarkers:
      for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
        draw_diamond(image, c.pixel(s.x[i] + offset, s.y[i]), colour);
      }
      break;
    case SeriesKind::kLine:
    case SeriesKind::kSteps: {
      std::vector<cv::Point> points;
      for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
        if (s.kind == SeriesKind::kSteps && !points.empty()) {
          points.push_back(c.pixel(s.x[i], s.y[i - 1]));
        }
        points.push_back(c.pixel(s.x[i], s.y[i]));
      }
      if (points.size() > 1) cv::polylines(image, points, false, colour, thickness, cv::LINE_AA);
      break;
    }
  }
}

std::vector<const Series*> legend_entries(const Figure& f) {
  std::vector<const Series*> entries;
  for (const auto& s : f.series) {
    if (!s.name.empty()) entries.push_back(&s);
  }
  return entries;
}

// Width of the legend box, 0 without one.
int legend_width(const Figure& f) {
  int width = 0;
  for (const Series* s : legend_entries(f)) {
    width = std::max(width, text_size(s->name, kLegendScale).width + kLegendSample + 24);
  }
  return width;
}

void draw_legend(cv::Mat& image, const Figure& f) {
  const auto entries = legend_entries(f);
  if (entries.empty()) return;
  constexpr int kRow = kLegendRow, kSample = kLegendSample;
  constexpr double kScale = kLegendScale;
  const int width = legend_width(f);
  const int height = static_cast<int>(entries.size()) * kRow + 10;
  const cv::Point corner(image.cols - kRight / 2 - width, kTop);
  cv::rectangle(image, cv::Rect(corner, cv::Size(width, height)), cv::Scalar(255, 255, 255),
                cv::FILLED);
  cv::rectangle(image, cv::Rect(corner, cv::Size(width, height)), cv::Scalar(160, 160, 160), 1);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const Series& s = *entries[i];
    const cv::Scalar colour = palette(s.colour);
    const int y = corner.y + 5 + static_cast<int>(i) * kRow + kRow / 2;
    const cv::Point sample(corner.x + 8, y);
    switch (s.kind) {
      case SeriesKind::kBars:
        cv::rectangle(image, cv::Rect(sample.x, y - 6, kSample, 12), colour, cv::FILLED);
        break;
      case SeriesKind::kPoints:
        cv::circle(image, sample + cv::Point(kSample / 2, 0), 5, colour, cv::FILLED, cv::LINE_AA);
        break;
      case SeriesKind::kMarkers:
        draw_diamond(image, sample + cv::Point(kSample / 2, 0), colour, 6);
        break;
      case SeriesKind::kLine:
      case SeriesKind::kSteps:
        cv::line(image, sample, sample + cv::Point(kSample, 0), colour, 2, cv::LINE_AA);
        break;
    }
    put(image, s.name, {sample.x + kSample + 8, y + 5}, kScale);
  }
}

}  // namespace

cv::Scalar palette(int i) {
  static const cv::Scalar kColours[] = {
      {180, 119, 31}, {14, 127, 255},  {44, 160, 44},   {40, 39, 214},  {189, 103, 148},
      {75, 86, 140},  {194, 119, 227}, {127, 127, 127}, {34, 189, 188}, {207, 190, 23}};
  return kColours[((i % 10) + 10) % 10];
}

std::vector<double> nice_ticks(double low, double high, int target) {
  if (!std::isfinite(low) || !std::isfinite(high)) return {0.0, 1.0};
  if (high < low) std::swap(low, high);
  if (high - low < 1e-12) {
    const double pad = std::max(1.0, std::abs(high) * 0.1);
    low -= pad;
    high += pad;
  }
  const double raw = (high - low) / std::max(target, 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / magnitude;
  // The smallest round step that needs no more than `target` intervals.
  const double step = (norm <= 1.0   ? 1.0
                       : norm <= 2.0 ? 2.0
                       : norm <= 5.0 ? 5.0
                                     : 10.0) *
                      magnitude;
  const double first = std::floor(low / step + 1e-9) * step;
  const double last = std::ceil(high / step - 1e-9) * step;
  std::vector<double> ticks;
  for (int i = 0; first + i * step <= last + step * 1e-6; ++i) ticks.push_back(first + i * step);
  return ticks;
}

cv::Mat render(const Figure& f, int width, int height) {
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const bool categorical = !f.categories.empty();
  Range xr, yr;
  if (f.y_from_zero) yr.add(0.0);
  for (std::size_t i = 0; i < f.series.size(); ++i) {
    const Series& s = f.series[i];
    for (const double v : s.x) xr.add(v);
    for (const double v : s.y) yr.add(v);
    // Counts and areas are not negative: with y_from_zero an interval reaching below zero is
    // cut at the axis rather than stretching it.
    for (const double v : s.low) yr.add(f.y_from_zero ? std::max(v, 0.0) : v);
    for (const double v : s.high) yr.add(v);
  }
  if (yr.empty()) {
    yr.add(0.0);
    yr.add(1.0);
  }
  const std::vector<double> yticks = nice_ticks(yr.low, yr.high);
  double x0 = 0.0, x1 = 1.0;
  std::vector<double> xticks;
  if (categorical) {
    x0 = -0.5;
    x1 = static_cast<double>(f.categories.size()) - 0.5;
  } else {
    if (xr.empty()) xr.add(1.0);
    xr.add(0.0);
    xticks = nice_ticks(xr.low, xr.high);
    x0 = xticks.front();
    x1 = xticks.back();
  }
  const int legend = legend_width(f);
  const Canvas c(image, kRight + (legend > 0 ? legend + 10 : 0), x0, x1, yticks.front(),
                 yticks.back());
  const cv::Point origin = c.pixel(x0, yticks.front());
  const cv::Point top_right = c.pixel(x1, yticks.back());

  // Grid, ticks and tick labels.
  const double ystep = yticks.size() > 1 ? yticks[1] - yticks[0] : 1.0;
  for (const double t : yticks) {
    const cv::Point p = c.pixel(x0, t);
    cv::line(image, p, {top_right.x, p.y}, kGrid, 1);
    cv::line(image, p, p - cv::Point(6, 0), kBlack, 1);
    const std::string label = tick_label(t, ystep);
    put(image, label, {p.x - 10 - text_size(label, 0.45).width, p.y + 5}, 0.45);
  }
  if (categorical) {
    for (std::size_t i = 0; i < f.categories.size(); ++i) {
      const cv::Point p = c.pixel(static_cast<double>(i), yticks.front());
      cv::line(image, p, p + cv::Point(0, 6), kBlack, 1);
      put(image, f.categories[i], {p.x - text_size(f.categories[i], 0.5).width / 2, p.y + 24}, 0.5);
    }
  } else {
    const double xstep = xticks.size() > 1 ? xticks[1] - xticks[0] : 1.0;
    for (const double t : xticks) {
      const cv::Point p = c.pixel(t, yticks.front());
      cv::line(image, p, {p.x, top_right.y}, kGrid, 1);
      cv::line(image, p, p + cv::Point(0, 6), kBlack, 1);
      const std::string label = tick_label(t, xstep);
      put(image, label, {p.x - text_size(label, 0.45).width / 2, p.y + 22}, 0.45);
    }
  }

  for (std::size_t i = 0; i < f.series.size(); ++i) {
    if (f.series[i].faint) draw_series(image, c, f, i);
  }
  for (std::size_t i = 0; i < f.series.size(); ++i) {
    if (!f.series[i].faint) draw_series(image, c, f, i);
  }

  // Axes, labels, title, legend.
  cv::line(image, origin, {top_right.x, origin.y}, kBlack, 1);
  cv::line(image, origin, {origin.x, top_right.y}, kBlack, 1);
  const cv::Size xl = text_size(f.x_label, 0.55);
  put(image, f.x_label, {(origin.x + top_right.x - xl.width) / 2, height - 18}, 0.55);
  if (!f.y_label.empty()) {
    const cv::Size yl = text_size(f.y_label, 0.55);
    cv::Mat label(yl.height + 10, yl.width + 4, CV_8UC3, cv::Scalar(255, 255, 255));
    put(label, f.y_label, {2, yl.height + 3}, 0.55);
    cv::Mat turned;
    cv::rotate(label, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int top = std::max(0, (origin.y + top_right.y - turned.rows) / 2);
    if (top + turned.rows <= image.rows && 12 + turned.cols <= image.cols) {
      turned.copyTo(image(cv::Rect(12, top, turned.cols, turned.rows)));
    }
  }
  put(image, f.title, {kLeft, 30}, 0.65, kBlack, 2);
  if (!f.note.empty()) put(image, f.note, {kLeft, 54}, 0.45, cv::Scalar(90, 90, 90));
  draw_legend(image, f);
  return image;
}

namespace {

struct Method {
  std::string planner;
  int bins = 0;
  std::string label;
};

std::vector<Method> methods_of(std::span<const MissionResult> missions) {
  std::vector<int> bins;
  for (const auto& m : missions) {
    if (std::find(bins.begin(), bins.end(), m.key.bins) == bins.end()) bins.push_back(m.key.bins);
  }
  std::sort(bins.begin(), bins.end());
  std::vector<Method> out;
  for (const std::string& planner : planners_of(missions)) {
    for (const int b : bins) {
      bool any = false;
      for (const auto& m : missions) any = any || (m.key.planner == planner && m.key.bins == b);
      if (!any) continue;
      out.push_back(
          {planner, b, bins.size() > 1 ? fmt::format("{} ({} bins)", planner, b) : planner});
    }
  }
  return out;
}

std::vector<const MissionResult*> finished(std::span<const MissionResult> missions,
                                           const std::string& world, const Method& method,
                                           int trial = 0) {
  std::vector<const MissionResult*> out;
  for (const auto& m : missions) {
    if (m.ok && m.key.world == world && m.key.planner == method.planner &&
        m.key.bins == method.bins && (trial == 0 || m.key.trial == trial)) {
      out.push_back(&m);
    }
  }
  return out;
}

double value_at(const std::vector<TimePoint>& steps, double t) {
  double v = 0.0;
  for (const auto& p : steps) {
    if (p.time_s > t) break;
    v = p.value;
  }
  return v;
}

// Bars of `key` per trial, one series per method.
Figure by_trial(std::span<const MissionResult> missions, const std::string& world,
                const std::vector<Method>& methods, const std::vector<int>& trials,
                std::string_view key) {
  Figure f;
  f.x_label = "trial";
  for (const int t : trials) f.categories.push_back(fmt::format("trial {}", t));
  for (std::size_t i = 0; i < methods.size(); ++i) {
    Series s;
    s.name = methods[i].label;
    s.kind = SeriesKind::kBars;
    s.colour = static_cast<int>(i);
    for (std::size_t j = 0; j < trials.size(); ++j) {
      const MeanInterval m =
          mean_interval(values_of(finished(missions, world, methods[i], trials[j]), key));
      s.x.push_back(static_cast<double>(j));
      s.y.push_back(m.mean);
      s.low.push_back(m.low);
      s.high.push_back(m.high);
    }
    f.series.push_back(std::move(s));
  }
  return f;
}

// True when every finished mission of `world` (and at least one) has `key` in its timeline.
bool has_timeline(std::span<const MissionResult> missions, const std::string& world,
                  const std::string& key) {
  bool any = false;
  for (const auto& m : missions) {
    if (!m.ok || m.key.world != world) continue;
    if (!m.summary.timeline.contains(key)) return false;
    any = true;
  }
  return any;
}

std::function<std::vector<TimePoint>(const Summary&)> timeline_of(const std::string& key) {
  return [key](const Summary& s) { return s.timeline.at(key); };
}

// A point per finished mission, (x_key, y_key) of its summary, a series per method.
void add_scatter(Figure& f, std::span<const MissionResult> missions, const std::string& world,
                 const std::vector<Method>& methods, std::string_view x_key,
                 std::string_view y_key) {
  for (std::size_t i = 0; i < methods.size(); ++i) {
    Series s;
    s.name = methods[i].label;
    s.kind = SeriesKind::kPoints;
    s.colour = static_cast<int>(i);
    for (const MissionResult* m : finished(missions, world, methods[i])) {
      const auto x = m->summary.number(x_key);
      const auto y = m->summary.number(y_key);
      if (!x || !y) continue;
      s.x.push_back(*x);
      s.y.push_back(*y);
    }
    f.series.push_back(std::move(s));
  }
}

// Curves over time: each mission faint, the method's mean bold.
Figure over_time(std::span<const MissionResult> missions, const std::string& world,
                 const std::vector<Method>& methods,
                 const std::function<std::vector<TimePoint>(const Summary&)>& series_of,
                 bool steps) {
  Figure f;
  f.x_label = "simulated time (s)";
  double end = 0.0;
  for (const auto& m : missions) {
    if (m.ok && m.key.world == world)
      end = std::max(end, m.summary.number("sim_time_s").value_or(0.0));
  }
  for (std::size_t i = 0; i < methods.size(); ++i) {
    const auto runs = finished(missions, world, methods[i]);
    std::vector<std::vector<TimePoint>> curves;
    for (const MissionResult* m : runs) {
      std::vector<TimePoint> curve = series_of(m->summary);
      const double stop = m->summary.number("sim_time_s").value_or(0.0);
      Series s;
      s.kind = steps ? SeriesKind::kSteps : SeriesKind::kLine;
      s.colour = static_cast<int>(i);
      s.faint = true;
      if (steps) {
        s.x.push_back(0.0);
        s.y.push_back(0.0);
      }
      for (const auto& p : curve) {
        s.x.push_back(p.time_s);
        s.y.push_back(p.value);
      }
      if (!curve.empty() && stop > curve.back().time_s) {
        s.x.push_back(stop);
        s.y.push_back(curve.back().value);
      } else if (curve.empty() && steps) {
        s.x.push_back(stop);
        s.y.push_back(0.0);
      }
      f.series.push_back(std::move(s));
      curves.push_back(std::move(curve));
    }
    if (curves.empty()) continue;
    Series mean;
    mean.name = fmt::format("{} (mean of {})", methods[i].label, curves.size());
    mean.kind = SeriesKind::kLine;
    mean.colour = static_cast<int>(i);
    constexpr int kSamples = 200;
    for (int k = 0; k <= kSamples; ++k) {
      const double t = end * k / kSamples;
      double sum = 0.0;
      for (const auto& curve : curves) sum += value_at(curve, t);
      mean.x.push_back(t);
      mean.y.push_back(sum / static_cast<double>(curves.size()));
    }
    f.series.push_back(std::move(mean));
  }
  return f;
}

}  // namespace

std::vector<NamedFigure> evaluation_figures(std::span<const MissionResult> missions,
                                            const std::string& world) {
  const std::vector<Method> methods = methods_of(missions);
  std::vector<int> trials;
  double objects_in_world = 0.0;
  for (const auto& m : missions) {
    if (m.key.world != world) continue;
    if (std::find(trials.begin(), trials.end(), m.key.trial) == trials.end()) {
      trials.push_back(m.key.trial);
    }
    if (m.ok)
      objects_in_world =
          std::max(objects_in_world, m.summary.number("objects_in_world").value_or(0.0));
  }
  std::sort(trials.begin(), trials.end());
  const std::string name = std::filesystem::path(world).filename().string();
  const std::string of_world =
      objects_in_world > 0 ? fmt::format(" of {:.0f} in the world", objects_in_world) : "";
  std::vector<NamedFigure> out;

  Figure objects = by_trial(missions, world, methods, trials, "objects_detected");
  objects.title = fmt::format("{}: objects found per trial", name);
  objects.note =
      fmt::format("lenient rule{}; mean over seeds, whiskers: 95% CI (Student t)", of_world);
  objects.y_label = "objects found";
  out.push_back({name + "_objects_by_trial", std::move(objects)});

  Figure panoramas = by_trial(missions, world, methods, trials, "panoramas");
  panoramas.title = fmt::format("{}: panoramas per trial", name);
  panoramas.note = "mean over seeds, whiskers: 95% CI (Student t)";
  panoramas.y_label = "panoramas";
  if (name == kPaperWorld) {
    for (const auto& [planner, label, pick] :
         {std::tuple{std::string("csqmi"), std::string("paper: CSQMI (Table I)"), 0},
          std::tuple{std::string("frontier"), std::string("paper: frontier (Table I)"), 1}}) {
      for (std::size_t i = 0; i < methods.size(); ++i) {
        if (methods[i].planner != planner) continue;
        Series s;
        s.name = label;
        s.kind = SeriesKind::kMarkers;
        s.colour = static_cast<int>(i);
        s.slot = static_cast<int>(i);
        for (std::size_t j = 0; j < trials.size(); ++j) {
          for (const PaperTrial& p : kPaperTableI) {
            if (p.trial != trials[j]) continue;
            s.x.push_back(static_cast<double>(j));
            s.y.push_back(pick == 0 ? p.csqmi_panoramas : p.frontier_panoramas);
          }
        }
        if (!s.x.empty()) panoramas.series.push_back(std::move(s));
        break;
      }
    }
  }
  out.push_back({name + "_panoramas_by_trial", std::move(panoramas)});

  Figure scatter;
  scatter.title = fmt::format("{}: objects found against distance travelled", name);
  scatter.note = fmt::format("lenient rule{}; a point per mission", of_world);
  scatter.x_label = "distance travelled (m)";
  scatter.y_label = "objects found";
  add_scatter(scatter, missions, world, methods, "path_length_m", "objects_detected");
  out.push_back({name + "_objects_vs_distance", std::move(scatter)});

  // From the timeline when every finished mission has one, else from the panoramas.
  Figure found;
  if (has_timeline(missions, world, "objects_detected")) {
    found = over_time(missions, world, methods, timeline_of("objects_detected"), true);
    found.note = fmt::format("lenient rule{}; each mission faint, the mean bold", of_world);
  } else {
    found = over_time(missions, world, methods, objects_found_over_time, true);
    found.note = fmt::format("lenient rule{}; an object counts from the first panorama that saw it",
                             of_world);
  }
  found.title = fmt::format("{}: objects found against time", name);
  found.y_label = "objects found";
  out.push_back({name + "_objects_vs_time", std::move(found)});

  Figure captured = over_time(missions, world, methods, panoramas_over_time, true);
  captured.title = fmt::format("{}: panoramas against time", name);
  captured.note = "each mission faint, the mean over missions bold";
  captured.y_label = "panoramas";
  out.push_back({name + "_panoramas_vs_time", std::move(captured)});

  Figure area;
  if (has_timeline(missions, world, "explored_area_m2")) {
    area = over_time(missions, world, methods, timeline_of("explored_area_m2"), false);
    area.note = "each mission faint, the mean over missions bold";
  } else {
    area.x_label = "simulated time to stop (s)";
    area.note = "at the end of each mission: summary.json has no explored area over time";
    add_scatter(area, missions, world, methods, "sim_time_s", "explored_area_m2");
  }
  area.title = fmt::format("{}: explored area against time", name);
  area.y_label = "explored area (m2)";
  out.push_back({name + "_area_vs_time", std::move(area)});
  return out;
}

EvalResult<std::vector<std::filesystem::path>> write_plots(std::span<const MissionResult> missions,
                                                           const std::filesystem::path& folder) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec) return fail(EvalError::kWrite, "cannot create {}: {}", folder.string(), ec.message());
  std::vector<std::string> worlds;
  for (const auto& m : missions) {
    if (std::find(worlds.begin(), worlds.end(), m.key.world) == worlds.end()) {
      worlds.push_back(m.key.world);
    }
  }
  std::vector<std::filesystem::path> written;
  for (const auto& world : worlds) {
    for (const auto& [stem, figure] : evaluation_figures(missions, world)) {
      const std::filesystem::path file = folder / (stem + ".png");
      bool ok = false;
      try {
        ok = cv::imwrite(file.string(), render(figure));
      } catch (const cv::Exception& e) {
        return fail(EvalError::kWrite, "cannot write {}: {}", file.string(), e.what());
      }
      if (!ok) return fail(EvalError::kWrite, "cannot write {}", file.string());
      written.push_back(file);
    }
  }
  return written;
}

}  // namespace vantage::eval
