#pragma once
// Trifocal tensors and the iterated sigma-point Kalman filter of the paper's visual odometry
// ("Stereo-Based Visual Navigation of Mobile Robots in Unknown Environments", section 3.2,
// eqs. 2-3, after Kitt, Geiger and Lategahn, "Visual odometry based on stereo image sequences
// with RANSAC-based outlier rejection scheme", IEEE IV 2010).
//
// Two tensors relate the previous stereo pair to the current left image (T_L) and to the current
// right image (T_R). A previous match x_L <-> x_R is transferred into the current images by each
// tensor, and the motion is the one whose transfers best explain the current matches: the
// measurement model of an ISPKF whose state is the motion, with RANSAC on minimal samples of three
// features. Used by StereoVisualOdometry with `estimator = MotionEstimator::kTrifocalIspkf`.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <opencv2/core/types.hpp>
#include <vector>

#include "visnav/vision/stereo.hpp"

namespace visnav::vision {

using CameraMatrix = Eigen::Matrix<double, 3, 4>;
/// T[i](j, k) = T_i^{jk} (Hartley and Zisserman's notation, indices from 0).
using TrifocalTensor = std::array<Eigen::Matrix3d, 3>;

/// The tensor of three views from their camera matrices (any P1, not only [I | 0]):
/// T_i^{qr} = (-1)^(i+1) det [~a^i; b^q; c^r], H&Z 2nd ed. eq. (17.12), with ~a^i the rows of P1
/// without row i, b^q row q of P2 and c^r row r of P3. For P1 = [I | 0] it reduces to the
/// canonical T_i = a_i b_4^T - a_4 b_i^T (eq. 15.1).
TrifocalTensor trifocal_tensor(const CameraMatrix& P1, const CameraMatrix& P2,
                               const CameraMatrix& P3);

/// F21 (x2^T F21 x1 = 0) from the tensor: the epipoles e' and e'' as the common perpendiculars of
/// the left and right null vectors of the T_i, then F21 = [e']x [T1, T2, T3] e''
/// (H&Z 2nd ed. algorithm 15.1, steps (a)-(c)). Defined up to scale.
Eigen::Matrix3d fundamental_from_trifocal(const TrifocalTensor& T);

struct PointTransfer {
  Eigen::Vector2d x3 = Eigen::Vector2d::Zero();  ///< the transferred pixel in view 3
  /// d x3 / d (x1, x2): the transfer's sensitivity to the two input pixels.
  Eigen::Matrix<double, 2, 4> jacobian = Eigen::Matrix<double, 2, 4>::Zero();
};

/// Point transfer by the tensor, H&Z 2nd ed. algorithm 16.1 / section 15.3 (algorithm 15.1 in the
/// first edition): x3^k = x1^i l'_j T_i^{jk} with l' the line through x2 perpendicular to the
/// epipolar line F21 x1. x1 <-> x2 should satisfy the epipolar constraint (the algorithm's first
/// step corrects them; for a rectified pair that is a common row). Throws visnav::Error when the
/// point transfers to infinity or x2 sits on the epipole (l' undefined).
PointTransfer transfer_point(const TrifocalTensor& T, const Eigen::Matrix3d& F21,
                             const Eigen::Vector2d& x1, const Eigen::Vector2d& x2);
/// The same, with F21 from the tensor (a per-call SVD; pass F21 when transferring many points).
Eigen::Vector2d transfer_point(const TrifocalTensor& T, const Eigen::Vector2d& x1,
                               const Eigen::Vector2d& x2);

/// The two tensors of a rectified rig moved by prev_T_curr (previous left optical frame to the
/// current one): T_L of (previous left, previous right, current left) and T_R of (previous
/// left, previous right, current right), eqs. (2)-(3) with K_L = K_R = K and the rig's baseline.
struct StereoTensors {
  TrifocalTensor left, right;
};
StereoTensors stereo_trifocal_tensors(const StereoGeometry& g,
                                      const Eigen::Isometry3d& prev_T_curr);
/// F21 of the rig's two views (left = view 1, right = view 2), F = K^-T [t]x K^-1 with
/// t = (-b, 0, 0) (H&Z 2nd ed. section 9.6, F = K'^-T [t]x R K^-1), unit norm: the same for
/// every motion, and defined when the tensors are not (no motion: view 3 = view 1).
Eigen::Matrix3d stereo_fundamental(const StereoGeometry& g);

/// A feature seen in both pairs: previous left and right pixels, current left and right pixels.
struct StereoTracks {
  std::vector<cv::Point2f> prev_left, prev_right, curr_left, curr_right;
  std::size_t size() const { return prev_left.size(); }
  void validate() const;
};

struct TrifocalIspkfOptions {
  StereoGeometry geometry;
  /// Noise of every pixel, previous and current; the previous pixels' noise is carried into the
  /// measurement covariance through the transfer's Jacobian.
  double pixel_sigma_px = 0.75;
  /// Prior: the constant-velocity prediction with this standard deviation per axis of
  /// translation (m) and of the rotation vector (rad). Wide against one step's measurement
  /// information (a few mm), narrow enough to keep the sigma points in front of the cameras.
  double prior_sigma_m = 0.1;
  double prior_sigma_rad = 0.05;
  int iterations = 8;                ///< ISPKF re-linearisations (stops early on convergence)
  int ransac_iterations = 150;       ///< minimal samples of three features (Kitt 2010)
  double ransac_threshold_px = 2.0;  ///< inlier: left and right transfer errors within this
  int min_inliers = 12;
  std::uint64_t seed = 0;  ///< of RANSAC's samples
  void validate() const;
};

struct TrifocalIspkfResult {
  bool ok = false;  ///< enough inliers and a finite update
  /// The motion: the current left optical frame in the previous one.
  Eigen::Isometry3d prev_T_curr = Eigen::Isometry3d::Identity();
  /// Posterior covariance as a (translation, rotation) perturbation on the right of
  /// prev_T_curr (VisualOdometryStep::covariance's convention).
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
  /// The measurements' information H^T R^-1 H in the same convention (no prior).
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
  std::vector<int> inliers;  ///< indices into the tracks used by the final update
  double chi2 = 0.0;         ///< whitened squared transfer residuals of the inliers
  double rms_px = 0.0;       ///< RMS transfer residual of the inliers (over 4 per feature)
  int iterations = 0;        ///< ISPKF iterations of the final update
};

/// One ISPKF update on the tracks `use` (all when empty) from the prior prev_T_curr. State: the
/// motion as (t, r), prev_T_curr = [exp(r) | t]; measurement: the current left and right pixels
/// (4 per feature) predicted by transferring the previous pair through T_L and T_R. Each
/// iteration draws 2 x 6 sigma points (the unscented transform) around the current estimate,
/// takes the statistically linearised measurement model from them and re-solves the Gauss-Newton
/// form of the update against the prior (Sibley et al., RSS 2006, the ISPKF as used by Kitt 2010);
/// after the first iteration the sigma points spread by the current posterior, not the prior.
TrifocalIspkfResult ispkf_motion(const StereoTracks& tracks, const Eigen::Isometry3d& prior,
                                 const TrifocalIspkfOptions& options,
                                 const std::vector<int>& use = {});

/// Kitt 2010's scheme: ISPKF updates on random samples of three features, inliers by the transfer
/// error of each hypothesis, the final ISPKF update on the largest inlier set (re-selected once
/// at the refined motion). ok is false with fewer than min_inliers inliers.
TrifocalIspkfResult ransac_ispkf_motion(const StereoTracks& tracks, const Eigen::Isometry3d& prior,
                                        const TrifocalIspkfOptions& options);

/// Transfer residuals (current left u, v, current right u, v minus their transfers) of track i at
/// prev_T_curr: exposed for tests and the inlier test.
Eigen::Vector4d transfer_residual(const StereoTracks& tracks, std::size_t i,
                                  const StereoTensors& tensors, const Eigen::Matrix3d& F21);

}  // namespace visnav::vision
