#pragma once
// The state estimate handed to controllers (odometry, least squares or EKF localisation).
#include <Eigen/Core>

#include "visnav/geometry/pose2.hpp"

namespace visnav::estimation {

struct Estimate {
  geometry::Pose2 pose;      ///< world_T_robot estimate
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  bool valid = false;
};

}  // namespace visnav::estimation
