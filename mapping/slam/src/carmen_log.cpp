#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <optional>

#include <vantage/slam/carmen_log.hpp>

namespace vantage::slam {
namespace {

constexpr double kFlaserMaxRange = 80.0;   // CARMEN's guess for FLASER lines
constexpr double kSameTimestamp = 1e-6;    // seconds
constexpr std::size_t kMaxBeams = 100000;  // sanity bound on a beam count

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

std::optional<double> to_double(std::string_view s) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) {
    // from_chars rejects "inf"/"nan" spellings some writers use; accept those explicitly.
    if (s == "inf" || s == "+inf") return std::numeric_limits<double>::infinity();
    if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
    return std::nullopt;
  }
  return v;
}

std::optional<std::size_t> to_count(std::string_view s) {
  std::size_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

// Sequential reader of one line's fields; errors name the file, line, message and field.
class Fields {
 public:
  Fields(std::string_view origin, std::size_t line, std::string_view type,
         std::vector<std::string_view> tokens)
      : origin_(origin), line_(line), type_(type), tokens_(std::move(tokens)) {}

  std::size_t remaining() const { return tokens_.size() - next_; }

  CarmenResult<double> number(std::string_view what) {
    if (next_ >= tokens_.size()) return missing(what);
    const std::string_view token = tokens_[next_];
    const auto v = to_double(token);
    if (!v) {
      return fail(CarmenError::kMalformed, "{}:{}: {} field {} ({}) is not a number: '{}'", origin_,
                  line_, type_, next_, what, token);
    }
    ++next_;
    return *v;
  }
  CarmenResult<std::size_t> count(std::string_view what) {
    if (next_ >= tokens_.size()) return missing(what);
    const std::string_view token = tokens_[next_];
    const auto v = to_count(token);
    if (!v || *v > kMaxBeams) {
      return fail(CarmenError::kMalformed,
                  "{}:{}: {} field {} ({}) must be a count in [0, {}], got '{}'", origin_, line_,
                  type_, next_, what, kMaxBeams, token);
    }
    ++next_;
    return *v;
  }
  CarmenResult<Pose2> pose(std::string_view what) {
    auto x = number(what);
    if (!x) return std::unexpected(x.error());
    auto y = number(what);
    if (!y) return std::unexpected(y.error());
    auto t = number(what);
    if (!t) return std::unexpected(t.error());
    return Pose2{*x, *y, *t};
  }
  CarmenResult<std::vector<float>> numbers(std::size_t n, std::string_view what) {
    if (remaining() < n) return missing(what);
    std::vector<float> out;
    out.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      auto v = number(what);
      if (!v) return std::unexpected(v.error());
      out.push_back(static_cast<float>(*v));
    }
    return out;
  }
  /// The trailer `ipc_timestamp host logger_timestamp`; returns the ipc timestamp.
  CarmenResult<double> trailer() {
    auto ts = number("ipc_timestamp");
    if (!ts) return ts;
    if (next_ >= tokens_.size()) return missing("ipc_hostname");
    ++next_;
    auto logger = number("logger_timestamp");
    if (!logger) return logger;
    if (next_ != tokens_.size()) {
      return fail(CarmenError::kMalformed,
                  "{}:{}: {} has {} fields, {} unexpected after the trailer", origin_, line_, type_,
                  tokens_.size(), tokens_.size() - next_);
    }
    return *ts;
  }

 private:
  std::unexpected<Failure<CarmenError>> missing(std::string_view what) const {
    return fail(CarmenError::kMalformed, "{}:{}: {} line ends after {} fields, expected {}",
                origin_, line_, type_, tokens_.size(), what);
  }

  std::string_view origin_;
  std::size_t line_;
  std::string_view type_;
  std::vector<std::string_view> tokens_;
  std::size_t next_ = 1;  // tokens_[0] is the message type
};

// Readings at or beyond the maximum range are the sensor's "no return".
void fill_ranges(PlanarScan& scan, std::vector<float> ranges) {
  for (float& r : ranges) {
    if (std::isfinite(r) && r >= scan.range_max) r = std::numeric_limits<float>::infinity();
  }
  scan.ranges = std::move(ranges);
}

CarmenResult<CarmenOdometry> parse_odom(Fields& f, std::size_t line) {
  CarmenOdometry o;
  o.line = line;
  auto pose = f.pose("x y theta");
  if (!pose) return std::unexpected(pose.error());
  auto tv = f.number("tv");
  if (!tv) return std::unexpected(tv.error());
  auto rv = f.number("rv");
  if (!rv) return std::unexpected(rv.error());
  auto accel = f.number("accel");
  if (!accel) return std::unexpected(accel.error());
  auto ts = f.trailer();
  if (!ts) return std::unexpected(ts.error());
  o.pose = *pose;
  o.tv = *tv;
  o.rv = *rv;
  o.accel = *accel;
  o.timestamp = *ts;
  return o;
}

double guess_increment(std::size_t n) {
  constexpr double kPi = std::numbers::pi;
  if (n == 180 || n == 181) return kPi / 180.0;
  if (n == 360 || n == 361) return kPi / 360.0;
  if (n == 400 || n == 401) return kPi / 720.0;
  return n > 1 ? kPi / static_cast<double>(n - 1) : 0.0;
}

CarmenResult<CarmenLaser> parse_flaser(Fields& f, std::size_t line) {
  CarmenLaser l;
  l.kind = CarmenLaser::Kind::kFlaser;
  l.line = line;
  auto n = f.count("num_readings");
  if (!n) return std::unexpected(n.error());
  auto ranges = f.numbers(*n, "range readings");
  if (!ranges) return std::unexpected(ranges.error());
  auto laser = f.pose("laser x y theta");
  if (!laser) return std::unexpected(laser.error());
  auto robot = f.pose("robot x y theta");
  if (!robot) return std::unexpected(robot.error());
  auto ts = f.trailer();
  if (!ts) return std::unexpected(ts.error());
  l.timestamp = *ts;
  l.laser_pose = *laser;
  l.robot_pose = *robot;
  l.scan.stamp = Time::from_seconds(*ts);
  l.scan.angle_min = -0.5 * std::numbers::pi;
  l.scan.angle_increment = guess_increment(*n);
  l.scan.range_min = 0.0;
  l.scan.range_max = kFlaserMaxRange;
  fill_ranges(l.scan, std::move(*ranges));
  return l;
}

CarmenResult<CarmenLaser> parse_robotlaser(Fields& f, std::size_t line) {
  CarmenLaser l;
  l.kind = CarmenLaser::Kind::kRobotLaser1;
  l.line = line;
  double header[7];
  constexpr std::string_view kHeader[7] = {
      "laser_type", "start_angle", "fov", "angular_res", "max_range", "accuracy", "remission_mode"};
  for (int i = 0; i < 7; ++i) {
    auto v = f.number(kHeader[i]);
    if (!v) return std::unexpected(v.error());
    header[i] = *v;
  }
  auto n = f.count("num_readings");
  if (!n) return std::unexpected(n.error());
  auto ranges = f.numbers(*n, "range readings");
  if (!ranges) return std::unexpected(ranges.error());
  auto n_rem = f.count("num_remissions");
  if (!n_rem) return std::unexpected(n_rem.error());
  auto remissions = f.numbers(*n_rem, "remission readings");
  if (!remissions) return std::unexpected(remissions.error());
  auto laser = f.pose("laser x y theta");
  if (!laser) return std::unexpected(laser.error());
  auto robot = f.pose("robot x y theta");
  if (!robot) return std::unexpected(robot.error());
  constexpr std::string_view kTail[5] = {"laser_tv", "laser_rv", "forward_safety_dist",
                                         "side_safety_dist", "turn_axis"};
  for (const std::string_view what : kTail) {
    auto v = f.number(what);
    if (!v) return std::unexpected(v.error());
  }
  auto ts = f.trailer();
  if (!ts) return std::unexpected(ts.error());
  l.timestamp = *ts;
  l.laser_pose = *laser;
  l.robot_pose = *robot;
  l.scan.stamp = Time::from_seconds(*ts);
  l.scan.angle_min = header[1];
  l.scan.angle_increment = header[3];
  l.scan.range_min = 0.0;
  l.scan.range_max = header[4];
  fill_ranges(l.scan, std::move(*ranges));
  if (*n_rem == *n) l.scan.intensities = std::move(*remissions);
  return l;
}

}  // namespace

std::string_view to_string(CarmenError code) {
  switch (code) {
    case CarmenError::kFile:
      return "file";
    case CarmenError::kMalformed:
      return "malformed line";
    case CarmenError::kNoOdometry:
      return "no odometry";
  }
  return "unknown";
}

CarmenResult<CarmenLog> parse_carmen_log(std::istream& in, std::string_view origin) {
  CarmenLog log;
  std::string text;
  std::size_t line_no = 0;
  while (std::getline(in, text)) {
    ++line_no;
    std::vector<std::string_view> tokens = split(text);
    if (tokens.empty() || tokens[0].front() == '#') {
      ++log.skipped_lines;
      continue;
    }
    const std::string_view type = tokens[0];
    if (type == "PARAM") {
      if (tokens.size() >= 3) log.params[std::string(tokens[1])] = std::string(tokens[2]);
      ++log.skipped_lines;
      continue;
    }
    if (type != "ODOM" && type != "FLASER" && type != "ROBOTLASER1") {
      ++log.skipped_types[std::string(type)];
      ++log.skipped_lines;
      continue;
    }
    Fields fields(origin, line_no, type, std::move(tokens));
    if (type == "ODOM") {
      auto o = parse_odom(fields, line_no);
      if (!o) return std::unexpected(o.error());
      log.messages.emplace_back(std::move(*o));
      ++log.odometry_count;
    } else {
      auto l = type == "FLASER" ? parse_flaser(fields, line_no) : parse_robotlaser(fields, line_no);
      if (!l) return std::unexpected(l.error());
      log.messages.emplace_back(std::move(*l));
      ++log.laser_count;
    }
  }
  if (in.bad()) return fail(CarmenError::kFile, "{}: read error after line {}", origin, line_no);
  log.lines = line_no;
  return log;
}

CarmenResult<CarmenLog> read_carmen_log(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return fail(CarmenError::kFile, "{}: cannot open the log", path.string());
  return parse_carmen_log(in, path.string());
}

bool written_by_gmapping(const CarmenLog& log) {
  return log.skipped_types.contains("NEFF");
}

CarmenResult<std::vector<CarmenScan>> carmen_scans(const CarmenLog& log, OdometrySource source) {
  std::vector<CarmenScan> out;
  out.reserve(log.laser_count);
  const CarmenOdometry* last_odom = nullptr;
  const CarmenLaser* previous = nullptr;
  for (const CarmenMessage& message : log.messages) {
    if (const auto* odom = std::get_if<CarmenOdometry>(&message)) {
      last_odom = odom;
      continue;
    }
    const CarmenLaser& laser = std::get<CarmenLaser>(message);
    CarmenScan s;
    s.timestamp = laser.timestamp;
    s.line = laser.line;
    s.scan = laser.scan;
    s.laser_mount = relative(laser.robot_pose, laser.laser_pose);
    s.log_pose = laser.robot_pose;
    if (source == OdometrySource::kLaserLine) {
      s.odometry = laser.robot_pose;
    } else {
      if (!last_odom || std::abs(last_odom->timestamp - laser.timestamp) > kSameTimestamp) {
        return fail(CarmenError::kNoOdometry,
                    "line {}: the laser line at t = {} has no ODOM line with the same timestamp "
                    "before it (last ODOM: {})",
                    laser.line, laser.timestamp,
                    last_odom
                        ? fmt::format("line {}, t = {}", last_odom->line, last_odom->timestamp)
                        : std::string("none"));
      }
      if (source == OdometrySource::kPrecedingOdom || out.empty()) {
        s.odometry = last_odom->pose;
      } else {
        s.odometry = out.back().odometry * relative(previous->robot_pose, last_odom->pose);
      }
    }
    previous = &laser;
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace vantage::slam
