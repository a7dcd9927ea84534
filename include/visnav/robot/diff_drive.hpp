#pragma once
// Differential-drive (unicycle) kinematics: wheel angular speeds <-> body twist, and the wheel
// limits a real drive imposes (speed saturation, acceleration).
#include "visnav/geometry/pose2.hpp"

namespace visnav::robot {

/// Defaults: the X80SV of "Set-Point Control of a Mobile Robot with Real-Time Visual Servoing"
/// (18 cm wheels, so r = 0.09 m; 26 cm between the wheels).
struct DiffDriveParams {
  double wheel_radius = 0.09;     ///< m
  double axle_length = 0.26;      ///< m, distance between the wheel contact points
  double max_wheel_speed = 10.0;  ///< rad/s
  double max_wheel_accel = 20.0;  ///< rad/s^2
  /// Throws visnav::Error unless every value is finite and positive.
  void validate() const;
};

/// Wheel angular speeds (rad/s), positive driving the robot forward.
struct WheelSpeeds {
  double left = 0.0;
  double right = 0.0;
};

/// Inverse of to_twist(): wR = (v + omega l / 2) / r, wL = (v - omega l / 2) / r.
WheelSpeeds to_wheel_speeds(const geometry::Twist2& twist, const DiffDriveParams& params);

/// "Set-Point Control of a Mobile Robot with Real-Time Visual Servoing", eq. (2.13):
///   v = r (wR + wL) / 2,  omega = r (wR - wL) / l.
/// The paper writes D/2 and D/l and calls D the wheel "diameter"; the kinematics are only right
/// with D the wheel *radius* (a wheel turning at w rad/s rolls at r w m/s), so we use the radius.
geometry::Twist2 to_twist(const WheelSpeeds& wheels, const DiffDriveParams& params);

/// Scales both wheels by the same factor so that neither exceeds `max_speed` (the ratio
/// wR / wL, hence the curvature omega / v, is kept). Non-finite speeds give zero (stop).
WheelSpeeds saturate_wheels(WheelSpeeds wheels, double max_speed);

/// Moves from `previous` towards `target` by at most max_accel * dt per wheel. Both wheels'
/// changes are scaled by the same factor, so the wheel speeds move on the straight line from
/// previous to target (the wheel that has further to go sets the pace). A non-finite target
/// means zero; dt <= 0 or non-finite keeps `previous`.
WheelSpeeds limit_wheel_accel(WheelSpeeds target, WheelSpeeds previous, double max_accel,
                              double dt);

}  // namespace visnav::robot
