#pragma once
// EKF localisation of "Unicycle-like Robots with Eye-In-Hand Monocular Cameras: from PBVS
// Towards IBVS" (section 1.3.1) in our frames (docs/pbvs-fov.md). State
// S = [x, y, theta, X_1, Y_1, ..., X_n, Y_n]: the robot pose and the features' ground positions,
// all in the goal frame (the robot's frame at the goal image; REP-103). The paper keeps the
// features in the camera frame; we keep them in the goal frame because they are static there:
// the prediction then moves only the pose block, process noise enters only the pose, and the
// feature estimates can only improve. The features' heights are known (as in (1.5)) and not
// estimated. Prediction: the unicycle driven by the wheel arcs of the odometry, with the same
// noise on both wheels, P- = A P A^T + sigma_gamma^2 B B^T + Q. Update: each feature's pixel
// (u, v); a feature whose innovation fails the Mahalanobis gate is left out (a wrong match).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "visnav/camera/pinhole.hpp"
#include "visnav/geometry/pose2.hpp"

namespace visnav::estimation {

struct FeatureEkfOptions {
  camera::PinholeCamera camera;
  Eigen::Isometry3d robot_T_camera = Eigen::Isometry3d::Identity();
  double axle_length_m = 0.3;  ///< wheel separation (B's angular row)
  /// P0 of the paper: half a metre in x and y, one radian in theta, about 20 cm per feature.
  double sigma_xy0_m = 0.5;
  double sigma_theta0_rad = 1.0;
  double sigma_feature0_m = 0.2;
  /// sigma_gamma of each wheel's arc in one prediction: this fraction of the larger wheel arc
  /// (the odometry's robot::OdometryNoise::wheel_speed_sigma), plus a floor.
  double wheel_sigma_fraction = 0.02;
  double wheel_sigma_floor_m = 1e-4;
  /// Q (pose block, per prediction): what the wheel model leaves out (midpoint integration,
  /// unmodelled slip). Not the paper's Q = P0, which would forget the pose at every step.
  double q_xy_m = 0.002;
  double q_theta_rad = 0.002;
  double pixel_sigma = 1.0;  ///< measurement noise of a feature's (u, v), px
  /// Prior sigma of the common vertical image offset (the calibration's cy, the mount's pitch).
  double sigma_v_offset0_px = 2.0;
  /// Mahalanobis gate on a feature's 2-dof innovation (13.82: chi-square 99.9 %).
  double gate_chi2 = 13.82;
  /// Gauss-Newton iterations of the update (1: the plain EKF; more: the iterated EKF).
  int update_iterations = 4;
  /// Throws visnav::Error naming a bad field.
  void validate() const;
};

/// One feature: its ground position in the goal frame and its known height (m).
struct GroundFeature {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double height_m = 0.0;
};

struct EkfUpdate {
  int used = 0;                      ///< features that entered the update
  int gated = 0;                     ///< features rejected by the Mahalanobis gate
  std::vector<double> mahalanobis2;  ///< per feature (NaN when not measured or not predicted)
  std::vector<bool> accepted;
};

/// The unicycle prediction x' = x + ds cos(theta + dth/2), y' likewise, theta' = theta + dth
/// with ds = (right + left)/2, dth = (right - left)/axle from the wheel arcs (m). A = d/d pose,
/// B = d/d (right, left).
geometry::Pose2 unicycle_motion(const geometry::Pose2& pose, double right_m, double left_m,
                                double axle_m, Eigen::Matrix3d* A = nullptr,
                                Eigen::Matrix<double, 3, 2>* B = nullptr);

/// The wheel arcs (right, left) of the motion from odometry pose `from` to `to` (an arc).
Eigen::Vector2d wheel_arcs(const geometry::Pose2& from, const geometry::Pose2& to, double axle_m);

/// Pixel of a feature seen from `goal_T_robot`, with the Jacobians d pixel / d (x, y, theta) and
/// d pixel / d (X, Y). std::nullopt when it is behind the camera.
std::optional<Eigen::Vector2d> feature_pixel(const camera::PinholeCamera& camera,
                                             const Eigen::Isometry3d& robot_T_camera,
                                             const geometry::Pose2& goal_T_robot,
                                             const GroundFeature& feature,
                                             Eigen::Matrix<double, 2, 3>* J_pose = nullptr,
                                             Eigen::Matrix2d* J_feature = nullptr);

class FeatureEkf {
 public:
  /// Starts at `pose` (the least-squares localisation) with the features' initial estimates
  /// (from the goal image) and the covariance P0 of the options.
  FeatureEkf(const FeatureEkfOptions& options, const geometry::Pose2& pose,
             std::vector<GroundFeature> features);

  /// The goal image as a measurement of the features from the goal pose (the goal frame's
  /// origin, exactly): it fixes the frame the pose is estimated in. Without it the features'
  /// 20 cm prior leaves the frame free to turn, and the EKF's linearisations then invent
  /// information along that direction (the EKF-SLAM inconsistency): NEES grows without bound.
  EkfUpdate update_from_goal(const std::vector<std::optional<Eigen::Vector2d>>& goal_pixels);
  /// Sets the pose estimate (the least-squares localisation once the features are refined by
  /// the goal image), keeping its covariance P0 and no correlation with the features.
  void reset_pose(const geometry::Pose2& pose);
  /// Prediction from the wheel arcs travelled since the last call.
  void predict(double right_m, double left_m);
  /// Update from the pixels seen (one per feature, std::nullopt when not seen).
  EkfUpdate update(const std::vector<std::optional<Eigen::Vector2d>>& pixels);

  geometry::Pose2 pose() const { return {x_[0], x_[1], x_[2]}; }
  Eigen::Matrix3d pose_covariance() const { return P_.topLeftCorner<3, 3>(); }
  GroundFeature feature(std::size_t i) const;
  std::size_t feature_count() const { return heights_.size(); }
  const Eigen::VectorXd& state() const { return x_; }
  const Eigen::MatrixXd& covariance() const { return P_; }
  const FeatureEkfOptions& options() const { return options_; }

 private:
  /// Jacobian (2 x state) and innovation of feature i's pixel at state x; false when the
  /// feature is behind the camera there.
  bool linearise(const Eigen::VectorXd& x, std::size_t i, const Eigen::Vector2d& pixel,
                 Eigen::MatrixXd& H, Eigen::Vector2d& innovation) const;
  EkfUpdate update_impl(const std::vector<std::optional<Eigen::Vector2d>>& pixels, bool at_goal);

  bool at_goal_ = false;  // linearise at the goal pose with no pose columns (update_from_goal)

  FeatureEkfOptions options_;
  std::vector<double> heights_;
  Eigen::VectorXd x_;
  Eigen::MatrixXd P_;
};

/// Normalised estimation error squared of a pose estimate: e^T P^-1 e with e the error
/// (x, y, wrapped theta) of `estimate` against `truth`.
double pose_nees(const geometry::Pose2& estimate, const Eigen::Matrix3d& covariance,
                 const geometry::Pose2& truth);

}  // namespace visnav::estimation
