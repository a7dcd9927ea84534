#include "visnav/robot/diff_drive.hpp"

#include <algorithm>
#include <cmath>

#include "visnav/core/error.hpp"

namespace visnav::robot {

void DiffDriveParams::validate() const {
  auto positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  require(positive(wheel_radius), "robot wheel_radius = {} m must be finite and positive",
          wheel_radius);
  require(positive(axle_length), "robot axle_length = {} m must be finite and positive",
          axle_length);
  require(positive(max_wheel_speed), "robot max_wheel_speed = {} rad/s must be finite and positive",
          max_wheel_speed);
  require(positive(max_wheel_accel),
          "robot max_wheel_accel = {} rad/s^2 must be finite and positive", max_wheel_accel);
}

WheelSpeeds to_wheel_speeds(const geometry::Twist2& t, const DiffDriveParams& p) {
  const double half_turn = 0.5 * t.omega * p.axle_length;
  return {(t.v - half_turn) / p.wheel_radius, (t.v + half_turn) / p.wheel_radius};
}

geometry::Twist2 to_twist(const WheelSpeeds& w, const DiffDriveParams& p) {
  return {p.wheel_radius * (w.right + w.left) / 2.0,
          p.wheel_radius * (w.right - w.left) / p.axle_length};
}

WheelSpeeds saturate_wheels(WheelSpeeds w, double max_speed) {
  if (!std::isfinite(w.left) || !std::isfinite(w.right)) return {};
  const double m = std::max(std::abs(w.left), std::abs(w.right));
  if (m > max_speed) {
    const double s = max_speed / m;
    w.left *= s;
    w.right *= s;
    // Guard against the product rounding one ulp above the limit.
    w.left = std::clamp(w.left, -max_speed, max_speed);
    w.right = std::clamp(w.right, -max_speed, max_speed);
  }
  return w;
}

WheelSpeeds limit_wheel_accel(WheelSpeeds target, WheelSpeeds previous, double max_accel,
                              double dt) {
  if (!std::isfinite(target.left) || !std::isfinite(target.right)) target = {};
  if (!(dt > 0.0) || !std::isfinite(dt)) return previous;
  const double dl = target.left - previous.left, dr = target.right - previous.right;
  const double step = max_accel * dt;
  const double m = std::max(std::abs(dl), std::abs(dr));
  if (m <= step) return target;
  const double s = step / m;
  return {previous.left + s * dl, previous.right + s * dr};
}

}  // namespace visnav::robot
