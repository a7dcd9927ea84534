#include "visnav/robot/camera_mount.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "visnav/geometry/se3.hpp"

using visnav::robot::CameraMount;

TEST(CameraMount, ZeroAnglesLookForward) {
  const CameraMount m;
  const Eigen::Isometry3d T = m.robot_T_camera();
  // Optical z -> base x (forward), optical x (right) -> base -y, optical y (down) -> base -z.
  EXPECT_LT((T.linear() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitX()).norm(), 1e-15);
  EXPECT_LT((T.linear() * Eigen::Vector3d::UnitX() + Eigen::Vector3d::UnitY()).norm(), 1e-15);
  EXPECT_LT((T.linear() * Eigen::Vector3d::UnitY() + Eigen::Vector3d::UnitZ()).norm(), 1e-15);
  EXPECT_LT((T.translation() - Eigen::Vector3d(0, 0, 0.3)).norm(), 1e-15);
  EXPECT_NEAR(T.linear().determinant(), 1.0, 1e-12);
}

TEST(CameraMount, OffAxisPositionMapsPoints) {
  CameraMount m;
  m.position = {0.2, -0.05, 0.4};
  const Eigen::Isometry3d T = m.robot_T_camera();
  // A point 2 m straight ahead of the camera is 2.2 m ahead of the base origin, at camera height.
  const Eigen::Vector3d p = T * Eigen::Vector3d(0, 0, 2.0);
  EXPECT_LT((p - Eigen::Vector3d(2.2, -0.05, 0.4)).norm(), 1e-12);
  // A point 1 m right of the optical axis in the image is 1 m towards -y in the base frame.
  const Eigen::Vector3d q = T * Eigen::Vector3d(1.0, 0, 2.0);
  EXPECT_LT((q - Eigen::Vector3d(2.2, -1.05, 0.4)).norm(), 1e-12);
  // The camera origin is the mount position; the inverse maps it back.
  EXPECT_LT((T.inverse() * m.position).norm(), 1e-12);
  // world_T_camera for a robot at (1, 2, 90 deg): the optical axis points along world +y and the
  // camera sits 0.2 m ahead of the robot, i.e. at world (1.05, 2.2).
  const Eigen::Isometry3d W = visnav::geometry::to_isometry({1.0, 2.0, M_PI / 2}) * T;
  EXPECT_LT((W.translation() - Eigen::Vector3d(1.05, 2.2, 0.4)).norm(), 1e-12);
  EXPECT_LT((W.linear() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitY()).norm(), 1e-12);
}

TEST(CameraMount, PitchDownAndYawLeft) {
  CameraMount m;
  m.pitch = 0.3;
  const Eigen::Vector3d axis = m.robot_T_camera().linear() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(axis.x(), std::cos(0.3), 1e-12);
  EXPECT_NEAR(axis.z(), -std::sin(0.3), 1e-12);  // looking down
  EXPECT_NEAR(axis.y(), 0.0, 1e-12);
  // Image x (right) stays horizontal under pitch.
  EXPECT_NEAR((m.robot_T_camera().linear() * Eigen::Vector3d::UnitX()).z(), 0.0, 1e-12);

  CameraMount y;
  y.yaw = 0.4;
  const Eigen::Vector3d a = y.robot_T_camera().linear() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(a.x(), std::cos(0.4), 1e-12);
  EXPECT_NEAR(a.y(), std::sin(0.4), 1e-12);  // looking left
  EXPECT_NEAR(a.z(), 0.0, 1e-12);

  // Yaw then pitch: the pitch is about the camera's own horizontal axis (stays down-tilted).
  CameraMount both;
  both.yaw = 0.4;
  both.pitch = 0.3;
  const Eigen::Vector3d b = both.robot_T_camera().linear() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(b.z(), -std::sin(0.3), 1e-12);
  EXPECT_NEAR(std::atan2(b.y(), b.x()), 0.4, 1e-12);
}
