#pragma once
// The simulated robot in its world, advanced deterministically in simulated time.
//
//   auto sim = Simulation::create(std::move(world), options);
//   sim->command({0.3, 0.0});                      // like a /cmd_vel message, at sim->now()
//   StepOutput out = sim->advance_to(Time::from_seconds(1.0), {.camera = has_subscribers});
//
// Physics steps at DriveOptions::physics_rate on a fixed grid of times from 0; sensor samples
// are taken at k / rate seconds (odometry 50 Hz, laser 40 Hz, camera 30 Hz) from the pose at that
// instant. Every sensor has its own random stream derived from the seed, and a sample whose
// output is not demanded is skipped without touching the others: the same seed and the same
// calls give the same samples, however advance_to is chunked.

#include <cstdint>
#include <vector>

#include <vantage/base/options_fwd.hpp>
#include <vantage/base/planar_scan.hpp>
#include <vantage/base/pose2.hpp>
#include <vantage/base/time.hpp>
#include <vantage/sim/camera.hpp>
#include <vantage/sim/drive.hpp>
#include <vantage/sim/laser.hpp>
#include <vantage/sim/world.hpp>

namespace vantage::sim {

struct SimulationOptions {
  std::uint64_t seed = 1;
  DriveOptions drive;
  OdometryOptions odometry;
  LaserOptions laser;
  CameraOptions camera;
  /// Clearance (metres) of a start pose drawn from the seed when the world names none.
  double start_clearance = 0.35;

  /// start_clearance and the parts' options under "drive.", "odometry.", "laser.", "camera.";
  /// not the seed (any 64-bit number, wider than an integer parameter).
  static const options::Schema<SimulationOptions>& schema();
  SimResult<void> validate() const;
};

/// One odometry sample: the pose of base_link in `odom` (which starts at the start pose) and
/// the measured velocities, plus the ground truth in the world frame (evaluation only).
///
/// pose_covariance is the first-order propagation of the drift model of OdometryOptions along
/// the measured path (per physics step, travelled distance d and turned angle a with their
/// variances; Jacobians of x' = x + d cos(yaw + a/2), y' = y + d sin(yaw + a/2), yaw' = yaw + a):
/// the covariance of (x, y, yaw) of `pose` about the truth, in the odom frame, 0 at the start.
/// The velocity variances are those of the measured velocities within the current physics step.
struct OdometrySample {
  Time stamp;
  Pose2 pose;                        ///< odom <- base_link
  double linear_velocity = 0;        ///< m/s, base_link x (as measured: with drift noise)
  double angular_velocity = 0;       ///< rad/s
  Pose2 ground_truth;                ///< world <- base_link
  double true_linear_velocity = 0;   ///< m/s, what the base really does (evaluation only)
  double true_angular_velocity = 0;  ///< rad/s
  Eigen::Matrix3d pose_covariance = Eigen::Matrix3d::Zero();  ///< (x m, y m, yaw rad)
  double linear_velocity_variance = 0;                        ///< (m/s)^2
  double angular_velocity_variance = 0;                       ///< (rad/s)^2
};

struct ScanSample {
  PlanarScan scan;     ///< frame LaserOptions::frame_id
  Pose2 ground_truth;  ///< world <- base_link at the stamp
};

struct CameraFrame {
  Time stamp;
  RgbdImage image;     ///< frame CameraOptions::frame_id; ground truth in image.objects
  Pose2 ground_truth;  ///< world <- base_link at the stamp
};

struct CollisionEvent {
  Time stamp;
  Pose2 pose;       ///< world <- base_link where the robot was stopped
  int object = -1;  ///< the obstacle: index into World::objects(), or -1 for a wall
};

/// Which outputs a call wants; samples not wanted are skipped (not computed).
struct SensorDemand {
  bool odometry = true;
  bool laser = true;
  bool camera = true;
  /// With camera: shade the images too; false gives frames with the ground truth only
  /// (image.objects as with the images; image.rgb and image.depth empty).
  bool camera_images = true;
};

struct StepOutput {
  std::vector<OdometrySample> odometry;
  std::vector<ScanSample> scans;
  std::vector<CameraFrame> frames;
  std::vector<CollisionEvent> collisions;
};

class Simulation {
 public:
  /// Places the robot at the world's start pose, or at one drawn from the seed.
  static SimResult<Simulation> create(World world, SimulationOptions options);

  /// Sets the velocity command from now() on (a /cmd_vel message); it lapses after
  /// DriveOptions::command_timeout.
  void command(const VelocityCommand& command);
  /// Advances simulated time to t (>= now()) and returns the samples due in (now(), t]
  /// (at the first call: [0, t]).
  StepOutput advance_to(Time t, const SensorDemand& demand = {});

  Time now() const { return now_; }
  const World& world() const { return world_; }
  const SimulationOptions& options() const { return options_; }
  const Laser& laser() const { return laser_; }
  const Camera& camera() const { return camera_; }
  Pose2 start_pose() const { return start_; }
  /// world <- base_link now.
  Pose2 ground_truth() const { return pose_at(now_); }
  /// odom <- base_link now (with drift).
  Pose2 odometry() const { return odom_at(now_); }
  /// The velocity the base actually moves with now.
  VelocityCommand velocity() const { return {v_, w_}; }
  int collision_count() const { return collisions_; }
  bool in_contact() const { return in_contact_; }

 private:
  Simulation(World world, SimulationOptions options, Laser laser, Camera camera, Pose2 start);
  void decide_step();
  Pose2 pose_at(Time t) const;
  Pose2 odom_at(Time t) const;
  /// Covariance of odom_at(t) (see OdometrySample::pose_covariance).
  Eigen::Matrix3d odom_covariance_at(Time t) const;
  RgbdImage pooled_image();
  static Time sample_time(std::int64_t k, double rate);

  World world_;
  SimulationOptions options_;
  Laser laser_;
  Camera camera_;
  Pose2 start_;

  Time now_{0};
  bool started_ = false;
  // Physics: the current step covers [step_start_, step_start_ + step) at (v_, w_).
  Duration step_;
  bool step_decided_ = false;
  Time step_start_{0};
  Pose2 pose_;                      ///< world <- base_link at step_start_
  Pose2 odom_;                      ///< odom <- base_link at step_start_
  double v_ = 0, w_ = 0;            ///< true velocity in this step
  double odom_v_ = 0, odom_w_ = 0;  ///< velocity as odometry measures it in this step
  Eigen::Matrix3d odom_covariance_ = Eigen::Matrix3d::Zero();  ///< of odom_ at step_start_
  double step_linear_variance_ = 0;   ///< of the travelled distance over the whole step, m^2
  double step_angular_variance_ = 0;  ///< of the turned angle over the whole step, rad^2
  VelocityCommand command_;
  Time command_time_{0};
  bool has_command_ = false;
  bool in_contact_ = false;
  int collisions_ = 0;
  std::vector<CollisionEvent> pending_collisions_;

  std::int64_t next_odom_ = 0, next_scan_ = 0, next_frame_ = 0;
  // Image buffers of earlier frames, reused once their frames have been released by the caller
  // (fresh 1.5 MB buffers per frame cost page faults).
  std::vector<RgbdImage> image_pool_;
  std::mt19937_64 odom_rng_;
  std::uint64_t laser_seed_ = 0;
  std::uint64_t camera_key_ = 0;
};

}  // namespace vantage::sim
