#pragma once
// Where a camera sits on the robot.
#include <Eigen/Geometry>

namespace visnav::robot {

struct CameraMount {
  /// Camera optical centre in the robot base frame (REP-103: x forward, y left, z up), metres.
  /// The camera may sit off the rotation axis (position.x() != 0).
  Eigen::Vector3d position{0.0, 0.0, 0.3};
  double yaw = 0.0;    ///< rad, about the base z axis; positive turns the camera to the left
  double pitch = 0.0;  ///< rad; positive tilts the camera down (towards the floor)

  /// Maps points from the camera optical frame (z forward, x right, y down) into the base frame:
  /// robot_T_camera = Trans(position) * Rz(yaw) * Ry(pitch) * body_R_optical.
  /// With zero angles the optical z axis is the robot's x axis.
  Eigen::Isometry3d robot_T_camera() const;
};

}  // namespace visnav::robot
