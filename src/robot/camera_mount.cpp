#include "visnav/robot/camera_mount.hpp"

#include "visnav/geometry/se3.hpp"

namespace visnav::robot {

Eigen::Isometry3d CameraMount::robot_T_camera() const {
  // Ry(+pitch) turns the base x axis towards -z (down): positive pitch looks at the floor.
  const Eigen::Matrix3d R =
      geometry::rot_z(yaw) * geometry::rot_y(pitch) * geometry::body_R_optical();
  return geometry::make_isometry(R, position);
}

}  // namespace visnav::robot
