#pragma once
// Two-view geometry basics: correspondences, error measures, epipoles, Torr's GRIC model
// selection, and the whole F/H pipeline used by `visnav epipolar` and the epipolar servo
// ("Nonholonomic epipolar visual servoing", section III).
// Convention: x2^T F x1 = 0 and x2 ~ H x1, pixels, image 1 = current, image 2 = reference.
#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "visnav/vision/robust.hpp"

namespace visnav::vision {

/// Squared Sampson distance of (x1, x2) to F: first-order geometric distance in R^4 (pixels^2).
double sampson_error_sq(const Eigen::Matrix3d& F, const Eigen::Vector2d& x1,
                        const Eigen::Vector2d& x2);
/// Squared symmetric transfer error d(x2, H x1)^2 + d(x1, H^-1 x2)^2 (pixels^2). Pass H^-1 to
/// avoid inverting per point. Returns +inf when a point maps to infinity.
double symmetric_transfer_error_sq(const Eigen::Matrix3d& H, const Eigen::Matrix3d& H_inv,
                                   const Eigen::Vector2d& x1, const Eigen::Vector2d& x2);

/// One epipole: homogeneous null vector of F (unit norm), and pixels unless it is at infinity.
struct Epipole {
  Eigen::Vector3d homogeneous = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector2d> pixel;  ///< nullopt when at infinity
  bool at_infinity = false;
  /// Image direction towards the epipole (unit), defined also at infinity.
  Eigen::Vector2d direction = Eigen::Vector2d::Zero();
};

struct EpipoleOptions {
  /// An epipole farther than this from the image origin (pixels) is treated as at infinity:
  /// its pixel coordinates would be dominated by the noise on the homogeneous scale.
  double max_pixel_norm = 1e6;
  /// Image size, for the conditioning measure (coordinates scaled to [-1, 1]).
  int image_width = 640;
  int image_height = 480;
};

struct Epipoles {
  Epipole image1;  ///< right null vector: F e1 = 0 (projection of camera 2's centre in image 1)
  Epipole image2;  ///< left null vector: F^T e2 = 0
  /// s2 / s1 of F in image-normalised coordinates: near 0 the null space is two-dimensional and the
  /// epipoles are ill-conditioned (rank-1 F, e.g. degenerate or planar data).
  double conditioning = 0.0;
  /// s3 / s2 of F as given: 0 for an exact rank-2 matrix.
  double rank2_residual = 0.0;
};

/// Epipoles as the null vectors of F from its SVD (KSU-IMR paper eq. (9)).
Epipoles compute_epipoles(const Eigen::Matrix3d& F, const EpipoleOptions& options = {});

/// Torr's Geometric Robust Information Criterion for a two-view relation:
/// GRIC = sum_i min(e_i^2 / sigma^2, lambda3 (r - d)) + lambda1 d n + lambda2 k,
/// r = 4 (two image points), lambda1 = log r, lambda2 = log(r n), lambda3 = 2.
/// `sq_errors` are squared geometric distances in R^4 (pixels^2).
/// d = manifold dimension (F: 3, H: 2), k = model parameters (F: 7, H: 8).
double gric(std::span<const double> sq_errors, double sigma, int d, int k, double lambda3 = 2.0);

enum class TwoViewModel { kFundamental, kHomography };

/// How estimate_two_view chooses between F and H.
enum class ModelSelection {
  /// GRIC over the points that are inliers of F or H (mismatches left out).
  kGricInliers,
  /// Torr's GRIC over all correspondences: every mismatch favours F by about 0.6, every point on
  /// a dominant plane favours H by about 0.4, so both errors happen (docs/two-view.md).
  kGricAll,
  /// Parallax count: F when enough F inliers are off H (squared H residual above the chi2(2)
  /// 99 % band, 9.21 sigma^2): at least `min_parallax_points`, and at least
  /// `min_parallax_fraction` of all the points H rejects, i.e. F explains most of what H does
  /// not (an F fitted to a plane or a rotation is not determined and picks up a few
  /// mismatches, ~10 % of them; real parallax is most of H's outliers). Asks whether the data
  /// determine F rather than which model is more economical: a few planes or a far scene with
  /// a turn are F, one plane or a rotation is H.
  kParallax,
  /// GRIC on balanced inlier sets (issue 26): both models scored on the union of their inliers
  /// with one shared sigma, H's (robust median of its inliers' residuals, chi2(2), at least
  /// 0.1 px), so that an F which absorbs one direction of an anisotropic noise is not credited
  /// with a smaller sigma.
  kGricSharedSigma,
  /// A second plane among the parallax points (issue 26; plane and parallax): kParallax's
  /// parallax points are fitted by a second robust homography H2; F when H2 explains at least
  /// `min_parallax_points` of them and the median H residual of those points is at least
  /// `second_plane_gain` times their median H2 residual (distances), i.e. they lie on another
  /// surface rather than in the noise around H (foreshortened SIFT error is not a plane).
  kSecondPlane,
};

struct TwoViewOptions {
  RobustOptions fundamental;  ///< robust F estimation
  RobustOptions homography;   ///< robust H estimation (for GRIC and the final rotation)
  /// Noise sigma for GRIC (pixels); <= 0 estimates it from the F inliers (robust median).
  double gric_sigma_px = 0.0;
  /// The default since 2026-12-24 (was kGricInliers): on issue 26's model-selection suite it
  /// is right on every pair GRIC on the inliers gets right, and on two more (docs/two-view.md).
  ModelSelection selection = ModelSelection::kGricSharedSigma;
  int min_parallax_points = 10;
  double min_parallax_fraction = 0.5;
  double second_plane_gain = 3.0;         ///< kSecondPlane's residual ratio (see there)
  EpipoleOptions epipoles;
};

struct TwoViewResult {
  bool ok = false;
  /// "ok", "too few matches", "invalid input: non-finite coordinates",
  /// "degenerate: collinear points", ...
  std::string status;
  RobustResult fundamental;
  RobustResult homography;
  Epipoles epipoles;  ///< from fundamental.model (valid when fundamental.ok)
  double gric_f = 0.0;
  double gric_h = 0.0;
  double gric_sigma_px = 0.0;  ///< the sigma used
  double gric_f_all = 0.0;     ///< GRIC over all correspondences (Torr)
  double gric_h_all = 0.0;
  int parallax_points = 0;  ///< F inliers off H (see ModelSelection::kParallax)
  double gric_f_shared = 0.0;  ///< GRIC on the union of inliers with H's sigma
  double gric_h_shared = 0.0;
  double h_sigma_px = 0.0;             ///< robust sigma of H's inliers (chi2(2))
  int second_plane_points = 0;         ///< parallax points on H2 (kSecondPlane)
  double second_plane_gain = 0.0;      ///< their median H residual / median H2 residual
  /// GRIC's choice: kHomography means planar scene, pure rotation or too short a baseline,
  /// so F (and its epipoles) are not determined by the data.
  TwoViewModel model = TwoViewModel::kFundamental;
};

/// Robust F and H, GRIC model selection and epipoles. `scores` (optional, lower = better, e.g.
/// descriptor distance) orders samples when options request PROSAC-like sampling.
TwoViewResult estimate_two_view(std::span<const Eigen::Vector2d> x1,
                                std::span<const Eigen::Vector2d> x2,
                                const TwoViewOptions& options = {},
                                std::span<const float> scores = {});

/// Status for inputs no estimator can use: non-finite coordinates, size mismatch, fewer than
/// `min_points`, or all points of one image collinear. Empty string when the input is usable.
std::string check_correspondences(std::span<const Eigen::Vector2d> x1,
                                  std::span<const Eigen::Vector2d> x2, int min_points);

}  // namespace visnav::vision
