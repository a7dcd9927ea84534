#pragma once
// Fundamental-matrix solvers (Hartley & Zisserman, "Multiple View Geometry", ch. 11):
// normalised 8-point, the 7-point minimal solver ("Nonholonomic epipolar visual servoing" [17]),
// Sampson-distance refinement, and a planar-motion model for ground robots.
// Convention: x2^T F x1 = 0, pixels.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <span>

namespace visnav::vision {

/// Hartley's isotropic normalisation: centroid to the origin, mean distance sqrt(2).
/// Returns T with x_normalised = T * (x, 1). Identity scale when all points coincide.
Eigen::Matrix3d normalising_transform(std::span<const Eigen::Vector2d> points);

/// Closest rank-2 matrix in Frobenius norm (smallest singular value zeroed).
Eigen::Matrix3d enforce_rank2(const Eigen::Matrix3d& F);

/// Normalised 8-point algorithm (least squares for >= 8 points, optional per-point weights),
/// rank 2 enforced, unit Frobenius norm. nullopt for < 8 points or a rank-deficient system.
std::optional<Eigen::Matrix3d> eight_point(std::span<const Eigen::Vector2d> x1,
                                           std::span<const Eigen::Vector2d> x2,
                                           std::span<const double> weights = {});

/// 7-point minimal solver: the 2-D null space F1, F2 of the 7x9 system and the cubic
/// det(a F1 + (1 - a) F2) = 0. Writes up to 3 real solutions (unit Frobenius norm) and returns
/// their count (0 for a degenerate sample). Points should be normalised for conditioning;
/// seven_point_pixels() does that.
int seven_point(const std::array<Eigen::Vector2d, 7>& x1, const std::array<Eigen::Vector2d, 7>& x2,
                std::array<Eigen::Matrix3d, 3>& solutions);
/// seven_point() in normalised coordinates, solutions returned in pixels.
int seven_point_pixels(const std::array<Eigen::Vector2d, 7>& x1,
                       const std::array<Eigen::Vector2d, 7>& x2,
                       std::array<Eigen::Matrix3d, 3>& solutions);

/// Real roots of a x^3 + b x^2 + c x + d (falls back to the quadratic / linear case when the
/// leading coefficients vanish), Newton-polished. Returns the number of roots written.
int solve_cubic(double a, double b, double c, double d, std::array<double, 3>& roots);

struct SampsonRefineOptions {
  int max_iterations = 15;
  double min_relative_decrease = 1e-8;
  /// > 0: Tukey biweight with this cut-off (pixels) instead of least squares (IRLS), so that
  /// outliers lying near their epipolar lines lose their pull on the epipoles.
  double tukey_c_px = 0.0;
};

/// Levenberg-Marquardt on the Sampson distances of the given correspondences; F stays rank 2
/// through the parametrisation F = U diag(1, s, 0) V^T (7 degrees of freedom). Returns the
/// refined F (unit norm); returns F unchanged if it cannot improve.
Eigen::Matrix3d refine_fundamental_sampson(const Eigen::Matrix3d& F,
                                           std::span<const Eigen::Vector2d> x1,
                                           std::span<const Eigen::Vector2d> x2,
                                           const SampsonRefineOptions& options = {});

/// Planar motion of a calibrated camera at constant height whose y axis is normal to the
/// motion plane (a level camera on a ground robot: rotation about y, translation in x-z).
/// Then E = [t]x R_y(theta) = [[0, a, 0], [b, 0, c], [0, d, 0]]: 4 entries up to scale, linear
/// in 3 correspondences, and exactly 2 DOF after projecting onto a^2 + d^2 = b^2 + c^2.
/// Returns F = K^-T E K^-1 (unit norm) from >= 3 correspondences (least squares), or nullopt.
std::optional<Eigen::Matrix3d> planar_motion_fundamental(const Eigen::Matrix3d& K,
                                                         std::span<const Eigen::Vector2d> x1,
                                                         std::span<const Eigen::Vector2d> x2);

/// Rotation angle about y (radians) and translation direction (tx, tz) of a planar-motion E.
struct PlanarMotion {
  double theta = 0.0;
  Eigen::Vector2d t_xz = Eigen::Vector2d::Zero();
};
/// Decomposes the essential matrix E = K^T F K of a planar-motion F (up to the usual sign of t).
PlanarMotion planar_motion_from_fundamental(const Eigen::Matrix3d& K, const Eigen::Matrix3d& F);

/// Relative pose of a general (6-DOF) F: camera-2 coordinates X2 = R X1 + t, |t| = 1 (the
/// scale is unknown: a scaled reconstruction).
struct RelativePose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  int in_front = 0;  ///< correspondences triangulated in front of both cameras
};
/// Decomposes E = K^T F K (Hartley & Zisserman, "Multiple View Geometry", 9.6.2): of the four
/// (R, t), the one putting the most correspondences x1 <-> x2 (pixels) in front of both
/// cameras. nullopt when E is degenerate or no correspondence is in front.
std::optional<RelativePose> relative_pose_from_fundamental(const Eigen::Matrix3d& K,
                                                           const Eigen::Matrix3d& F,
                                                           std::span<const Eigen::Vector2d> x1,
                                                           std::span<const Eigen::Vector2d> x2);

}  // namespace visnav::vision
