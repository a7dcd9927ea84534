#pragma once
// SE(2) poses and unicycle twists on the ground plane (REP-103: x forward, y left, theta about z).
#include <Eigen/Core>
#include <cmath>

namespace visnav::geometry {

/// Wraps an angle to (-pi, pi].
inline double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * M_PI);
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

inline double deg2rad(double d) { return d * M_PI / 180.0; }
inline double rad2deg(double r) { return r * 180.0 / M_PI; }

/// Forward and angular velocity of a unicycle (m/s, rad/s).
struct Twist2 {
  double v = 0.0;
  double omega = 0.0;
};

/// A pose on the ground plane: world_T_robot as (x, y, theta).
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;

  Eigen::Vector2d translation() const { return {x, y}; }
  Eigen::Matrix2d rotation() const {
    const double c = std::cos(theta), s = std::sin(theta);
    return (Eigen::Matrix2d() << c, -s, s, c).finished();
  }
  /// this * other (other expressed in this frame).
  Pose2 operator*(const Pose2& o) const {
    const double c = std::cos(theta), s = std::sin(theta);
    return {x + c * o.x - s * o.y, y + s * o.x + c * o.y, wrap_angle(theta + o.theta)};
  }
  Eigen::Vector2d operator*(const Eigen::Vector2d& p) const {
    return rotation() * p + translation();
  }
  Pose2 inverse() const {
    const double c = std::cos(theta), s = std::sin(theta);
    return {-c * x - s * y, s * x - c * y, wrap_angle(-theta)};
  }
};

/// Exact integration of a constant twist over dt (motion along a circular arc).
Pose2 integrate_arc(const Pose2& start, const Twist2& twist, double dt);

/// Distance between positions and absolute wrapped heading difference.
double position_distance(const Pose2& a, const Pose2& b);
double heading_distance(const Pose2& a, const Pose2& b);

}  // namespace visnav::geometry
