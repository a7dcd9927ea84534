#pragma once
// Training data for the learned visual servo (KSU-IMR paper, section V-A): postures drawn around
// the goal, the 8 target points projected through the camera that takes the images, the 24-value
// input and the 3-value label. Choices and their reasons: docs/learned-servoing.md.
// - Input, per point: pixel (u, v) and the apparent length (px) of the square's vertical edge
//   through that point, f * side / Z: an image measurement of inverse depth, the quantity the
//   point's interaction matrix is linear in, measurable without calibration (so a network trained
//   on a camera's own images keeps that camera's errors out of the loop).
// - Label: the true pose difference, the goal in the robot frame (dx, dy, dtheta). The analytic
//   IBVS law would label the data with its own calibration errors and its Brockett limit; the
//   true difference is what the simulator knows exactly, and a posture law turns it into wheels.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "visnav/camera/pinhole.hpp"
#include "visnav/geometry/pose2.hpp"

namespace visnav::learning {

inline constexpr int kServoPoints = 8;   ///< two squares, 4 corners each (TL, TR, BR, BL)
inline constexpr int kServoInputs = 24;  ///< 8 x (u, v, apparent edge length)
inline constexpr int kServoOutputs = 3;  ///< goal in the robot frame: dx, dy, dtheta

/// The 24-value input from the 8 image points (square A TL, TR, BR, BL, then square B): u, v and
/// the length of the vertical edge through the point (TL-BL for left corners, TR-BR for right
/// ones). Throws visnav::Error unless there are 8 finite points.
Eigen::VectorXd servo_features(std::span<const Eigen::Vector2d> pixels);

/// The label: the goal pose expressed in the robot frame at `pose`, (dx, dy, dtheta).
Eigen::Vector3d servo_label(const geometry::Pose2& pose, const geometry::Pose2& goal);

/// What the images see: the camera that renders them (true intrinsics), its mount, the goal and
/// the 8 world points.
struct ServoGeometry {
  camera::PinholeCamera camera;
  Eigen::Isometry3d robot_T_camera = Eigen::Isometry3d::Identity();
  geometry::Pose2 goal;
  std::vector<Eigen::Vector3d> points;  ///< kServoPoints world points, order as servo_features
};

/// The 8 points seen from robot pose `pose`, or nullopt when one is behind the camera or closer
/// than margin_px to the image border (perception would lose the target there too).
std::optional<std::vector<Eigen::Vector2d>> project_servo_points(const ServoGeometry& g,
                                                                 const geometry::Pose2& pose,
                                                                 double margin_px);

struct ServoDataOptions {
  /// Posture ranges, in the goal frame: distance behind the goal (along its heading; negative:
  /// ahead of it), lateral offset (+-) and heading offset (+-).
  double behind_min_m = -0.15;
  double behind_max_m = 1.3;
  double lateral_m = 0.4;
  double heading_deg = 30.0;
  double pixel_noise = 0.3;  ///< Gaussian noise on the projected points (detection noise)
  double margin_px = 3.0;
  int samples = 6000;
  std::uint64_t seed = 1;

  /// Throws visnav::Error naming the bad field.
  void validate() const;
};

struct ServoData {
  Eigen::MatrixXd X;  ///< samples x kServoInputs
  Eigen::MatrixXd Y;  ///< samples x kServoOutputs
  std::vector<geometry::Pose2> poses;
  int rejected = 0;  ///< drawn postures with a point out of view
};

/// progress(done, total).
using DataProgress = std::function<void(int, int)>;

/// Draws postures until `samples` see all 8 points; same seed, same data. Throws visnav::Error
/// when the ranges almost never see the target.
ServoData generate_servo_data(const ServoGeometry& geometry, const ServoDataOptions& options,
                              const DataProgress& progress = {});

/// The paper's learning problem (section V-A, on the Jacobian relation (16)-(18)): "changes in
/// features points, and the differential changes in mobile robot body" over "different object
/// posture and a desired location". Each sample is a pair of postures drawn over `options`'
/// ranges, a current one p and a desired one p' (half of them independent draws: varied goals
/// and object postures; half p moved by a small motion in a random direction, up to 0.15 m,
/// 0.05 m aside and 8 deg: the differential motions near the goal). Input: the differential
/// feature change f_d - f_c = servo_features(p') - servo_features(p), both views with pixel
/// noise; label: the differential posture change, p' in the frame of p (dx, dy, dtheta). The
/// goal of `geometry` only places the ranges; the network never sees it.
ServoData generate_feature_change_data(const ServoGeometry& geometry,
                                       const ServoDataOptions& options,
                                       const DataProgress& progress = {});

}  // namespace visnav::learning
