#include <algorithm>
#include <cmath>

#include <vantage/base/options.hpp>
#include <vantage/sim/simulation.hpp>

#include "noise.hpp"

namespace vantage::sim {
namespace {

// A robot that touched an obstacle is out of contact again once it is this far from it.
constexpr double kContactMargin = 0.01;  // metres

double approach(double current, double target, double max_change) {
  return current + std::clamp(target - current, -max_change, max_change);
}

}  // namespace

const options::Schema<SimulationOptions>& SimulationOptions::schema() {
  static const options::Schema<SimulationOptions> schema = [] {
    options::Schema<SimulationOptions> s;
    s.add("start_clearance", &SimulationOptions::start_clearance, {0.01, 10.0}, "m",
          "Clearance of a start pose drawn from the seed when the world names none")
        .nest("drive", &SimulationOptions::drive, DriveOptions::schema())
        .nest("odometry", &SimulationOptions::odometry, OdometryOptions::schema())
        .nest("laser", &SimulationOptions::laser, LaserOptions::schema())
        .nest("camera", &SimulationOptions::camera, CameraOptions::schema());
    return s;
  }();
  return schema;
}

SimResult<void> SimulationOptions::validate() const {
  // The parts first: their messages name their options with the part ("camera.width").
  if (auto r = drive.validate(); !r) return r;
  if (auto r = odometry.validate(); !r) return r;
  if (auto r = laser.validate(); !r) return r;
  if (auto r = camera.validate(); !r) return r;
  if (auto e = schema().check_fields(*this)) return fail(SimError::kOption, "{}", *e);
  if (!(start_clearance >= drive.radius)) {
    return fail(SimError::kOption,
                "start_clearance ({} m) must be at least the robot radius ({} m)", start_clearance,
                drive.radius);
  }
  return {};
}

SimResult<Simulation> Simulation::create(World world, SimulationOptions options) {
  if (auto r = options.validate(); !r) return std::unexpected(r.error());
  if (options.camera.mount.z >= world.wall_height() ||
      options.laser.mount.z >= world.wall_height()) {
    return fail(SimError::kOption, "sensors must be mounted below the wall height ({} m)",
                world.wall_height());
  }
  auto laser = Laser::create(options.laser);
  if (!laser) return std::unexpected(laser.error());
  auto camera = Camera::create(options.camera);
  if (!camera) return std::unexpected(camera.error());
  Pose2 start;
  if (world.start_pose()) {
    start = *world.start_pose();
  } else {
    auto chosen =
        world.choose_start(options.start_clearance, detail::mix64(options.seed ^ 0x57A27));
    if (!chosen) return std::unexpected(chosen.error());
    start = *chosen;
  }
  if (world.disc_collides(start.translation(), options.drive.radius, options.drive.body_height)) {
    return fail(SimError::kStartBlocked,
                "world '{}': the start pose ({:.2f}, {:.2f}) collides with a wall or an object",
                world.properties().name, start.x, start.y);
  }
  return Simulation(std::move(world), std::move(options), std::move(*laser), std::move(*camera),
                    start);
}

Simulation::Simulation(World world, SimulationOptions options, Laser laser, Camera camera,
                       Pose2 start)
    : world_(std::move(world)),
      options_(std::move(options)),
      laser_(std::move(laser)),
      camera_(std::move(camera)),
      start_(start),
      step_(Duration(std::llround(1e9 / options_.drive.physics_rate))),
      pose_(start),
      odom_rng_(detail::mix64(options_.seed ^ 0x0D0E7)),
      laser_seed_(detail::mix64(options_.seed ^ 0x1A5E2)),
      camera_key_(detail::mix64(options_.seed ^ 0xCA3E2A)) {
  if (options_.odometry.start_at_world_pose) odom_ = start;
}

void Simulation::command(const VelocityCommand& command) {
  command_ = command;
  command_time_ = now_;
  has_command_ = true;
}

Time Simulation::sample_time(std::int64_t k, double rate) {
  return Time(std::llround(static_cast<double>(k) * 1e9 / rate));
}

Pose2 Simulation::pose_at(Time t) const {
  if (!step_decided_) return pose_;
  return integrate_motion(pose_, v_, w_, to_seconds(t - step_start_));
}

Pose2 Simulation::odom_at(Time t) const {
  if (!step_decided_) return odom_;
  return integrate_motion(odom_, odom_v_, odom_w_, to_seconds(t - step_start_));
}

Eigen::Matrix3d Simulation::odom_covariance_at(Time t) const {
  if (!step_decided_) return odom_covariance_;
  // The part of the step up to t: its motion and (random walk) its variances scale with f.
  const double dt = to_seconds(step_);
  const double f = to_seconds(t - step_start_) / dt;
  const double d = odom_v_ * dt * f, a = odom_w_ * dt * f;
  const double m = odom_.yaw + 0.5 * a;
  const double c = std::cos(m), s = std::sin(m);
  Eigen::Matrix3d F = Eigen::Matrix3d::Identity();
  F(0, 2) = -d * s;
  F(1, 2) = d * c;
  Eigen::Matrix<double, 3, 2> G;
  G << c, -0.5 * d * s, s, 0.5 * d * c, 0.0, 1.0;
  const Eigen::Vector2d q(step_linear_variance_ * f, step_angular_variance_ * f);
  return F * odom_covariance_ * F.transpose() + G * q.asDiagonal() * G.transpose();
}

void Simulation::decide_step() {
  const DriveOptions& d = options_.drive;
  const double dt = to_seconds(step_);
  VelocityCommand target;
  if (has_command_ && step_start_ - command_time_ <= d.command_timeout) {
    target.linear = std::clamp(command_.linear, -d.max_linear_speed, d.max_linear_speed);
    target.angular = std::clamp(command_.angular, -d.max_angular_speed, d.max_angular_speed);
  }
  double v = approach(v_, target.linear, d.max_linear_acceleration * dt);
  double w = approach(w_, target.angular, d.max_angular_acceleration * dt);
  if (in_contact_ &&
      !world_.disc_collides(pose_.translation(), d.radius + kContactMargin, d.body_height)) {
    in_contact_ = false;
  }
  if (v != 0.0) {
    const Pose2 end = integrate_motion(pose_, v, w, dt);
    if (const auto obstacle = world_.disc_contact(end.translation(), d.radius, d.body_height)) {
      v = 0.0;
      w = 0.0;
      if (!in_contact_) {
        in_contact_ = true;
        ++collisions_;
        pending_collisions_.push_back({step_start_, pose_, *obstacle});
      }
    }
  }
  v_ = v;
  w_ = w;
  // Odometry drift for this step (a random walk in travelled distance and turned angle).
  const OdometryOptions& n = options_.odometry;
  const double dist = std::abs(v * dt), turn = std::abs(w * dt);
  double e_lin = 0.0, e_ang = 0.0;
  step_linear_variance_ = n.linear_noise * n.linear_noise * dist;
  step_angular_variance_ = n.angular_noise * n.angular_noise * turn +
                           n.angular_per_linear_noise * n.angular_per_linear_noise * dist;
  if (dist > 0.0 || turn > 0.0) {
    std::normal_distribution<double> unit(0.0, 1.0);
    e_lin = std::sqrt(step_linear_variance_) * unit(odom_rng_);
    e_ang = std::sqrt(step_angular_variance_) * unit(odom_rng_);
  }
  odom_v_ = v + e_lin / dt;
  odom_w_ = w + e_ang / dt;
  step_decided_ = true;
}

RgbdImage Simulation::pooled_image() {
  constexpr std::size_t kPoolSize = 8;
  const auto unshared = [](const cv::Mat& m) { return m.u != nullptr && m.u->refcount == 1; };
  for (RgbdImage& pooled : image_pool_) {
    if (unshared(pooled.rgb) && unshared(pooled.depth)) return {pooled.rgb, pooled.depth, {}};
  }
  const CameraOptions& o = options_.camera;
  RgbdImage fresh{cv::Mat(o.height, o.width, CV_8UC3), cv::Mat(o.height, o.width, CV_16UC1), {}};
  if (image_pool_.size() < kPoolSize) image_pool_.push_back({fresh.rgb, fresh.depth, {}});
  return fresh;
}

StepOutput Simulation::advance_to(Time t, const SensorDemand& demand) {
  StepOutput out;
  if (t < now_) t = now_;
  const double odom_rate = options_.odometry.rate, laser_rate = options_.laser.rate,
               camera_rate = options_.camera.rate;
  while (true) {
    const Time step_end = step_start_ + step_;
    const Time t_odom = sample_time(next_odom_, odom_rate);
    const Time t_scan = sample_time(next_scan_, laser_rate);
    const Time t_frame = sample_time(next_frame_, camera_rate);
    const Time next = std::min({t_odom, t_scan, t_frame});
    if (next < step_end && next <= t) {
      if (next > step_start_ && !step_decided_) decide_step();
      if (t_odom == next) {
        if (demand.odometry) {
          const double dt = to_seconds(step_);
          OdometrySample sample;
          sample.stamp = next;
          sample.pose = odom_at(next);
          sample.linear_velocity = odom_v_;
          sample.angular_velocity = odom_w_;
          sample.ground_truth = pose_at(next);
          sample.true_linear_velocity = v_;
          sample.true_angular_velocity = w_;
          sample.pose_covariance = odom_covariance_at(next);
          // The measured velocity of a step is its motion plus the step's error, over dt.
          sample.linear_velocity_variance = step_linear_variance_ / (dt * dt);
          sample.angular_velocity_variance = step_angular_variance_ / (dt * dt);
          out.odometry.push_back(sample);
        }
        ++next_odom_;
      } else if (t_scan == next) {
        if (demand.laser) {
          const Pose2 truth = pose_at(next);
          std::mt19937_64 rng(detail::mix64(laser_seed_ + static_cast<std::uint64_t>(next_scan_)));
          out.scans.push_back({laser_.scan(world_, truth, next, rng), truth});
        }
        ++next_scan_;
      } else {
        if (demand.camera) {
          CameraFrame frame;
          frame.stamp = next;
          frame.ground_truth = pose_at(next);
          if (demand.camera_images) {
            frame.image = pooled_image();
            camera_.render(world_, frame.ground_truth,
                           detail::mix64(camera_key_ + static_cast<std::uint64_t>(next_frame_)),
                           frame.image);
          } else {
            camera_.view_objects(world_, frame.ground_truth, frame.image);
          }
          out.frames.push_back(std::move(frame));
        }
        ++next_frame_;
      }
      continue;
    }
    if (step_end <= t) {
      if (!step_decided_) decide_step();
      pose_ = pose_at(step_end);
      odom_covariance_ = odom_covariance_at(step_end);
      odom_ = odom_at(step_end);
      step_start_ = step_end;
      step_decided_ = false;
      continue;
    }
    break;
  }
  if (t > step_start_ && !step_decided_) decide_step();
  now_ = t;
  out.collisions = std::move(pending_collisions_);
  pending_collisions_.clear();
  return out;
}

}  // namespace vantage::sim
