#pragma once
// Wheel odometry with a systematic and random error model.
#include "visnav/core/rng.hpp"
#include "visnav/geometry/pose2.hpp"
#include "visnav/robot/diff_drive.hpp"

namespace visnav::robot {

struct OdometryNoise {
  /// Standard deviation of the fractional error of each wheel's measured speed, drawn
  /// independently per wheel and per update (measured = encoder * (1 + sigma * N(0, 1))).
  double wheel_speed_sigma = 0.0;
  /// Systematic fraction of each wheel's rotation lost to slip at the ground, in (-1, 1): the
  /// wheel (and its encoder) turns by w, the ground contact moves by (1 - slip) * r * w. A
  /// negative value models a wheel whose effective rolling radius is larger than nominal.
  double slip_left = 0.0;
  double slip_right = 0.0;
  /// Fractional error of the wheel radius the odometry assumes: r_assumed = r (1 + radius_error).
  double radius_error = 0.0;

  /// Throws visnav::Error for negative or non-finite sigma, slip outside (-1, 1), or
  /// radius_error <= -1.
  void validate() const;
  /// The ground speeds (the ones that move the robot, in wheel rad/s) of wheels turning at
  /// `rotation`: rotation * (1 - slip).
  WheelSpeeds ground_speeds(const WheelSpeeds& rotation) const;
};

/// Dead reckoning from wheel encoders, integrated by exact arcs (geometry::integrate_arc): within
/// one update the measured speeds are constant.
class WheelOdometry {
 public:
  WheelOdometry(const DiffDriveParams& params, const geometry::Pose2& start,
                const OdometryNoise& noise = {});

  /// One step of length dt in which the robot *truly* moved as wheels rolling without slip at
  /// `true_ground_speeds` would (so with zero noise the odometry reproduces the true motion).
  /// The encoders see ground / (1 - slip), plus random fractional noise from `rng`, and the
  /// speeds are turned into a twist with the assumed (possibly wrong) wheel radius.
  void update(const WheelSpeeds& true_ground_speeds, double dt, Rng& rng);

  const geometry::Pose2& pose() const { return pose_; }
  /// Encoder speeds of the last update (rad/s, after noise).
  const WheelSpeeds& measured_speeds() const { return measured_; }
  /// Twist the odometry believed during the last update.
  const geometry::Twist2& measured_twist() const { return twist_; }
  /// Total path length the odometry believes it has travelled (m).
  double distance() const { return distance_; }
  void reset(const geometry::Pose2& pose);

 private:
  DiffDriveParams params_;
  DiffDriveParams assumed_;  // with the assumed wheel radius
  OdometryNoise noise_;
  geometry::Pose2 pose_;
  WheelSpeeds measured_;
  geometry::Twist2 twist_;
  double distance_ = 0.0;
};

}  // namespace visnav::robot
