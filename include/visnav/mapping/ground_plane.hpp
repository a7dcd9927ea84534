#pragma once
// Robust ground plane in a stereo point cloud (RANSAC, then a least-squares refit on the inliers),
// so that the local map of "Stereo-Based Visual Navigation of Mobile Robots in Unknown
// Environments" (section 3.1) can be built on sloped terrain and with a pitching camera: the paper
// projects the cloud onto its XZ plane; we project onto the fitted ground plane instead.
#include <Eigen/Geometry>

#include "visnav/core/rng.hpp"
#include "visnav/vision/point_cloud.hpp"

namespace visnav::mapping {

struct GroundPlaneOptions {
  int iterations = 150;
  double inlier_threshold_m = 0.05;  ///< point-to-plane distance of an inlier
  /// Expected "up" direction in the camera frame (optical: y down, so up is -y) and the largest
  /// angle (rad) between a candidate plane's normal and it.
  Eigen::Vector3d up_hint{0.0, -1.0, 0.0};
  double max_tilt_rad = 0.6;
  /// Only points within this depth are used for fitting (the near ground is the most accurate).
  double max_depth_m = 10.0;
  int max_samples = 4000;     ///< points used for scoring (a deterministic subsample)
  int min_inliers = 100;
  void validate() const;
};

struct GroundPlaneResult {
  bool found = false;
  /// Plane n . p + d = 0 in the camera frame, n unit pointing up (towards the camera's side);
  /// height of a point above the ground = n . p + d.
  Eigen::Vector3d normal = Eigen::Vector3d(0, -1, 0);
  double d = 0.0;
  int inliers = 0;
  double inlier_fraction = 0.0;
  double rms_m = 0.0;  ///< RMS distance of the inliers after the refit
  /// The ground frame G (REP-103 style): origin at the camera's foot on the plane, z = normal,
  /// x = the camera's optical axis projected on the plane (forward), y = z cross x (left).
  /// camera_T_ground maps ground-frame points into the camera frame.
  Eigen::Isometry3d camera_T_ground = Eigen::Isometry3d::Identity();
  double camera_height_m = 0.0;  ///< distance of the camera above the plane
};

GroundPlaneResult fit_ground_plane(const vision::PointCloud& cloud,
                                   const GroundPlaneOptions& options, Rng& rng);

/// The ground frame of a known plane (n . p + d = 0 in the camera frame), as in GroundPlaneResult.
Eigen::Isometry3d ground_frame(const Eigen::Vector3d& normal, double d);

}  // namespace visnav::mapping
