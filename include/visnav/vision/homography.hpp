#pragma once
// Homography estimation by normalised DLT and its decomposition into rotation, translation
// and plane normal (OpenCV's decomposeHomographyMat, Malis & Vargas), as used for the final
// rotation of "Nonholonomic epipolar visual servoing" when the epipoles become ill-defined.
#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace visnav::vision {

/// Normalised DLT for >= 4 correspondences (x2 ~ H x1), optional per-point weights; unit
/// Frobenius norm. nullopt for too few points or a rank-deficient system.
std::optional<Eigen::Matrix3d> homography_dlt(std::span<const Eigen::Vector2d> x1,
                                              std::span<const Eigen::Vector2d> x2,
                                              std::span<const double> weights = {});

/// Geometric refinement: Levenberg-Marquardt on the Sampson error of x2 x (H x1) = 0 (the
/// first-order geometric error of both points; Hartley and Zisserman eq. (4.13)) over the given
/// correspondences (all of them inliers), from H (e.g. the DLT). Returns H (unit Frobenius norm)
/// unchanged when it does not improve. (Was the symmetric transfer error until 2026-12-24: the
/// Sampson error is nearer the truth on the synthetic and the graf pairs, docs/two-view.md.)
Eigen::Matrix3d refine_homography_sampson(const Eigen::Matrix3d& H,
                                          std::span<const Eigen::Vector2d> x1,
                                          std::span<const Eigen::Vector2d> x2,
                                          int max_iterations = 20);

/// The Sampson error (squared, px^2) of one correspondence under H, the cost
/// refine_homography_sampson minimises summed over the points.
double homography_sampson_error_sq(const Eigen::Matrix3d& H, const Eigen::Vector2d& x1,
                                   const Eigen::Vector2d& x2);

struct HomographyDecomposition {
  bool ok = false;
  std::string status;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< R: camera 1 -> camera 2
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();   ///< t / d (plane distance units)
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();        ///< plane normal in camera 1
  int num_solutions = 0;  ///< decompositions consistent with the points (in front of both)
};

/// Decomposes H (pixels) with intrinsics K and keeps the solutions for which the given
/// inlier points lie in front of both cameras (cv::filterHomographyDecompByVisibleRefpoints);
/// among the remaining, the one whose plane normal faces camera 1 most directly.
HomographyDecomposition decompose_homography(const Eigen::Matrix3d& H, const Eigen::Matrix3d& K,
                                             std::span<const Eigen::Vector2d> x1,
                                             std::span<const Eigen::Vector2d> x2);

}  // namespace visnav::vision
