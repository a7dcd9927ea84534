#include "visnav/control/backstepping.hpp"

#include <cmath>

#include "visnav/core/error.hpp"

namespace visnav::control {

namespace {

double gain_a(double v_r, double w_r, const BacksteppingGains& g) {
  const double v = std::max(std::abs(v_r), g.min_reference_speed);
  return std::sqrt(w_r * w_r + g.g * v * v);
}

}  // namespace

void BacksteppingGains::validate() const {
  require(std::isfinite(zeta) && zeta > 0.0, "backstepping: zeta must be > 0, got {}", zeta);
  require(std::isfinite(g) && g > 0.0, "backstepping: g must be > 0, got {}", g);
  require(std::isfinite(min_reference_speed) && min_reference_speed >= 0.0,
          "backstepping: min reference speed must be >= 0");
}

Eigen::Vector3d tracking_error(const geometry::Pose2& robot, const geometry::Pose2& reference) {
  const double c = std::cos(robot.theta), s = std::sin(robot.theta);
  const double dx = reference.x - robot.x, dy = reference.y - robot.y;
  return {c * dx + s * dy, -s * dx + c * dy, geometry::wrap_angle(reference.theta - robot.theta)};
}

BacksteppingCommand backstepping_command(const geometry::Pose2& robot,
                                         const planning::ReferenceState& reference,
                                         const BacksteppingGains& gains) {
  BacksteppingCommand out;
  out.error = tracking_error(robot, reference.pose);
  const double ex = out.error.x(), ey = out.error.y(), et = out.error.z();
  const double k = 2.0 * gains.zeta * gain_a(reference.v, reference.omega, gains);
  // sin(e)/e -> 1 as e -> 0 (the term is then k2 v_r e_y).
  const double sinc = std::abs(et) < 1e-6 ? 1.0 - et * et / 6.0 : std::sin(et) / et;
  out.twist.v = reference.v * std::cos(et) + k * ex;
  out.twist.omega = reference.omega + gains.g * reference.v * ey * sinc + k * et;
  return out;
}

Eigen::Matrix3d linearised_tracking_dynamics(double v_r, double w_r,
                                             const BacksteppingGains& gains) {
  const double k = 2.0 * gains.zeta * gain_a(v_r, w_r, gains);
  Eigen::Matrix3d a;
  a << -k, w_r, 0.0,  //
      -w_r, 0.0, v_r,  //
      0.0, -gains.g * v_r, -k;
  return a;
}

}  // namespace visnav::control
