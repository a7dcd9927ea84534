#pragma once
// SE(3) helpers on Eigen::Isometry3d and twist (velocity screw) transforms.
// A twist is ordered (v, w): linear velocity first, then angular, both 3-vectors.
#include <Eigen/Geometry>

#include "visnav/geometry/pose2.hpp"

namespace visnav::geometry {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// [v]x such that skew(a) * b = a x b.
inline Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d m;
  m << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return m;
}

/// Adjoint of a_T_b: maps a twist expressed in frame b (at b's origin) to the same rigid motion
/// expressed in frame a (at a's origin):  xi_a = adjoint(a_T_b) * xi_b.
inline Matrix6d adjoint(const Eigen::Isometry3d& a_T_b) {
  const Eigen::Matrix3d R = a_T_b.rotation();
  const Eigen::Vector3d t = a_T_b.translation();
  Matrix6d m = Matrix6d::Zero();
  m.topLeftCorner<3, 3>() = R;
  m.topRightCorner<3, 3>() = skew(t) * R;
  m.bottomRightCorner<3, 3>() = R;
  return m;
}

/// Rotation about x, y, z by an angle (radians).
Eigen::Matrix3d rot_x(double a);
Eigen::Matrix3d rot_y(double a);
Eigen::Matrix3d rot_z(double a);

/// Lifts a planar pose to SE(3) (z = 0, rotation about z).
Eigen::Isometry3d to_isometry(const Pose2& p);
/// Builds an isometry from rotation and translation.
Eigen::Isometry3d make_isometry(const Eigen::Matrix3d& R, const Eigen::Vector3d& t);
/// [exp(x.tail) | x.head]: the translation as given, the rotation vector by Rodrigues. A
/// retraction on SE(3) (first-order exact), the parameterisation of the odometry's estimators.
Eigen::Isometry3d isometry_from_vector(const Vector6d& x);

/// Rotation from the REP-103 body frame (x forward, y left, z up) to the optical frame
/// (z forward, x right, y down): body_R_optical.
Eigen::Matrix3d body_R_optical();

}  // namespace visnav::geometry
