#pragma once
// The feature's image paths along the FOV-optimal arcs (the chapter's (1.4), (1.9)-(1.12)),
// derived again in our frames (docs/fov-optimal-paths.md, "In the image"). A camera on the
// robot's rotation axis looks along the heading (zero mount angles); the feature is w metres
// above the optical centre. Pixel offsets from the principal point: X = u - cx (right),
// Y = v - cy (down); fx, fy the focal lengths in pixels.
#include <Eigen/Core>
#include <optional>
#include <span>

namespace visnav::control {

struct FovImageModel {
  double fx = 400.0;
  double fy = 400.0;
  double feature_height_m = 0.5;  ///< w = feature z - camera z (non-zero)
};

/// d(X, Y)/dt for the unicycle input (v, omega): the image Jacobian (1.4) in our frames,
///   dX = (X^2 + fx^2)/fx omega - X Y/(fy w) v,   dY = X Y/fx omega - Y^2/(fy w) v.
/// (The extracted (1.4) has alpha_x in entry (1,1): it is alpha_y, here fy.)
Eigen::Vector2d fov_image_velocity(const Eigen::Vector2d& xy, double v, double omega,
                                   const FovImageModel& model);

/// (1.9), rotation on the spot: Y cos(atan(X/fx)) is constant, so from (Xi, Yi) the feature
/// reaches Y = Yi cos(atan(Xi/fx)) / cos(atan(X/fx)) at X: a branch of the hyperbola
/// (Y/Y0)^2 - (X/fx)^2 = 1 (the conic of the chapter).
double rotation_image_y(const Eigen::Vector2d& start, double x, const FovImageModel& model);

/// (1.10): the heading change of a rotation that moves the feature from Xi to X,
/// theta - theta0 = atan(X/fx) - atan(Xi/fx).
double rotation_angle(double x_start, double x, const FovImageModel& model);

/// (1.11), pure translation: the feature slides on the line through the principal point and its
/// start, Y = Yi / Xi X. When Xi = 0 the line is vertical (X stays 0) and Y is not a function
/// of X: NaN.
double translation_image_y(const Eigen::Vector2d& start, double x);

/// (1.12), logarithmic spiral: X stays constant iff omega / v = fx X Y / (fy w (X^2 + fx^2)).
/// (The extracted (1.12) has the fraction upside down; it contradicts (1.4), which gives this.)
double spiral_turn_rate(const Eigen::Vector2d& xy, const FovImageModel& model);

/// Omega, the heading change (counter-clockwise, radians) from the current view to the desired
/// view, from matched pixels (x_current[i] <-> x_desired[i], at least 3, level camera on the
/// robot): the planar-motion fundamental matrix (vision/fundamental.hpp) and its rotation about
/// the optical y axis. nullopt when F cannot be estimated.
std::optional<double> fov_omega_from_matches(const Eigen::Matrix3d& K,
                                             std::span<const Eigen::Vector2d> x_current,
                                             std::span<const Eigen::Vector2d> x_desired);

}  // namespace visnav::control
