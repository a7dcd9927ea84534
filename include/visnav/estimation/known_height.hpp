#pragma once
// Static localisation of "Unicycle-like Robots with Eye-In-Hand Monocular Cameras: from PBVS
// Towards IBVS" (section 1.3.1, eq. (1.5)) in our frames (REP-103, docs/pbvs-fov.md): features of
// known height seen by one camera give their ground-plane positions in the robot frame; matched
// with their positions in the goal frame (from the goal image), the robot pose in the goal frame
// is the solution b of a linear least-squares problem.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "visnav/camera/pinhole.hpp"
#include "visnav/geometry/pose2.hpp"

namespace visnav::estimation {

/// The point at height `height_m` (robot frame z, m) on the ray through `pixel`, in the robot
/// frame. std::nullopt when the ray does not reach that height in front of the camera (the
/// feature at the camera's height, or above the horizon for a lower one): height is what gives
/// depth, so the ray must cross the plane at more than `min_cos` from grazing it.
std::optional<Eigen::Vector3d> point_at_known_height(const camera::PinholeCamera& camera,
                                                     const Eigen::Isometry3d& robot_T_camera,
                                                     const Eigen::Vector2d& pixel, double height_m,
                                                     double min_cos = 1e-3);

struct LeastSquaresPose {
  geometry::Pose2 pose;   ///< goal_T_robot
  double rms_m = 0.0;     ///< RMS residual of the fitted points
  Eigen::Vector4d b = Eigen::Vector4d::Zero();  ///< the unconstrained solution of (1.5)
};

/// Eq. (1.5) in our frames: with goal-frame ground points q_i = (X_i, Y_i) and the same features
/// in the robot frame r_i, r_i = R(theta)^T (q_i - t) is linear in
/// b = [cos theta, sin theta, -(x cos theta + y sin theta), x sin theta - y cos theta]:
///   [r_ix]   [X_i   Y_i  1  0]
///   [r_iy] = [Y_i  -X_i  0  1] b.
/// Solved in the least-squares sense; (cos, sin) are then normalised and the translation refitted
/// for that rotation, which is exact on noise-free data. Needs n >= 2 distinct points (the paper
/// uses n >= 4); throws visnav::Error otherwise or when the points are degenerate.
LeastSquaresPose localise_least_squares(const std::vector<Eigen::Vector2d>& goal_points,
                                        const std::vector<Eigen::Vector2d>& robot_points);

}  // namespace visnav::estimation
