#pragma once
// Trajectory tracking by backstepping, "Stereo-Based Visual Navigation of Mobile Robots in Unknown
// Environments", section 4.2, eq. (6)-(8) (after Kanayama et al. 1990 and Klancar & Matko):
//
//   error posture (6):  [e_x e_y]^T = R(theta)^T [x_r - x, y_r - y]^T,  e_theta = theta_r - theta
//   its dynamics  (7):  e_x' = e_y w - v + v_r cos e_theta,  e_y' = -e_x w + v_r sin e_theta,
//                       e_theta' = w_r - w
//   the law       (8):  v = v_r cos e_theta + k1 e_x,
//                       w = w_r + k2 v_r e_y sin(e_theta) / e_theta + k3 e_theta,
//                       k1 = k3 = 2 zeta a,  k2 = g,  a = sqrt(w_r^2 + g v_r^2).
// (The extracted (8) writes the gain as 2 xi sqrt(w_d^2 + w_n v_d^2) and k2 = w_n: the same law
// with g = w_n.) Linearised about e = 0 the closed loop has the characteristic polynomial
// (s + 2 zeta a)(s^2 + 2 zeta a s + a^2) (derived in docs/stereo-navigation.md, tested).
// Eq. (9), the wheel speeds, is robot::to_wheel_speeds.
#include <Eigen/Core>

#include "visnav/geometry/pose2.hpp"
#include "visnav/planning/path_smoothing.hpp"

namespace visnav::control {

struct BacksteppingGains {
  double zeta = 0.7;  ///< damping
  double g = 20.0;    ///< 1/m^2: weight of the lateral error
  /// Below this reference speed the gain a would vanish with v_r, w_r (a stopped reference): the
  /// position error is still corrected as if the reference moved this fast.
  double min_reference_speed = 0.05;
  void validate() const;
};

/// (e_x, e_y, e_theta) of eq. (6), e_theta wrapped to (-pi, pi].
Eigen::Vector3d tracking_error(const geometry::Pose2& robot, const geometry::Pose2& reference);

struct BacksteppingCommand {
  geometry::Twist2 twist;
  Eigen::Vector3d error = Eigen::Vector3d::Zero();
};

/// Eq. (8) for the reference state (pose, v_r, w_r).
BacksteppingCommand backstepping_command(const geometry::Pose2& robot,
                                         const planning::ReferenceState& reference,
                                         const BacksteppingGains& gains = {});

/// The error dynamics (7) under (8), linearised about e = 0 for constant (v_r, w_r):
/// e' = A e. Its eigenvalues are the closed loop's poles.
Eigen::Matrix3d linearised_tracking_dynamics(double v_r, double w_r,
                                             const BacksteppingGains& gains = {});

}  // namespace visnav::control
