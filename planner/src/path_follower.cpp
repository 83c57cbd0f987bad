#include <algorithm>
#include <cmath>

#include <vantage/base/options.hpp>
#include <vantage/planner/path_follower.hpp>

namespace vantage::planner {

std::string_view to_string(FollowerState state) {
  switch (state) {
    case FollowerState::kIdle:
      return "idle";
    case FollowerState::kFollowing:
      return "following";
    case FollowerState::kBlocked:
      return "blocked";
    case FollowerState::kRotating:
      return "rotating";
    case FollowerState::kBackingOff:
      return "backing_off";
    case FollowerState::kSucceeded:
      return "succeeded";
    case FollowerState::kFailed:
      return "failed";
  }
  return "unknown";
}

const options::Schema<FollowerOptions>& FollowerOptions::schema() {
  static const options::Schema<FollowerOptions> schema = [] {
    using F = FollowerOptions;
    options::Schema<F> s;
    s.add("max_linear", &F::max_linear, {0.01, 5.0}, "m/s", "Forward speed limit")
        .add("max_angular", &F::max_angular, {0.01, 10.0}, "rad/s", "Turn rate limit")
        .add("max_linear_accel", &F::max_linear_accel, {0.01, 20.0}, "m/s^2",
             "Linear acceleration limit")
        .add("max_angular_accel", &F::max_angular_accel, {0.01, 50.0}, "rad/s^2",
             "Angular acceleration limit")
        .add("lookahead", &F::lookahead, {0.05, 10.0}, "m",
             "Pure-pursuit look-ahead along the path")
        .add("heading_gain", &F::heading_gain, {0.01, 100.0}, "",
             "rad/s of turn per rad of heading error")
        .add("rotate_in_place", &F::rotate_in_place, {0.01, 3.15}, "rad",
             "Heading errors above this turn on the spot")
        .add("goal_tolerance", &F::goal_tolerance, {0.01, 5.0}, "m",
             "Distance from the goal that counts as arrived")
        .add("robot_radius", &F::robot_radius, {0.0, 5.0}, "m", "Radius of the robot's disc")
        .add("safety_margin", &F::safety_margin, {0.0, 2.0}, "m",
             "Distance kept between the robot and what the scan sees")
        .add("blocked_timeout", &F::blocked_timeout, {0.0, 600.0}, "s",
             "Time blocked before a recovery")
        .add("recovery_rotation", &F::recovery_rotation, {0.0, 12.57}, "rad",
             "Angle turned in place by a recovery")
        .add("backoff_distance", &F::backoff_distance, {0.0, 5.0}, "m",
             "Distance reversed by a recovery")
        .add("backoff_speed", &F::backoff_speed, {0.01, 2.0}, "m/s",
             "Reversing speed of a recovery")
        .add("max_recoveries", &F::max_recoveries, {0, 100}, "", "Recoveries before the goal fails")
        .add("progress_distance", &F::progress_distance, {0.01, 100.0}, "m",
             "Distance the robot must gain towards the goal ...")
        .add("progress_timeout", &F::progress_timeout, {0.1, 3600.0}, "s",
             "... within this time, or it recovers")
        .add("scan_timeout", &F::scan_timeout, {0.01, 60.0}, "s",
             "Age of the latest scan at which the robot stops for want of one");
    return s;
  }();
  return schema;
}

PlannerResult<void> FollowerOptions::validate() const {
  if (auto e = schema().check_fields(*this)) {
    return fail(PlannerError::kInvalidOptions, "controller.{}", *e);
  }
  return {};
}

PlannerResult<PathFollower> PathFollower::create(const FollowerOptions& options) {
  if (auto ok = options.validate(); !ok) return std::unexpected(ok.error());
  return PathFollower(options);
}

void PathFollower::set_path(std::vector<Eigen::Vector2d> points, Time now, bool keep_recoveries) {
  path_ = std::move(points);
  closest_ = 0;
  if (path_.empty()) {
    state_ = FollowerState::kIdle;
    return;
  }
  state_ = FollowerState::kFollowing;
  if (!keep_recoveries) recoveries_ = 0;
  progress_time_ = now;
  progress_best_ = 1e18;
}

void PathFollower::clear() {
  path_.clear();
  state_ = FollowerState::kIdle;
}

PathFollower::Clearance PathFollower::clearance(const PlanarScan& scan,
                                                const Pose2& laser_in_base) const {
  Clearance c;
  const double half_width = options_.robot_radius + 0.5 * options_.safety_margin;
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    if (!scan.is_hit(i)) continue;
    const double a = scan.angle(i);
    const Eigen::Vector2d p =
        laser_in_base.transform(scan.ranges[i] * Eigen::Vector2d(std::cos(a), std::sin(a)));
    if (std::abs(p.y()) > half_width) continue;
    if (p.x() >= 0.0) {
      c.ahead = std::min(c.ahead, p.x() - options_.robot_radius);
    } else if (-p.x() - options_.robot_radius <
               options_.backoff_distance + options_.safety_margin) {
      c.behind_clear = false;
    }
  }
  return c;
}

Twist PathFollower::limit(Twist target, double dt) const {
  target.linear = std::clamp(target.linear, -options_.max_linear, options_.max_linear);
  target.angular = std::clamp(target.angular, -options_.max_angular, options_.max_angular);
  const double dv = options_.max_linear_accel * dt;
  const double dw = options_.max_angular_accel * dt;
  return {last_.linear + std::clamp(target.linear - last_.linear, -dv, dv),
          last_.angular + std::clamp(target.angular - last_.angular, -dw, dw)};
}

FollowerOutput PathFollower::update(Time now, const Pose2& pose, const PlanarScan* scan,
                                    const Pose2& laser_in_base) {
  const double dt = last_time_ ? std::clamp(to_seconds(now - *last_time_), 0.0, 0.5) : 0.0;
  last_time_ = now;
  FollowerOutput out;
  Twist target{};
  const Eigen::Vector2d position = pose.translation();
  const bool scan_fresh = scan != nullptr && to_seconds(now - scan->stamp) <= options_.scan_timeout;
  const Clearance free = scan_fresh ? clearance(*scan, laser_in_base) : Clearance{0.0, false};
  // The fastest forward speed that can still stop before what the scan sees.
  const double allowed = std::sqrt(
      std::max(0.0, 2.0 * options_.max_linear_accel * (free.ahead - options_.safety_margin)));

  const auto start_recovery = [&]() {
    if (recoveries_ >= options_.max_recoveries) {
      state_ = FollowerState::kFailed;
      return;
    }
    ++recoveries_;
    state_ = FollowerState::kRotating;
    rotated_ = 0.0;
    last_yaw_ = pose.yaw;
  };

  if (!path_.empty() &&
      (state_ == FollowerState::kFollowing || state_ == FollowerState::kBlocked)) {
    const Eigen::Vector2d goal = path_.back();
    const double to_goal = (goal - position).norm();
    if (to_goal <= options_.goal_tolerance) {
      state_ = FollowerState::kSucceeded;
    } else {
      if (to_goal < progress_best_ - options_.progress_distance || progress_best_ > 1e17) {
        progress_best_ = to_goal;
        progress_time_ = now;
      } else if (to_seconds(now - progress_time_) > options_.progress_timeout) {
        progress_best_ = to_goal;
        progress_time_ = now;
        start_recovery();
      }
    }
    if (state_ == FollowerState::kFollowing || state_ == FollowerState::kBlocked) {
      // Nearest path point, searched forward a few metres from the last one.
      double best = (path_[closest_] - position).squaredNorm();
      double walked = 0.0;
      for (std::size_t k = closest_ + 1; k < path_.size() && walked < 2.0; ++k) {
        walked += (path_[k] - path_[k - 1]).norm();
        const double d = (path_[k] - position).squaredNorm();
        if (d < best) {
          best = d;
          closest_ = k;
        }
      }
      // The look-ahead point.
      Eigen::Vector2d carrot = path_.back();
      double along = 0.0;
      for (std::size_t k = closest_ + 1; k < path_.size(); ++k) {
        along += (path_[k] - path_[k - 1]).norm();
        if (along >= options_.lookahead) {
          carrot = path_[k];
          break;
        }
      }
      const Eigen::Vector2d to = carrot - position;
      const double error =
          to.squaredNorm() > 1e-12 ? angle_diff(std::atan2(to.y(), to.x()), pose.yaw) : 0.0;
      target.angular = options_.heading_gain * error;
      bool wants_forward = false;
      if (std::abs(error) <= options_.rotate_in_place) {
        target.linear = options_.max_linear * (1.0 - std::abs(error) / options_.rotate_in_place);
        target.linear =
            std::min(target.linear, std::sqrt(2.0 * options_.max_linear_accel * to_goal));
        wants_forward = true;
      }
      if (wants_forward && allowed < 0.02) {
        if (state_ != FollowerState::kBlocked) {
          state_ = FollowerState::kBlocked;
          blocked_since_ = now;
        }
        target = {};
        if (to_seconds(now - blocked_since_) > options_.blocked_timeout) start_recovery();
      } else {
        state_ = FollowerState::kFollowing;
        target.linear = std::min(target.linear, allowed);
      }
    }
  }

  if (state_ == FollowerState::kRotating) {
    rotated_ += std::abs(angle_diff(pose.yaw, last_yaw_));
    last_yaw_ = pose.yaw;
    if (rotated_ >= options_.recovery_rotation) {
      state_ = FollowerState::kBackingOff;
      backoff_start_ = position;
    } else {
      target = {0.0, 0.5 * options_.max_angular};
    }
  }
  if (state_ == FollowerState::kBackingOff) {
    if (!free.behind_clear || (position - backoff_start_).norm() >= options_.backoff_distance) {
      state_ = FollowerState::kFollowing;
      out.replan = true;
      progress_time_ = now;
      progress_best_ = 1e18;
      target = {};
    } else {
      target = {-options_.backoff_speed, 0.0};
    }
  }
  if (state_ == FollowerState::kSucceeded || state_ == FollowerState::kFailed ||
      state_ == FollowerState::kIdle) {
    target = {};
  }
  out.cmd = limit(target, dt);
  // Never drive forward faster than what can still stop (even against the acceleration limit).
  if (out.cmd.linear > allowed && state_ != FollowerState::kBackingOff) {
    out.cmd.linear = std::max(0.0, std::min(out.cmd.linear, allowed));
  }
  last_ = out.cmd;
  out.state = state_;
  return out;
}

}  // namespace vantage::planner
