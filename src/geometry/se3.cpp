#include "visnav/geometry/se3.hpp"

#include <cmath>

namespace visnav::geometry {

Eigen::Matrix3d rot_x(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix(); }
Eigen::Matrix3d rot_y(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).matrix(); }
Eigen::Matrix3d rot_z(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }

Eigen::Isometry3d to_isometry(const Pose2& p) {
  return make_isometry(rot_z(p.theta), {p.x, p.y, 0.0});
}

Eigen::Isometry3d make_isometry(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

Eigen::Isometry3d isometry_from_vector(const Vector6d& x) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w = x.tail<3>();
  const double th = w.norm();
  if (th > 1e-12) T.linear() = Eigen::AngleAxisd(th, w / th).toRotationMatrix();
  T.translation() = x.head<3>();
  return T;
}

Eigen::Matrix3d body_R_optical() {
  // Columns: the optical x, y, z axes expressed in the body frame.
  Eigen::Matrix3d R;
  R << 0, 0, 1,  //
      -1, 0, 0,  //
      0, -1, 0;
  return R;
}

}  // namespace visnav::geometry
