#pragma once
// A simulated differential-drive robot: the same robot::Robot interface as hardware, plus access
// to ground truth. Its drive obeys the wheel speed and acceleration limits, its true motion
// includes wheel slip, and its odometry is what the encoders (with noise) report.
#include "visnav/core/rng.hpp"
#include "visnav/geometry/pose2.hpp"
#include "visnav/robot/diff_drive.hpp"
#include "visnav/robot/odometry.hpp"
#include "visnav/robot/robot.hpp"

namespace visnav::sim {

class SimulatedRobot : public robot::Robot {
 public:
  /// Throws visnav::Error for invalid params or noise. `rng` drives the odometry noise only.
  SimulatedRobot(const robot::DiffDriveParams& params, const geometry::Pose2& start,
                 const robot::OdometryNoise& noise = {}, Rng rng = Rng(1));

  /// Stores the twist as wheel speed set-points (a non-finite twist means stop). Takes effect at
  /// the next step().
  void command(const geometry::Twist2& twist) override;
  /// Dead-reckoning pose from the (noisy) wheel encoders.
  geometry::Pose2 odometry() const override { return odometry_.pose(); }
  /// Zero set-points; the wheels decelerate within max_wheel_accel over the next steps.
  void stop() override { command({}); }

  /// Advances time by dt (s, >= 0): the set-points are saturated to max_wheel_speed (both
  /// wheels scaled together), the actual wheel speeds move towards them within
  /// max_wheel_accel * dt and are then held for the step (zero-order hold), the true pose is
  /// integrated exactly along the arc of the ground speeds (after slip), and the odometry
  /// integrates the encoder readings.
  void step(double dt);

  const geometry::Pose2& true_pose() const { return true_pose_; }
  /// Actual wheel rotation speeds (rad/s) during the last step.
  const robot::WheelSpeeds& wheel_speeds() const { return wheels_; }
  /// Set-points from the last command() (before saturation).
  const robot::WheelSpeeds& commanded_wheel_speeds() const { return commanded_; }
  /// The true body twist during the last step (ground speeds, after slip).
  geometry::Twist2 actual_twist() const;
  /// Simulated time (s) since construction or reset().
  double time() const { return time_; }
  /// True path length travelled (m).
  double distance_travelled() const { return distance_; }
  const robot::DiffDriveParams& params() const { return params_; }
  const robot::WheelOdometry& wheel_odometry() const { return odometry_; }

  /// Puts the robot at rest at `pose`; odometry restarts there too.
  void reset(const geometry::Pose2& pose);

 private:
  robot::DiffDriveParams params_;
  robot::OdometryNoise noise_;
  Rng rng_;
  geometry::Pose2 true_pose_;
  robot::WheelOdometry odometry_;
  robot::WheelSpeeds commanded_;
  robot::WheelSpeeds wheels_;
  double time_ = 0.0;
  double distance_ = 0.0;
};

}  // namespace visnav::sim
