#include "visnav/control/fov_image_paths.hpp"

#include <cmath>
#include <limits>

#include "visnav/vision/fundamental.hpp"

namespace visnav::control {

// In the robot frame the feature is at (a, b) (forward, left) and w above the camera; normalised
// image coordinates x = -b/a, y = -w/a (optical x right, y down, z forward). Under (v, omega):
// da/dt = -v + omega b, db/dt = -omega a, so dx/dt = (1 + x^2) omega - x y v / w and
// dy/dt = x y omega - y^2 v / w; scale by fx, fy for pixels.
Eigen::Vector2d fov_image_velocity(const Eigen::Vector2d& xy, double v, double omega,
                                   const FovImageModel& m) {
  const double x = xy.x(), y = xy.y(), w = m.feature_height_m;
  return {(x * x + m.fx * m.fx) / m.fx * omega - x * y / (m.fy * w) * v,
          x * y / m.fx * omega - y * y / (m.fy * w) * v};
}

double rotation_image_y(const Eigen::Vector2d& start, double x, const FovImageModel& m) {
  return start.y() * std::cos(std::atan(start.x() / m.fx)) / std::cos(std::atan(x / m.fx));
}

double rotation_angle(double x_start, double x, const FovImageModel& m) {
  return std::atan(x / m.fx) - std::atan(x_start / m.fx);
}

double translation_image_y(const Eigen::Vector2d& start, double x) {
  if (start.x() == 0.0) return std::numeric_limits<double>::quiet_NaN();
  return start.y() / start.x() * x;
}

double spiral_turn_rate(const Eigen::Vector2d& xy, const FovImageModel& m) {
  const double x = xy.x(), y = xy.y();
  return m.fx * x * y / (m.fy * m.feature_height_m * (x * x + m.fx * m.fx));
}

std::optional<double> fov_omega_from_matches(const Eigen::Matrix3d& K,
                                             std::span<const Eigen::Vector2d> x_current,
                                             std::span<const Eigen::Vector2d> x_desired) {
  const auto F = vision::planar_motion_fundamental(K, x_current, x_desired);
  if (!F) return std::nullopt;
  // E = [t]x R_y(theta) maps current-camera coordinates into the desired camera; turning the
  // robot left (about z up = optical -y) rotates coordinates by theta = +Omega about optical y.
  return vision::planar_motion_from_fundamental(K, *F).theta;
}

}  // namespace visnav::control
