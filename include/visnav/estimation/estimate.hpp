#pragma once
// The state estimate handed to controllers (odometry, least squares or EKF localisation).
#include <Eigen/Core>
#include <vector>

#include "visnav/geometry/pose2.hpp"

namespace visnav::estimation {

struct Estimate {
  geometry::Pose2 pose;      ///< world_T_robot estimate
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  bool valid = false;
  /// Ground-plane positions (world frame) of the features a localising filter tracks (the PBVS
  /// EKF); empty for odometry. A controller with a field-of-view limit reads its bearings here.
  std::vector<Eigen::Vector2d> landmarks = {};
};

}  // namespace visnav::estimation
